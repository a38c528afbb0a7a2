#!/usr/bin/env bash
# One device session (docs/benchmarks.md): the CUDA tests, the benchmark table, and
# compute-sanitizer, on a build made on the CPU machine and carried over (the device image
# has no Debian packages: build/deps holds libfmt and libtomlplusplus).
#   bench/gpu_session.sh [quick]
set -u
here=$(pwd)
if [ "$here" != /work/main ] && [ ! -e /work/main ]; then mkdir -p /work && ln -s "$here" /work/main; fi
cd /work/main
export LD_LIBRARY_PATH=/work/main/build/deps:${LD_LIBRARY_PATH:-}
export RAMPPI_CACHE_DIR=${OUT:-/tmp}/jit-cache
OUTDIR=${OUT:-/tmp/ramppi-out}
mkdir -p "$OUTDIR"
nvidia-smi --query-gpu=name,driver_version,clocks.sm,clocks.mem --format=csv | tee "$OUTDIR/gpu.txt"
echo "== tests/cuda"
./build/tests/test_cuda 2>&1 | tail -40 | tee "$OUTDIR/test_cuda.txt"
b=./build/ramppi
cfg=configs/bench/ra_mppi_bicycle.toml
run() {  # name, args...
  local name=$1; shift
  echo "== $name"
  $b bench "$@" --json "$OUTDIR/$name.json" 2>&1 | tee -a "$OUTDIR/bench.txt"
}
iters=${ITERS:-1000}
run ra_1024x300 $cfg --iterations $iters --warmup 50
run ra_1024x100 $cfg --rollouts 100 --iterations $iters --warmup 50
run ra_1024x500 $cfg --rollouts 500 --iterations $iters --warmup 50
run mppi_307200 $cfg --rollouts 0 --samples 307200 --iterations $iters --warmup 50
run mppi_1024 $cfg --rollouts 0 --samples 1024 --iterations $iters --warmup 50
run unicycle_2048_k100 configs/bench/mppi_unicycle.toml --iterations $iters --warmup 50
echo "== cold JIT (empty cache) and cached start"
rm -rf "$RAMPPI_CACHE_DIR"
$b bench $cfg --iterations 10 --warmup 1 2>&1 | grep -E "setup|cuda on" | tee -a "$OUTDIR/bench.txt"
$b bench $cfg --iterations 10 --warmup 1 2>&1 | grep -E "setup|cuda on" | tee -a "$OUTDIR/bench.txt"
if [ "${1:-}" != quick ] && command -v compute-sanitizer >/dev/null; then
  echo "== compute-sanitizer"
  for tool in memcheck racecheck; do
    compute-sanitizer --tool $tool --print-limit 20 $b bench $cfg --iterations 2 --warmup 1 > "$OUTDIR/sanitizer_$tool.txt" 2>&1
    tail -3 "$OUTDIR/sanitizer_$tool.txt"
  done
fi
