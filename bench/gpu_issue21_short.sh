#!/usr/bin/env bash
# The first figures of bench/gpu_issue21.sh for a device call of about two minutes (when the
# session's device time is short): one build only, carried as build-rel (made on the CPU
# machine by `bench/gpu_issue21_short.sh --pack BUILD`), in order of priority: the speed rows,
# the cold and warm starts, the filter, the CUDA tests, Python on CUDA. Lands in $OUT/summary.txt.
set -u
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
if [ "${1:-}" = "--pack" ]; then
  b=${2:?the build folder}
  d=build-rel
  rm -rf $d && mkdir -p $d/framework/sim $d/framework/study $d/plugins $d/deps $d/tests
  cp -L $b/ramppi $d/
  cp -L $b/framework/libramppi.so.0 $b/framework/libramppi_cuda.so $d/framework/
  cp -L $b/framework/sim/libramppi_sim.so.0 $d/framework/sim/
  cp -L $b/framework/study/libramppi_study.so.0 $d/framework/study/
  cp $b/plugins/ramppi_*.so $d/plugins/
  cp -L $b/tests/test_cuda $d/tests/
  # test_cuda's fixture plugins, read from <the configured build>/test_fixtures: the device's
  # checkout is at the same path and bench/gpu_issue28.sh copies build-rel to build
  cp -rL $b/test_fixtures $d/
  cp -L /usr/lib/x86_64-linux-gnu/libfmt.so.9 /usr/lib/x86_64-linux-gnu/libtomlplusplus.so.3 $d/deps/
  strip --strip-unneeded $d/ramppi $d/framework/*.so* $d/framework/*/*.so* $d/plugins/*.so $d/tests/test_cuda 2>/dev/null
  du -sh $d
  exit 0
fi
O=${OUT:-/tmp/o}
mkdir -p "$O"
d=$root/build-rel
export LD_LIBRARY_PATH=$d/framework:$d/framework/sim:$d/framework/study:$d/deps
cfg=configs/bench/ra_mppi_bicycle.toml
filt=configs/bench/ra_mppi_bicycle_filtering.toml
uni=configs/bench/mppi_unicycle.toml
row() {  # row LABEL ARGS...: one bench row, 1000 iterations after 50
  local label=$1
  shift
  printf '%-44s ' "$label"
  "$d/ramppi" bench "$@" --iterations 1000 --warmup 50 2>&1 | grep -E "iteration ms|rror" | sed 's/  iteration ms: //'
}
jit() {  # jit LABEL ARGS...: the setup line of a short bench (compile or cache read)
  local label=$1
  shift
  printf '%-52s ' "$label"
  "$d/ramppi" bench "$@" --iterations 3 --warmup 1 2>&1 | grep -E "setup|rror" |
    sed -E 's/.*setup \(plugins loaded, backend built\) ([0-9.]+) ms.*fused kernel (.*) in ([0-9.]+) ms, module.*/setup \1 ms, kernel \2 in \3 ms/'
}
{
  nvidia-smi --query-gpu=name,driver_version,clocks.max.sm --format=csv,noheader
  date -u
  nproc
  echo "== speed (median ms over 1000 after 50, end to end)"
  export RAMPPI_CACHE_DIR=/tmp/jit-rel
  row "RA 1024x300 precise" $cfg
  row "RA 1024x300 fast" $cfg --fast-math
  row "RA 1024x300 precise, params baked" $cfg --set controller.cuda.params=baked
  echo "== cold start (empty cache) and warm start"
  export RAMPPI_CACHE_DIR=/tmp/jit-cold
  rm -rf "$RAMPPI_CACHE_DIR"
  jit "cold RA 1024x300 precise" $cfg
  jit "warm RA 1024x300 precise" $cfg
  jit "new alpha 0.7 (a float parameter), after the above" $cfg --set controller.risk.alpha=0.7
  jit "cold RA 1024x300 fast" $cfg --fast-math
  jit "cold MPPI unicycle 2048" $uni
  jit "cold filtering RA 1024x300 precise" $filt
  echo "== the filter (iteration 0; after 1050 iterations)"
  export RAMPPI_CACHE_DIR=/tmp/jit-rel
  "$d/ramppi" bench $filt --iterations 1 --warmup 0 --diagnostics 2>&1 | grep "risk filter"
  "$d/ramppi" bench $filt --iterations 1000 --warmup 50 --diagnostics 2>&1 | grep -E "risk filter|iteration ms"
  row "filtering RA 1024x300 fast" $filt --fast-math
  echo "== CUDA tests"
  export RAMPPI_CACHE_DIR=/tmp/jit-tests
  # test_cuda reads the configured build's plugins/ and test_fixtures/ (<root>/build): the packed
  # build takes its place there, as in bench/gpu_issue28.sh
  [ -d "$root/build/test_fixtures" ] || { rm -rf "$root/build" && cp -r "$d" "$root/build"; }
  timeout 300 "$d/tests/test_cuda" > "$O/test_cuda.txt" 2>&1
  echo "test_cuda rc=$?"
  grep -E "test cases|assertions" "$O/test_cuda.txt"
  grep -B2 -A12 "ERROR" "$O/test_cuda.txt" | head -30
} 2>&1 | tee "$O/summary.txt"
