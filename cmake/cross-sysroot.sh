#!/bin/sh
# Builds a target sysroot of Debian 12's arm64 packages that the board ports and
# beeline-flight link against (libcamera 0.0.3, yaml-cpp, tinyxml2, stb, CLI11,
# nlohmann-json and their runtime dependencies), for the cross-aarch64-ports
# preset:
#   sh cmake/cross-sysroot.sh [DIR]        (default build/sysroot-aarch64)
#
# Why not Debian multiarch (dpkg --add-architecture arm64; apt-get install
# libcamera-dev:arm64)? Multi-Arch: same packages must have the same version
# for both architectures, so on a host that is not fully up to date apt
# upgrades or removes host packages to install them. Here apt runs with its
# own package lists and an empty dpkg status in DIR/apt, downloads the .deb
# files and unpacks them with dpkg-deb into DIR: nothing of the host's package
# state changes. The C and C++ runtimes come from g++-aarch64-linux-gnu
# (/usr/aarch64-linux-gnu), so libc6, libgcc-s1 and libstdc++6 are left out.
# Safe to run again: it does nothing when DIR/.complete exists.
set -eu
dir=${1:-build/sysroot-aarch64}
[ -f "$dir/.complete" ] && exit 0
arch=arm64
packages="libcamera-dev libyaml-cpp-dev libtinyxml2-dev nlohmann-json3-dev libcli11-dev libstb-dev"
provided="gcc-12-base libgcc-s1 libc6 libstdc++6"

mkdir -p "$dir"
dir=$(cd "$dir" && pwd)
apt_dir="$dir/apt"
mkdir -p "$apt_dir/lists/partial" "$apt_dir/cache/archives/partial" "$apt_dir/debs"
# A private apt: its own lists and cache, no installed packages, arm64 only.
set -- -o "Dir::State::Lists=$apt_dir/lists" -o "Dir::Cache=$apt_dir/cache" -o "Dir::State::status=/dev/null" \
  -o "APT::Architecture=$arch" -o "APT::Architectures::=$arch" -o "Debug::NoLocking=1" -o "APT::Sandbox::User=root"
echo "cross-sysroot: arm64 package lists"
apt-get "$@" -qq update
# The dependency closure, as apt would install it on an empty arm64 system.
closure=$(apt-get "$@" install -s --no-install-recommends $packages | awk '/^Inst /{print $2}')
wanted=""
for p in $closure; do
  case " $provided " in *" $p "*) ;; *) wanted="$wanted $p:$arch" ;; esac
done
echo "cross-sysroot: downloading$wanted"
(cd "$apt_dir/debs" && apt-get "$@" -qq download $wanted)
for deb in "$apt_dir/debs"/*.deb; do
  dpkg-deb -x "$deb" "$dir"
done
touch "$dir/.complete"
echo "cross-sysroot: $dir"
