#!/usr/bin/env bash
# Installs what ramppi builds and runs with, from Debian's packages (run as root, or with sudo).
# The CUDA toolkit is optional (found at /usr/local/cuda); without it the CPU backend builds.
set -euo pipefail
pkgs=(cmake g++ make pkg-config libeigen3-dev libboost-dev libtomlplusplus-dev libfmt-dev
      doctest-dev librandom123-dev libcli11-dev python3 python3-matplotlib python3-numpy binutils
      # the Python package (python/, docs/python.md): bindings, its tests, pip install .
      pybind11-dev python3-dev python3-pandas python3-pytest python3-venv python3-pip)
missing=()
for p in "${pkgs[@]}"; do dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p"); done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO=sudo
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}"
fi
