#!/bin/sh
# Instructions per frame of the reference configuration (two 1280 x 960 raw
# frames -> 200 x 288, D = 16, 9 x 9, bidirectional), per stage, for AArch64
# and ARMv7-A NEON, counted under qemu-user with the insn_count plugin:
#
#   sh tools/qemu-insn-count/count_frame.sh [aarch64] [armv7]   (default: both)
#
# Builds the plugin (host compiler) and beeline_frame_once (presets
# cross-<arch>-count), then runs each case with 0 frames ("00") and with 10
# ("10", same argument length) under `env -i`, so that start-up (rendering the
# frames, generating the tables) cancels out; prints (N10 - N0) / 10. Counts
# are repeatable run to run for the same binary. About 35 s per run, 22 runs
# per target, on this 2-core machine.
set -eu
cd "$(dirname "$0")/../.."
cmake -S tools/qemu-insn-count -B build/qemu-insn-count -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build/qemu-insn-count >/dev/null
plugin=$PWD/build/qemu-insn-count/libinsn_count.so
for arch in ${*:-aarch64 armv7}; do
  case $arch in
    aarch64) emu="qemu-aarch64 -L /usr/aarch64-linux-gnu" ;;
    armv7) emu="qemu-arm -cpu cortex-a15 -L /usr/arm-linux-gnueabihf" ;;
    *) echo "count_frame: unknown target $arch (aarch64, armv7)" >&2; exit 2 ;;
  esac
  cmake --preset "cross-$arch-count" >/dev/null
  cmake --build --preset "cross-$arch-count" >/dev/null
  exe=build/cross-$arch-count/bench/beeline_frame_once
  count() {
    # shellcheck disable=SC2086
    env -i $emu -plugin "$plugin" -d plugin "$exe" "$@" 2>&1 >/dev/null |
      sed -n 's/^insn_count: \([0-9]*\) instructions$/\1/p'
  }
  for case in "only=remap" "only=remap packed" "only=remap single" "only=remap single packed" "only=scharr" "only=match scalar" "only=match neon" \
              "only=match oneway neon" "scalar" "neon" "packed neon"; do
    # shellcheck disable=SC2086
    n0=$(count 00 $case)
    # shellcheck disable=SC2086
    n10=$(count 10 $case)
    echo "$arch  $case: $(( (n10 - n0) / 10 )) instructions per frame (0 frames: $n0, 10 frames: $n10)"
  done
done
