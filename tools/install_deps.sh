#!/usr/bin/env bash
# Installs what ramppi builds and runs with, from Debian's packages (run as root, or with sudo).
# The CUDA toolkit is optional (found at /usr/local/cuda); without it the CPU backend builds.
set -euo pipefail
pkgs=(cmake g++ make pkg-config libeigen3-dev libboost-dev libtomlplusplus-dev libfmt-dev
      doctest-dev librandom123-dev libcli11-dev python3 python3-matplotlib python3-numpy binutils
      clang-14 libclang-rt-14-dev)  # clang + its sanitizer and libFuzzer runtimes: tools/fuzz.sh
missing=()
for p in "${pkgs[@]}"; do dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p"); done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO=sudo
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}"
fi
