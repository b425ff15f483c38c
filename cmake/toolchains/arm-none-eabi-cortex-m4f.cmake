# Bare-metal Cortex-M4F (single-precision FPU only: any double arithmetic
# would be software), run on QEMU's mps2-an386 board: sh cmake/bootstrap.sh
# mcu, then
#
#   cmake --workflow --preset mcu-m4
set(CMAKE_SYSTEM_PROCESSOR cortex-m4)
set(BEELINE_MCU_FLAGS "-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard")
set(BEELINE_FW_CPU m4f)
set(BEELINE_FW_BOARD mps2-an386)
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi-common.cmake)
