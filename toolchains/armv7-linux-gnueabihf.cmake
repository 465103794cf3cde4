# armv7 hard-float Linux (Debian armhf: g++-arm-linux-gnueabihf); ctest runs under qemu-user.
# VFPv3-D16 as Debian's armhf baseline; no NEON (GCC does not vectorise float on NEON without
# -funsafe-math-optimizations anyway, as NEON flushes denormals).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR armv7l)
set(SIDESLIP_TRIPLE arm-linux-gnueabihf)
# -Wno-psabi: GCC notes that the ARM ABI of some std::vector iterators changed in GCC 7.1;
# everything here is built by one compiler, so the note is noise.
set(SIDESLIP_CPU_FLAGS "-march=armv7-a -mfpu=vfpv3-d16 -mfloat-abi=hard -Wno-psabi")
set(SIDESLIP_QEMU_USER qemu-arm)
include(${CMAKE_CURRENT_LIST_DIR}/linux-cross-common.cmake)
