#!/bin/sh
# Runs a Cortex-M test image under qemu-system-arm with semihosting, as an
# emulator command for CTest (CMAKE_CROSSCOMPILING_EMULATOR):
#   run_mps2.sh QEMU MACHINE IMAGE [ARG...]
# The arguments reach the image's argv through SYS_GET_CMDLINE (startup.cpp
# splits them at spaces, so none may hold one); its exit status is the
# image's, passed back by SYS_EXIT_EXTENDED.
set -eu
qemu=$1
machine=$2
image=$3
shift 3
config="enable=on,target=native,arg=$(basename "$image")"
for a in "$@"; do
  case $a in *" "*) echo "run_mps2.sh: argument with a space: $a" >&2; exit 2 ;; esac
  config="$config,arg=$(printf '%s' "$a" | sed 's/,/,,/g')"  # QEMU's option syntax doubles commas
done
exec "$qemu" -M "$machine" -nographic -monitor none -serial none -semihosting-config "$config" -kernel "$image"
