#!/bin/sh
# Instructions per frame of a Cortex-M firmware image (examples/firmware),
# split by function, under qemu-system-arm with the insn_profile plugin:
#
#   sh tools/qemu-insn-count/profile_firmware.sh IMAGE.elf [STAGE] [FRAMES.bin]
#
# STAGE is the last stage a frame runs (remap, match, fit, control, all;
# default fit, the whole frame as count_firmware.sh reports it); FRAMES.bin
# defaults to the mcu-m7 preset's test frames. As count_firmware.sh, the image
# runs once on 0 frames and once on all of them, and each function's count is
# the difference per frame, so start-up cancels. A block's instructions are
# charged to the function its first instruction belongs to (addr2line on the
# image, inlined code to the function it was inlined into). The total equals
# count_firmware.sh's figure for the stage.
set -eu
cd "$(dirname "$0")/../.."
elf=$1
stage=${2:-fit}
frames=${3:-build/mcu-host/examples/firmware/frames.bin}
cmake -S tools/qemu-insn-count -B build/qemu-insn-count -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build/qemu-insn-count >/dev/null
plugin=$PWD/build/qemu-insn-count/libinsn_profile.so
n=$(od -An -t u4 -j 12 -N 4 "$frames" | tr -d ' ')
case $elf in
  *_m4f_*) board=mps2-an386 ;;
  *) board=mps2-an500 ;;
esac
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for run in 0 "$n"; do
  env -i qemu-system-arm -M "$board" -nographic -monitor none -serial null -plugin "$plugin,out=$work/blocks_$run" \
    -d plugin -semihosting-config "enable=on,target=native,arg=fw,arg=$frames,arg=$work/out.txt,arg=$run,arg=$stage" \
    -kernel "$elf" >/dev/null 2>&1
  # "function<TAB>instructions" per block
  sed 's/^/0x/; s/ .*//' "$work/blocks_$run" | arm-none-eabi-addr2line -f -C -e "$elf" | sed -n 'p;n' |
    paste - "$work/blocks_$run" | awk -F'\t' '{ split($2, a, " "); print $1 "\t" a[2] }' > "$work/fn_$run"
done
awk -F'\t' -v n="$n" '
  FNR == NR { zero[$1] += $2; next }
  { all[$1] += $2 }
  END {
    for (f in zero) if (!(f in all)) all[f] = 0
    for (f in all) { d = (all[f] - zero[f]) / n; total += d; if (d != 0) printf "%10.3f M  %s\n", d / 1e6, f }
    printf "%10.3f M  total per frame (%d frames, up to %s)\n", total / 1e6, n, stage
  }' stage="$stage" "$work/fn_0" "$work/fn_$n" | sort -rn | cut -c1-150
