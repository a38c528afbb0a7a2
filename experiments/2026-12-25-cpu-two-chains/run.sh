#!/usr/bin/env bash
# Times a generated fused kernel against its 32-lane variant (make_32_lanes.py) compiled with
# clang++-14 and g++, by putting each library under the kernel cache's name (resealed).
# Needs a build whose host accepts 32 lanes: before building,
#   sed -i 's/kFusedMaxLanes = 16/kFusedMaxLanes = 32/' framework/src/cpu_fused_abi.hpp
# (revert after). Run from the repository root:
#   experiments/2026-12-25-cpu-two-chains/run.sh CONFIG [ramppi bench options...]
#   e.g. configs/bench/ra_mppi_bicycle.toml --rollouts 100 --samples 1024 --iterations 5 --warmup 1
set -euo pipefail
here=$(dirname "$0")
config=$1
shift
cache=$(mktemp -d)
bench=(./build/ramppi bench "$config" --backend cpu --set controller.threads=1
       --set controller.cpu.extra_flags=-O3 "$@")
RAMPPI_CACHE_DIR=$cache "${bench[@]}" > /dev/null
lib=$(ls "$cache"/cpu-*.so)
src=${lib%.so}.cpp
flags="-std=c++17 -O3 -march=native -fPIC -shared -fno-math-errno -ffp-contract=off -fno-exceptions -w"
cp "$lib" "$cache/g16.so"
/usr/bin/python3 "$here/make_32_lanes.py" "$src" "$cache/k32.cpp"
clang++-14 $flags -o "$cache/c16.so" "$src"
clang++-14 $flags -o "$cache/c32.so" "$cache/k32.cpp"
g++ $flags -o "$cache/g32.so" "$cache/k32.cpp"
for round in 1 2 3; do
  for v in g16 c16 c32 g32; do
    cp "$cache/$v.so" "$lib"
    /usr/bin/python3 "$here/seal.py" "$lib"
    echo "$v $(RAMPPI_CACHE_DIR=$cache "${bench[@]}" 2>&1 | grep -o 'median [0-9.]*')"
  done
done
rm -rf "$cache"
