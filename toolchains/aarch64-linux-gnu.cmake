# aarch64 Linux (Debian g++-aarch64-linux-gnu); ctest runs the binaries under qemu-user.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(SIDESLIP_TRIPLE aarch64-linux-gnu)
set(SIDESLIP_CPU_FLAGS "")
set(SIDESLIP_QEMU_USER qemu-aarch64)
include(${CMAKE_CURRENT_LIST_DIR}/linux-cross-common.cmake)
