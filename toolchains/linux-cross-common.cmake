# Shared part of the Linux cross toolchains (included after SIDESLIP_TRIPLE, SIDESLIP_CPU_FLAGS
# and SIDESLIP_QEMU_USER are set). Builds core + hal + firmware and their GoogleTest suites
# (GoogleTest from /usr/src/googletest, built for the target); the host tools are off because
# CLI11/toml++/fmt are not installed for the target architecture.
set(CMAKE_C_COMPILER ${SIDESLIP_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${SIDESLIP_TRIPLE}-g++)
set(CMAKE_CXX_FLAGS_INIT "${SIDESLIP_CPU_FLAGS}")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${SIDESLIP_CPU_FLAGS}")
# No binfmt handler on these machines: ctest and gtest discovery run through qemu-user with the
# target's loader and libraries from the cross packages.
find_program(SIDESLIP_QEMU_USER_PROGRAM ${SIDESLIP_QEMU_USER} REQUIRED)
set(CMAKE_CROSSCOMPILING_EMULATOR "${SIDESLIP_QEMU_USER_PROGRAM};-L;/usr/${SIDESLIP_TRIPLE}")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(SIDESLIP_BUILD_TOOLS OFF CACHE BOOL "" FORCE)
set(SIDESLIP_GTEST_SOURCE_DIR /usr/src/googletest CACHE PATH "GoogleTest sources built for the target")
