# Cross build for 32-bit ARMv7-A Linux with NEON (Cortex-A7/A9/A15-class
# boards, hard float) with Debian's g++-arm-linux-gnueabihf; binaries run under
# qemu-user as a Cortex-A15 (sh cmake/bootstrap.sh cross). Debian's default
# -mfpu=auto gives no NEON intrinsics, so NEON is asked for here; the matcher's
# default backend is then NEON (core/target.hpp).
#
#   cmake --workflow --preset cross-armv7
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR armv7-a)
set(BEELINE_CROSS_TRIPLE arm-linux-gnueabihf)

set(CMAKE_C_COMPILER ${BEELINE_CROSS_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${BEELINE_CROSS_TRIPLE}-g++)
# -Wno-psabi: GCC's notes on the ABI change of GCC 7.1 (std::vector iterators
# passed by value), which concern only code mixed with pre-7.1 objects.
set(CMAKE_C_FLAGS_INIT "-march=armv7-a -mfpu=neon -mfloat-abi=hard")
set(CMAKE_CXX_FLAGS_INIT "-march=armv7-a -mfpu=neon -mfloat-abi=hard -Wno-psabi")

include(${CMAKE_CURRENT_LIST_DIR}/linux-cross-common.cmake)

set(CMAKE_CROSSCOMPILING_EMULATOR qemu-arm -cpu cortex-a15 -L /usr/${BEELINE_CROSS_TRIPLE} ${BEELINE_CROSS_EMULATOR_ENV})
