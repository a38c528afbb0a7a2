#!/usr/bin/env bash
# The fused CPU kernels' thread scaling on a machine with more than 2 cores (a device machine's
# host), with the thread pool's per-thread shares (main 634f4bd) against the pool before them
# (41319e8: chunks handed out in turn from one counter), then the CUDA tests.
#   experiments/2026-12-25-device-cpu-threads/run.sh --pack BUILD OLD_LIB  (here: makes build-rel)
#   experiments/2026-12-25-device-cpu-threads/run.sh                       (there; carry build-rel)
# OLD_LIB: libramppi.so.0 of 41319e8 built like BUILD's. Results land in $OUT/summary.txt.
set -u
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
cd "$root"
if [ "${1:-}" = "--pack" ]; then
  b=${2:?the build folder} old=${3:?the old libramppi.so.0}
  bench/gpu_issue21_short.sh --pack "$b" || exit 1
  d=build-rel
  mkdir -p $d/fused-kernels $d/old-pool $d/tests
  cp "$b"/fused-kernels/*.so "$b"/fused-kernels/*.so.sum $d/fused-kernels/
  cp -L "$old" $d/old-pool/libramppi.so.0
  cp -L "$b"/tests/test_framework $d/tests/
  strip --strip-unneeded $d/old-pool/libramppi.so.0 $d/tests/test_framework
  du -sh $d
  exit 0
fi
O=${OUT:-/tmp/o}
mkdir -p "$O"
d=$root/build-rel
libs=$d/framework:$d/framework/sim:$d/framework/study:$d/deps
median() {  # median LIBDIR THREADS ARGS...
  local lib=$1 t=$2
  shift 2
  LD_LIBRARY_PATH=$lib:$libs "$d/ramppi" bench "$@" --backend cpu --set controller.threads=$t 2>&1 |
    grep -oE 'median [0-9.]+|rror.*' | head -1
}
case_() {  # case_ LABEL ARGS...: shares and old pool alternated at each thread count
  local label=$1
  shift
  for t in 1 2 4 8 16; do
    [ "$t" -gt "$(nproc)" ] && continue
    printf '%-22s threads %2d  shares %-16s old %-16s shares %-16s old %s\n' "$label" "$t" \
      "$(median "$d/framework" $t "$@")" "$(median "$d/old-pool" $t "$@")" \
      "$(median "$d/framework" $t "$@")" "$(median "$d/old-pool" $t "$@")"
  done
}
{
  date -u
  nproc
  lscpu | grep -E 'Model name|Thread\(s\) per core|Socket|NUMA node\(s\)'
  LD_LIBRARY_PATH=$libs "$d/ramppi" bench configs/bench/mppi_unicycle.toml --backend cpu \
    --iterations 1 --warmup 0 2>&1 | grep -o 'kernels auto ([^)]*)'
  echo "== fused CPU kernels, median ms per iteration"
  case_ "unicycle 2048x100" configs/bench/mppi_unicycle.toml --iterations 400 --warmup 20
  case_ "bicycle 1024x30" configs/bench/ra_mppi_bicycle.toml --rollouts 0 --samples 1024 --iterations 400 --warmup 20
  case_ "race 256x8" configs/ra_mppi_race.toml --iterations 100 --warmup 5
  case_ "RA 1024x100x30" configs/bench/ra_mppi_bicycle.toml --rollouts 100 --samples 1024 --iterations 3 --warmup 1
  echo "== thread pool and lane tests (test_framework)"
  LD_LIBRARY_PATH=$libs timeout 60 "$d/tests/test_framework" -tc='thread pool*,*lane_steps*,*ahead*' 2>&1 | tail -3
  echo "== CUDA tests"
  export RAMPPI_CACHE_DIR=/tmp/jit-tests
  [ -d "$root/build/test_fixtures" ] || { rm -rf "$root/build" && cp -r "$d" "$root/build"; }
  LD_LIBRARY_PATH=$libs timeout 240 "$d/tests/test_cuda" > "$O/test_cuda.txt" 2>&1
  echo "test_cuda rc=$?"
  grep -E "test cases|assertions" "$O/test_cuda.txt"
  grep -B2 -A12 "ERROR" "$O/test_cuda.txt" | head -30
  date -u
} 2>&1 | tee "$O/summary.txt"
