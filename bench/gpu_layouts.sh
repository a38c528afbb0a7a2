#!/usr/bin/env bash
# One device call comparing the RA-MPPI kernel layouts (block, split) and register caps, with
# the CUDA tests run under both layouts (docs/benchmarks.md, version 4). Output in $OUT.
set -u
source "$(dirname "$0")/device_env.sh"
nvidia-smi --query-gpu=name,driver_version,clocks.max.sm --format=csv,noheader | tee "$OUTDIR/gpu.txt"
{
./build/tests/test_cuda > "$OUTDIR/test_cuda_block.txt" 2>&1; echo "test_cuda (block layout) rc=$?"
RAMPPI_CUDA_RISK_LAYOUT=split ./build/tests/test_cuda > "$OUTDIR/test_cuda_split.txt" 2>&1; echo "test_cuda (split layout) rc=$?"
grep -h -B3 -A14 "ERROR" "$OUTDIR"/test_cuda_*.txt | head -40
bench() {  # label, args...
  local label=$1; shift
  printf '%-40s ' "$label"; $b bench "$@" --iterations 1000 --warmup 50 | grep -E "iteration ms" | sed 's/  iteration ms: //'
}
for n in 300 100 500; do
  bench "RA 1024x$n fast, block" /tmp/fast.toml --rollouts $n
  RAMPPI_CUDA_RISK_LAYOUT=split bench "RA 1024x$n fast, split" /tmp/fast.toml --rollouts $n
done
for r in 56 48; do
  RAMPPI_CUDA_RISK_LAYOUT=split RAMPPI_CUDA_MAXRREG=$r bench "RA 1024x300 fast, split, maxrreg $r" /tmp/fast.toml
done
bench "RA 1024x300 precise, block" $cfg
RAMPPI_CUDA_RISK_LAYOUT=split bench "RA 1024x300 precise, split" $cfg
RAMPPI_CUDA_RISK_LAYOUT=split RAMPPI_CUDA_MAXRREG=64 bench "RA 1024x300 precise, split, maxrreg 64" $cfg
if [ -x ./build-v2/ramppi ]; then  # the version before this session's kernel work, same machine
  b=./build-v2/ramppi
  bench "v2: RA 1024x300 fast" /tmp/fast.toml
  bench "v2: RA 1024x300 precise" $cfg
  b=./build/ramppi
fi
RAMPPI_CUDA_RISK_LAYOUT=split RAMPPI_CUDA_PROFILE=1 $b bench /tmp/fast.toml --iterations 100 --warmup 5 2>&1 | grep -E "profile|cuda on"
} 2>&1 | tee "$OUTDIR/layouts.txt"
