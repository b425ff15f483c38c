# The instruction-counting QEMU TCG plugin (insn_count.c), built with the host
# compiler as its own small project (the cross builds never build it):
#
#   cmake -S tools/qemu-insn-count -B build/qemu-insn-count && cmake --build build/qemu-insn-count
#
# tools/qemu-insn-count/count_frame.sh does that and counts one reference frame.
cmake_minimum_required(VERSION 3.25)
project(qemu_insn_count LANGUAGES C)
add_library(insn_count MODULE insn_count.c)
set_target_properties(insn_count PROPERTIES C_STANDARD 11 C_VISIBILITY_PRESET hidden)
target_compile_options(insn_count PRIVATE -Wall -Wextra -Wpedantic -Werror)
# The per-block profile (insn_profile.c) for tools/qemu-insn-count/profile_firmware.sh.
add_library(insn_profile MODULE insn_profile.c)
set_target_properties(insn_profile PROPERTIES C_STANDARD 11 C_VISIBILITY_PRESET hidden)
target_compile_options(insn_profile PRIVATE -Wall -Wextra -Wpedantic -Werror)
