# Cortex-M4F (qemu mps2-an386): single-precision FPU only, so the estimator runs in float.
set(SIDESLIP_CPU_FLAGS "-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard")
set(SIDESLIP_FIRMWARE_SCALAR float CACHE STRING "Estimator scalar of the firmware image")
set(SIDESLIP_QEMU_MACHINE "mps2-an386" CACHE STRING "qemu-system-arm -M")
set(SIDESLIP_QEMU_CPU "cortex-m4" CACHE STRING "qemu-system-arm -cpu")
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi-common.cmake)
