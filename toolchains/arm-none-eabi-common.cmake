# Shared part of the bare-metal toolchains (included by cortex-m4f.cmake and cortex-m7.cmake,
# which set SIDESLIP_CPU_FLAGS first). arm-none-eabi-gcc from Debian (gcc-arm-none-eabi) with
# newlib-nano; the firmware image is firmware/baremetal/ for qemu's MPS2 boards.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
# No OS to link a test executable against during compiler checks.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)
# Why these flags: no exceptions/RTTI as on the ECU; -fno-math-errno so that sqrt is the bare
# VSQRT instruction (correctly rounded) instead of a libm call kept for errno (values are the
# same; this is not -ffast-math); sections for --gc-sections; and no
# Eigen static over-alignment (the ECU needs none and it costs stack).
set(CMAKE_CXX_FLAGS_INIT
    "${SIDESLIP_CPU_FLAGS} -fno-exceptions -fno-rtti -fno-threadsafe-statics -fno-math-errno -ffunction-sections -fdata-sections -DEIGEN_MAX_STATIC_ALIGN_BYTES=0")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${SIDESLIP_CPU_FLAGS} --specs=nano.specs -nostartfiles -Wl,--gc-sections")
# Host-arch packages (Eigen's CMake config is architecture independent) are found in /usr.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
# Only core + hal + firmware: the host tools and GoogleTest suites are not for bare metal.
set(SIDESLIP_BUILD_TOOLS OFF CACHE BOOL "" FORCE)
set(SIDESLIP_BUILD_TESTS OFF CACHE BOOL "" FORCE)
set(SIDESLIP_BAREMETAL ON CACHE BOOL "" FORCE)
find_program(SIDESLIP_QEMU_SYSTEM_ARM qemu-system-arm REQUIRED)
