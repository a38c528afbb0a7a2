#!/bin/bash
# Wall-clock medians of two CPU builds side by side (base, new, base, new), at 1 and 2 threads,
# for the cases of docs/benchmarks.md's CPU section. Usage: bench/cpu_wall.sh BASE NEW [LIBS]
# where BASE and NEW each hold ramppi, framework/{,sim/,study/}lib*.so* and plugins/ (a copied
# build tree; the plugins are found beside the framework library), LIBS extra libraries, and
# after them ramppi bench options for NEW only, e.g. --set 'controller.cpu.kernels="fused"':
#   bench/cpu_wall.sh build-base build "" --set 'controller.cpu.kernels="fused"'
cd "$(dirname "$0")/.."
BASE=$1 NEW=$2 LIBS=${3:-}
shift 3 2>/dev/null || shift $#
NEW_ARGS=("$@")
lp() { echo "$1/framework:$1/framework/sim:$1/framework/study${LIBS:+:$LIBS}"; }
bench() { tree=$1; thr=$2; shift 2; local extra=(); [ "$tree" = "$NEW" ] && extra=("${NEW_ARGS[@]}")
  LD_LIBRARY_PATH=$(lp "$tree") "$tree/ramppi" bench "$@" "${extra[@]}" --backend cpu --set controller.threads=$thr 2>&1 | grep -o 'median [0-9.]*' ; }
case_() { name=$1; shift
  for thr in 1 2; do for tree in "$BASE" "$NEW" "$BASE" "$NEW"; do
    echo "$name | $tree | threads $thr | $(bench "$tree" $thr "$@")"; done; done; }
nproc; lscpu | grep -m1 'Model name'; uptime
case_ "unicycle 2048x100" configs/bench/mppi_unicycle.toml --iterations 30 --warmup 3
case_ "bicycle 1024x30" configs/bench/ra_mppi_bicycle.toml --rollouts 0 --samples 1024 --iterations 30 --warmup 3
case_ "race 256x8" configs/ra_mppi_race.toml --iterations 30 --warmup 3
case_ "RA 1024x100x30" configs/bench/ra_mppi_bicycle.toml --rollouts 100 --samples 1024 --iterations 3 --warmup 1
uptime
