#!/usr/bin/env bash
# Device session for tuning: register caps, fast math, and one Nsight Compute profile of
# the RA-MPPI kernel. Writes everything under $OUT.
set -u
here=$(pwd)
if [ "$here" != /work/main ] && [ ! -e /work/main ]; then mkdir -p /work && ln -s "$here" /work/main; fi
cd /work/main
export LD_LIBRARY_PATH=/work/main/build/deps:${LD_LIBRARY_PATH:-}
export RAMPPI_CACHE_DIR=/tmp/jit-cache
OUTDIR=${OUT:-/tmp/ramppi-out}; mkdir -p "$OUTDIR"
b=./build/ramppi
cfg=configs/bench/ra_mppi_bicycle.toml
sed 's/^exploration = "integrated"/exploration = "integrated"\ncuda_fast_math = true/' $cfg > /tmp/fast.toml
sed -i 's|"../tracks/paper.toml"|"/work/main/configs/tracks/paper.toml"|' /tmp/fast.toml
./build/tests/test_cuda > "$OUTDIR/test_cuda.txt" 2>&1; echo "test_cuda rc=$?"
grep -B3 -A12 "ERROR" "$OUTDIR/test_cuda.txt" | head -60
for r in 0 64 80 128; do
  echo "== maxrreg $r"
  RAMPPI_CUDA_MAXRREG=$r $b bench $cfg --iterations 300 --warmup 20 | grep "iteration ms"
  RAMPPI_CUDA_MAXRREG=$r $b bench $cfg --rollouts 100 --iterations 300 --warmup 20 | grep "iteration ms"
done
echo "== fast math"
$b bench /tmp/fast.toml --iterations 300 --warmup 20 | grep "iteration ms"
echo "== profile (events per kernel)"
RAMPPI_CUDA_PROFILE=1 $b bench $cfg --iterations 100 --warmup 5 2>&1 | grep -E "profile|iteration ms"
RAMPPI_CUDA_PROFILE=1 $b bench $cfg --rollouts 0 --samples 307200 --iterations 100 --warmup 5 2>&1 | grep -E "profile|iteration ms"
if command -v ncu >/dev/null; then
  ncu --kernel-name ramppi_risk_kernel --launch-skip 3 --launch-count 1 \
    --section SpeedOfLight --section Occupancy --section LaunchStats --section WarpStateStats \
    --section SchedulerStats --section ComputeWorkloadAnalysis --section MemoryWorkloadAnalysis \
    $b bench $cfg --iterations 2 --warmup 2 > "$OUTDIR/ncu.txt" 2>&1
  grep -E "Duration|Registers|Achieved Occupancy|Theoretical Occupancy|Block Limit|Compute \(SM\) Throughput|Memory Throughput|L1/TEX Hit|L2 Hit|Issue Slots Busy|Stall|Warp Cycles Per Issued|Local|Executed Ipc|No Eligible" "$OUTDIR/ncu.txt" | head -60
fi
