#!/usr/bin/env bash
# A short device call (docs/benchmarks.md): the CUDA tests and compute-sanitizer under both
# RA-MPPI layouts, the target rows of the benchmark (fast math and precise), per-kernel
# times, A/B rows for the read-only loads, then (optional) one closed-loop study at the
# paper's size through bench/gpu_race.sh. Everything lands in $OUT.
# BASELINE=build-vN (an earlier commit's build, carried too) adds its rows on the same machine.
#   [BASELINE=build-vN] bench/gpu_quick.sh [RACE_SECONDS STUDY NAME [ramppi study args...]]
set -u
source "$(dirname "$0")/device_env.sh"
nvidia-smi --query-gpu=name,driver_version,persistence_mode,clocks.max.sm --format=csv,noheader | tee "$OUTDIR/gpu.txt"
{
for l in split block; do
  ./build/tests/test_cuda > "$OUTDIR/test_cuda_$l.txt" 2>&1
  echo "test_cuda ($l layout) rc=$? $(grep 'test cases' "$OUTDIR/test_cuda_$l.txt")"
done
grep -h -B3 -A12 "ERROR" "$OUTDIR"/test_cuda_*.txt | head -40
bench "RA 1024x300 fast" /tmp/fast.toml
bench "RA 1024x100 fast" /tmp/fast.toml --rollouts 100
bench "RA 1024x500 fast" /tmp/fast.toml --rollouts 500
bench "RA 1024x300 precise" $cfg
bench "MPPI 307200 fast" /tmp/fast.toml --rollouts 0 --samples 307200
bench "MPPI unicycle 2048 K100" configs/bench/mppi_unicycle.toml
if [ -n "${BASELINE:-}" ] && [ -x "./$BASELINE/ramppi" ]; then  # an earlier build, same machine
  b=$(with_build "$BASELINE")
  bench "$BASELINE RA 1024x300 fast" /tmp/fast.toml
  bench "$BASELINE RA 1024x500 fast" /tmp/fast.toml --rollouts 500
  bench "$BASELINE RA 1024x300 precise" $cfg
  b=./build/ramppi
fi
bench "RA 1024x300 fast, block" /tmp/fast.toml --set controller.cuda.risk_layout=block
bench "RA 1024x100 fast, split" /tmp/fast.toml --set controller.cuda.risk_layout=split --rollouts 100
bench "RA 1024x300 fast (again)" /tmp/fast.toml
for n in 300 100 500; do
  $b bench /tmp/fast.toml --set controller.cuda.profile=true --rollouts $n --iterations 100 --warmup 5 2>&1 | grep -E "profile" | sed "s/^/N $n: /"
done
$b bench $cfg --iterations 5 --warmup 1 2>&1 | grep -E "cuda on"
sanitize 120
} 2>&1 | tee "$OUTDIR/quick.txt"
if [ $# -ge 3 ]; then bash "$root/bench/gpu_race.sh" "$@"; fi
