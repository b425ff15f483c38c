# Bare-metal Cortex-M7 with its double-precision FPU (an STM32H7-class MCU),
# run on QEMU's mps2-an500 board: sh cmake/bootstrap.sh mcu, then
#
#   cmake --workflow --preset mcu-m7
set(CMAKE_SYSTEM_PROCESSOR cortex-m7)
set(BEELINE_MCU_FLAGS "-mcpu=cortex-m7 -mthumb -mfpu=fpv5-d16 -mfloat-abi=hard")
set(BEELINE_FW_CPU m7)
set(BEELINE_FW_BOARD mps2-an500)
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi-common.cmake)
