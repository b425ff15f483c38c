# Cross build for 64-bit ARM Linux (Raspberry Pi 3/4/5-class boards, Cortex-A53
# and up) with Debian's g++-aarch64-linux-gnu; binaries run under qemu-user
# (sh cmake/bootstrap.sh cross). AArch64 always has NEON: the matcher's default
# backend is NEON (core/target.hpp).
#
#   cmake --workflow --preset cross-aarch64
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(BEELINE_CROSS_TRIPLE aarch64-linux-gnu)

set(CMAKE_C_COMPILER ${BEELINE_CROSS_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${BEELINE_CROSS_TRIPLE}-g++)

include(${CMAKE_CURRENT_LIST_DIR}/linux-cross-common.cmake)

# No binfmt_misc on the build machines: ctest and gtest_discover_tests start
# every target binary through the emulator.
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64 -L /usr/${BEELINE_CROSS_TRIPLE} ${BEELINE_CROSS_EMULATOR_ENV})
