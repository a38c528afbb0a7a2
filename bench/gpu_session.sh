#!/usr/bin/env bash
# One device session (docs/benchmarks.md): the CUDA tests, the benchmark table with variants,
# an Nsight Compute profile of the RA-MPPI kernel, compute-sanitizer. Runs on a build made on
# the CPU machine and carried over (the device image has no Debian packages: build/deps holds
# libfmt and libtomlplusplus). Everything lands in $OUT; the end of stdout is the summary.
# BASELINE=build-vN (a build of an earlier commit, carried too) reruns the main rows with it on
# the same machine.
#   [BASELINE=build-v4] bench/gpu_session.sh [--no-sanitizer] [--no-ncu]
set -u
source "$(dirname "$0")/device_env.sh"
sed -e 's/^\[controller\]/[controller.cuda]\nfast_math = true\n\n[controller]/' configs/bench/mppi_unicycle.toml > /tmp/uni_fast.toml
nvidia-smi --query-gpu=name,driver_version,persistence_mode,clocks.sm,clocks.max.sm,clocks.mem --format=csv,noheader | tee "$OUTDIR/gpu.txt"
{
./build/tests/test_cuda > "$OUTDIR/test_cuda.txt" 2>&1; echo "test_cuda rc=$?"
for layout in block split; do
  ./build/tests/test_cuda > "$OUTDIR/test_cuda_$layout.txt" 2>&1
  echo "test_cuda (both layouts) rc=$?"
done
grep -h -B3 -A14 "ERROR" "$OUTDIR"/test_cuda*.txt | head -50
grep -h "test cases" "$OUTDIR"/test_cuda*.txt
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
bench "MPPI unicycle 2048 K100 fast math" /tmp/uni_fast.toml
for layout in block split; do
  for n in 300 100 500; do
    bench "RA 1024x$n fast, $layout" /tmp/fast.toml --set controller.cuda.risk_layout=$layout --rollouts $n
  done
done
if [ -n "${BASELINE:-}" ] && [ -x "./$BASELINE/ramppi" ]; then
  echo "== the earlier version ($BASELINE), same machine"
  b=$(with_build "$BASELINE")
  bench "$BASELINE RA 1024x300" $cfg
  bench "$BASELINE RA 1024x300 fast math" /tmp/fast.toml
  bench "$BASELINE RA 1024x100 fast math" /tmp/fast.toml --rollouts 100
  bench "$BASELINE RA 1024x500 fast math" /tmp/fast.toml --rollouts 500
  $b bench /tmp/fast.toml --set controller.cuda.profile=true --iterations 100 --warmup 5 2>&1 | grep -E "profile"
  b=./build/ramppi
fi
echo "== the out-of-tree plugin (examples/out_of_tree_risk, built against the build tree) on the GPU"
$b bench examples/out_of_tree_risk/example.toml --backend cuda --iterations 100 --warmup 5 | grep -E "iteration ms|backend"
echo "== per kernel (events)"
$b bench $cfg --set controller.cuda.profile=true --iterations 100 --warmup 5 2>&1 | grep -E "profile"
$b bench /tmp/fast.toml --set controller.cuda.profile=true --iterations 100 --warmup 5 2>&1 | grep -E "profile"
$b bench /tmp/fast.toml --set controller.cuda.profile=true --rollouts 100 --iterations 100 --warmup 5 2>&1 | grep -E "profile"
$b bench $cfg --set controller.cuda.profile=true --rollouts 0 --samples 307200 --iterations 100 --warmup 5 2>&1 | grep -E "profile"
$b bench configs/bench/mppi_unicycle.toml --set controller.cuda.profile=true --iterations 100 --warmup 5 2>&1 | grep -E "profile"
echo "== JIT: cold (empty cache), then cached"
rm -rf "$RAMPPI_CACHE_DIR"
$b bench $cfg --iterations 5 --warmup 1 2>&1 | grep -E "setup|cuda on"
$b bench $cfg --iterations 5 --warmup 1 2>&1 | grep -E "setup|cuda on"
} 2>&1 | tee "$OUTDIR/bench.txt"
if [[ " $* " != *" --no-ncu "* ]] && command -v ncu >/dev/null; then
  ncu --kernel-name regex:"ramppi_rollouts_kernel|ramppi_risk_stage_kernel" --launch-skip 6 --launch-count 2 \
    --section SpeedOfLight --section Occupancy --section LaunchStats --section WarpStateStats \
    --section SchedulerStats --section ComputeWorkloadAnalysis --section MemoryWorkloadAnalysis \
    $b bench $cfg --iterations 2 --warmup 2 > "$OUTDIR/ncu.txt" 2>&1
  grep -E "Duration|Registers Per|Achieved Occupancy|Theoretical Occupancy|Compute \(SM\) Throughput|Memory Throughput|L1/TEX Hit|L2 Hit|Issue Slots Busy|Warp Cycles Per Issued|Executed Ipc A|No Eligible|Stall" "$OUTDIR/ncu.txt" | head -30
fi
if [[ " $* " != *" --no-sanitizer "* ]] && command -v compute-sanitizer >/dev/null; then
  sanitize 150
fi
