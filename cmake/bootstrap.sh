#!/bin/sh
# Installs what beeline's build, tests and examples need on Debian 12, when it
# is missing. Safe to run again: it installs nothing when all is there.
#   sh cmake/bootstrap.sh          the build, the tests and the CLI
#   sh cmake/bootstrap.sh bench    also Google Benchmark
#   sh cmake/bootstrap.sh fuzz     also clang's libFuzzer and sanitizer runtimes (tests/fuzz)
#   sh cmake/bootstrap.sh cross    also the AArch64 and ARMv7-A cross compilers and qemu-user
#   sh cmake/bootstrap.sh mcu      also the Cortex-M (arm-none-eabi, newlib) compiler and qemu-system-arm
set -eu
packages="cmake make g++ clang libeigen3-dev libgtest-dev libgmock-dev libcli11-dev libstb-dev pkg-config libopencv-dev libyaml-cpp-dev nlohmann-json3-dev libtinyxml2-dev gnuplot-nox libnlopt-cxx-dev libcamera-dev"
[ "${1:-}" = bench ] && packages="$packages libbenchmark-dev valgrind"
[ "${1:-}" = fuzz ] && packages="$packages clang-14 libclang-rt-14-dev"
[ "${1:-}" = cross ] && packages="$packages g++-aarch64-linux-gnu g++-arm-linux-gnueabihf qemu-user"
[ "${1:-}" = mcu ] && packages="$packages gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib qemu-system-arm"
missing=""
for p in $packages; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "ok installed" || missing="$missing $p"
done
[ -z "$missing" ] && exit 0
echo "bootstrap: installing$missing"
if [ "$(id -u)" != 0 ]; then
  echo "bootstrap: not root; run as root, or: sudo apt-get install$missing" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
# shellcheck disable=SC2086
apt-get install -y -qq --no-install-recommends $missing >/dev/null
