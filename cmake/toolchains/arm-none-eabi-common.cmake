# Shared by the bare-metal Cortex-M toolchains (arm-none-eabi-cortex-m7.cmake,
# arm-none-eabi-cortex-m4f.cmake): Debian's gcc-arm-none-eabi with newlib
# (libnewlib-arm-none-eabi, libstdc++-arm-none-eabi-newlib). The project then
# builds only the firmware (BEELINE_BUILD_FIRMWARE, examples/firmware), whose
# images run under qemu-system-arm (sh cmake/bootstrap.sh mcu).
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
# No start-up code or linker script yet when CMake checks the compiler.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)
set(CMAKE_C_FLAGS_INIT "${BEELINE_MCU_FLAGS}")
set(CMAKE_CXX_FLAGS_INIT "${BEELINE_MCU_FLAGS}")
set(CMAKE_ASM_FLAGS_INIT "${BEELINE_MCU_FLAGS}")
set(CMAKE_FIND_ROOT_PATH /usr/lib/arm-none-eabi)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
# Eigen is header-only: the host's copy (libeigen3-dev) serves the unit
# suite's image (tests/mcu); the firmware itself does not use it.
if(EXISTS /usr/share/eigen3/cmake/Eigen3Config.cmake)
  set(Eigen3_DIR /usr/share/eigen3/cmake CACHE PATH "Eigen (header-only, from the host)")
endif()
