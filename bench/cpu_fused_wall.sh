#!/bin/sh
# Wall-clock rows of the CPU backend's kernels side by side in one process (ramppi bench
# --cpu-kernels: scalar = the per-call reference, lanes, fused; iterations interleaved), at 1
# and 2 threads, for the cases of docs/benchmarks.md's CPU section. Indicative on a loaded
# machine; the instruction counts of bench/cpu_callgrind.sh are the repeatable measure.
# Usage: bench/cpu_fused_wall.sh [RAMPPI] [KERNELS, default scalar,lanes,fused]
cd "$(dirname "$0")/.."
R=${1:-build-c/ramppi}
K=${2:-scalar,lanes,fused}
nproc; lscpu | grep -m1 'Model name'; uptime
for thr in 1 2; do
  $R bench configs/bench/mppi_unicycle.toml --backend cpu --set controller.threads=$thr --iterations 20 --warmup 2 --cpu-kernels $K
  $R bench configs/bench/ra_mppi_bicycle.toml --backend cpu --rollouts 0 --samples 1024 --set controller.threads=$thr --iterations 20 --warmup 2 --cpu-kernels $K
  $R bench configs/ra_mppi_race.toml --backend cpu --set controller.threads=$thr --iterations 20 --warmup 2 --cpu-kernels $K
  $R bench configs/bench/ra_mppi_bicycle.toml --backend cpu --rollouts 100 --samples 1024 --set controller.threads=$thr --iterations 2 --warmup 1 --cpu-kernels $K
done
uptime
