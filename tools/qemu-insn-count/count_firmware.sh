#!/bin/sh
# Instructions per frame of the Cortex-M firmware (examples/firmware) under
# qemu-system-arm with the insn_count plugin, for each image given (default:
# the reference and half-scale images of build/mcu-m7 and build/mcu-m4):
#
#   sh tools/qemu-insn-count/count_firmware.sh [IMAGE.elf ...]
#
# Each image runs, for each stage the frame stops after (remap: remap and
# Scharr of both cameras; match: + bidirectional SAD; fit: + guarded plane
# fit and cylinder; control: + 7 controller steps; all: + the result line's
# checksums), once on 0 frames and once on all the test frames, so that
# start-up (the .data copy, the table checks; loading over semihosting is the
# host's work, not the guest's) cancels out; prints (N_all - N_0) / frames,
# cumulative, then the difference to the previous stage. Needs the mcu-m7 / mcu-m4 builds (cmake --workflow
# --preset mcu-m7) for the images, the frames and the host tools.
set -eu
cd "$(dirname "$0")/../.."
cmake -S tools/qemu-insn-count -B build/qemu-insn-count -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build/qemu-insn-count >/dev/null
plugin=$PWD/build/qemu-insn-count/libinsn_count.so
frames=build/mcu-host/examples/firmware/frames.bin
n=$(od -An -t u4 -j 12 -N 4 "$frames" | tr -d ' ')
images=${*:-"build/mcu-m7/examples/firmware/beeline_fw_m7_ref.elf build/mcu-m7/examples/firmware/beeline_fw_m7_half.elf
             build/mcu-m4/examples/firmware/beeline_fw_m4f_ref.elf build/mcu-m4/examples/firmware/beeline_fw_m4f_half.elf"}
for elf in $images; do
  case $elf in
    *_m4f_*) board=mps2-an386 ;;
    *) board=mps2-an500 ;;
  esac
  count() {
    env -i qemu-system-arm -M "$board" -nographic -monitor none -serial null -plugin "$plugin" -d plugin \
      -semihosting-config "enable=on,target=native,arg=fw,arg=$frames,arg=/tmp/beeline_fw_count.txt,arg=$1,arg=$2" \
      -kernel "$elf" 2>&1 | sed -n 's/^insn_count: \([0-9]*\) instructions$/\1/p'
  }
  prev=0
  for stage in remap match fit control all; do
    n0=$(count 0 "$stage")
    nn=$(count "$n" "$stage")
    per=$(( (nn - n0) / n ))
    echo "$elf ($board) up to $stage: $per instructions per frame (+$(( per - prev )); $n frames: $nn, 0 frames: $n0)"
    prev=$per
  done
done
rm -f /tmp/beeline_fw_count.txt
