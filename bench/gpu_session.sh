#!/usr/bin/env bash
# One device session (docs/benchmarks.md): the CUDA tests, the benchmark table with variants,
# an Nsight Compute profile of the RA-MPPI kernel, compute-sanitizer. Runs on a build made on
# the CPU machine and carried over (the device image has no Debian packages: build/deps holds
# libfmt and libtomlplusplus). Everything lands in $OUT; the end of stdout is the summary.
#   bench/gpu_session.sh [--no-sanitizer] [--no-ncu]
set -u
source "$(dirname "$0")/device_env.sh"
sed -e 's/^\[controller\]/[controller]\ncuda_fast_math = true/' configs/bench/mppi_unicycle.toml > /tmp/uni_fast.toml
nvidia-smi --query-gpu=name,driver_version,clocks.sm,clocks.max.sm,clocks.mem --format=csv,noheader | tee "$OUTDIR/gpu.txt"
{
./build/tests/test_cuda > "$OUTDIR/test_cuda.txt" 2>&1; echo "test_cuda rc=$?"
grep -B3 -A14 "ERROR" "$OUTDIR/test_cuda.txt" | head -50
grep "test cases" "$OUTDIR/test_cuda.txt"
bench() {  # label, args...
  local label=$1; shift
  printf '%-34s ' "$label"; $b bench "$@" --iterations ${ITERS:-1000} --warmup 50 | grep -E "iteration ms" | sed 's/  iteration ms: //'
}
echo "== benchmark (median over 1000 iterations after 50, end to end)"
bench "RA 1024x300" $cfg
bench "RA 1024x100" $cfg --rollouts 100
bench "RA 1024x500" $cfg --rollouts 500
bench "MPPI 307200" $cfg --rollouts 0 --samples 307200
bench "MPPI 1024" $cfg --rollouts 0 --samples 1024
bench "MPPI unicycle 2048 K100" configs/bench/mppi_unicycle.toml
echo "== variants"
bench "RA 1024x300 fast math" /tmp/fast.toml
bench "RA 1024x100 fast math" /tmp/fast.toml --rollouts 100
bench "RA 1024x500 fast math" /tmp/fast.toml --rollouts 500
bench "MPPI 307200 fast math" /tmp/fast.toml --rollouts 0 --samples 307200
RAMPPI_CUDA_JIT_FLAGS="--ftz=true" bench "RA 1024x300 precise + ftz" $cfg
RAMPPI_CUDA_JIT_FLAGS="--prec-div=false --prec-sqrt=false" bench "RA 1024x300 precise + approx div/sqrt" $cfg
RAMPPI_CUDA_JIT_FLAGS="--ftz=true --prec-div=false --prec-sqrt=false" bench "RA 1024x300 all but fast sin/cos/log" $cfg
bench "MPPI unicycle 2048 K100 fast math" /tmp/uni_fast.toml
if [ -x ./build-v2/ramppi ]; then
  echo "== the previous version (build-v2), same machine"
  b=./build-v2/ramppi
  bench "v2 RA 1024x300" $cfg
  bench "v2 RA 1024x300 fast math" /tmp/fast.toml
  bench "v2 MPPI unicycle 2048 K100" configs/bench/mppi_unicycle.toml
  bench "v2 MPPI 307200 fast math" /tmp/fast.toml --rollouts 0 --samples 307200
  b=./build/ramppi
fi
echo "== the out-of-tree plugin (examples/out_of_tree_risk, built against the build tree) on the GPU"
$b bench examples/out_of_tree_risk/example.toml --backend cuda --iterations 100 --warmup 5 | grep -E "iteration ms|backend"
echo "== per kernel (events)"
RAMPPI_CUDA_PROFILE=1 $b bench $cfg --iterations 100 --warmup 5 2>&1 | grep -E "profile"
RAMPPI_CUDA_PROFILE=1 $b bench $cfg --rollouts 0 --samples 307200 --iterations 100 --warmup 5 2>&1 | grep -E "profile"
RAMPPI_CUDA_PROFILE=1 $b bench configs/bench/mppi_unicycle.toml --iterations 100 --warmup 5 2>&1 | grep -E "profile"
echo "== JIT: cold (empty cache), then cached"
rm -rf "$RAMPPI_CACHE_DIR"
$b bench $cfg --iterations 5 --warmup 1 2>&1 | grep -E "setup|cuda on"
$b bench $cfg --iterations 5 --warmup 1 2>&1 | grep -E "setup|cuda on"
} 2>&1 | tee "$OUTDIR/bench.txt"
if [[ " $* " != *" --no-ncu "* ]] && command -v ncu >/dev/null; then
  ncu --kernel-name ramppi_risk_kernel --launch-skip 3 --launch-count 1 \
    --section SpeedOfLight --section Occupancy --section LaunchStats --section WarpStateStats \
    --section SchedulerStats --section ComputeWorkloadAnalysis --section MemoryWorkloadAnalysis \
    $b bench $cfg --iterations 2 --warmup 2 > "$OUTDIR/ncu.txt" 2>&1
  grep -E "Duration|Registers Per|Achieved Occupancy|Theoretical Occupancy|Compute \(SM\) Throughput|Memory Throughput|L1/TEX Hit|L2 Hit|Issue Slots Busy|Warp Cycles Per Issued|Executed Ipc A|No Eligible|Stall" "$OUTDIR/ncu.txt" | head -30
fi
if [[ " $* " != *" --no-sanitizer "* ]] && command -v compute-sanitizer >/dev/null; then
  for tool in memcheck racecheck; do
    timeout 150 compute-sanitizer --tool $tool --print-limit 20 $b bench $cfg --iterations 1 --warmup 1 > "$OUTDIR/sanitizer_$tool.txt" 2>&1
    echo "compute-sanitizer $tool: $(grep -E 'ERROR SUMMARY|RACECHECK SUMMARY' "$OUTDIR/sanitizer_$tool.txt" | tail -1)"
  done
fi
