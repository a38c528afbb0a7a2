#!/bin/bash
# 2-thread scaling of the default CPU path (kernels auto, as shipped): REPS interleaved runs at
# 1 and 2 threads (1, 2, 1, 2, ...) per case, each run's median iteration time, and the median
# of those per thread count, so that one noisy run of a shared VM does not make the figure.
#   bench/cpu_thread_scaling.sh [BUILD (default build)] [REPS (default 9)]
cd "$(dirname "$0")/.."
B=${1:-build} REPS=${2:-9}
run() { "$B/ramppi" bench "$@" --backend cpu 2>&1 | grep -o 'median [0-9.]*' | cut -d' ' -f2; }
med() { sort -g | awk '{a[NR] = $1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
case_() {
  local name=$1; shift
  local one=() two=()
  for ((r = 0; r < REPS; r++)); do
    one+=("$(run "$@" --set controller.threads=1)")
    two+=("$(run "$@" --set controller.threads=2)")
  done
  local m1 m2
  m1=$(printf '%s\n' "${one[@]}" | med)
  m2=$(printf '%s\n' "${two[@]}" | med)
  printf '%-22s 1 thread %8.4f ms  2 threads %8.4f ms  scaling %.2fx  (runs: %s | %s)\n' "$name" "$m1" "$m2" \
    "$(echo "$m1 / $m2" | bc -l)" "${one[*]}" "${two[*]}"
}
nproc; lscpu | grep -m1 'Model name'; uptime
case_ "unicycle 2048x100" configs/bench/mppi_unicycle.toml --iterations 1000 --warmup 20
case_ "bicycle 1024x30" configs/bench/ra_mppi_bicycle.toml --rollouts 0 --samples 1024 --iterations 1000 --warmup 20
case_ "race 256x8" configs/ra_mppi_race.toml --iterations 200 --warmup 10
case_ "RA 1024x100x30" configs/bench/ra_mppi_bicycle.toml --rollouts 100 --samples 1024 --iterations 5 --warmup 1
uptime
