# Cortex-M7 (qemu mps2-an500): double-precision FPU (fpv5-d16), so the estimator runs in double.
set(SIDESLIP_CPU_FLAGS "-mcpu=cortex-m7 -mthumb -mfpu=fpv5-d16 -mfloat-abi=hard")
set(SIDESLIP_FIRMWARE_SCALAR double CACHE STRING "Estimator scalar of the firmware image")
set(SIDESLIP_QEMU_MACHINE "mps2-an500" CACHE STRING "qemu-system-arm -M")
set(SIDESLIP_QEMU_CPU "cortex-m7" CACHE STRING "qemu-system-arm -cpu")
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi-common.cmake)
