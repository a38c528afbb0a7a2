#!/usr/bin/env bash
# Issue 21 on one device machine, in one call (docs/benchmarks.md, "Issue 21"): the builds of
# each step side by side on the same card, the CUDA parity tests of the last one, the cold and
# warm starts, a study of 20 parameter points. Builds carried from the CPU machine (only their
# binaries, libraries and plugins), each laid out as a build folder (ramppi, framework/,
# framework/sim/, framework/study/, plugins/), the libraries found through LD_LIBRARY_PATH:
#   build-s0  the commit before issue 21 (5c5afb0)
#   build-s1  step 2: only the launched kernels compiled, float parameters in constant memory
#   build-s2  step 3a: build-s1 with the last commit's libramppi_cuda.so, whose embedded SDK
#             headers draw Box-Muller's angle with sincospif (the bicycle plugin still s1's)
#   build-rel step 3b, the last commit: + the bicycle's sines and cosines as sincospif /
#             sinpif, the steering's once per step; with tests/test_cuda and deps/ (libfmt,
#             libtomlplusplus)
# Everything lands in $OUT (default /tmp/o): summary.txt (what stdout prints) and the logs.
#   bench/gpu_issue21.sh [STEPS...]      (default: s0 s1 s2 rel)
set -u
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
O=${OUT:-/tmp/o}
mkdir -p "$O"
steps=${*:-s0 s1 s2 rel}
deps=$root/build-rel/deps
cfg=configs/bench/ra_mppi_bicycle.toml
filt=configs/bench/ra_mppi_bicycle_filtering.toml
uni=configs/bench/mppi_unicycle.toml
dir() { [ "$1" = rel ] && echo build-rel || echo "build-$1"; }
R() {  # R STEP ARGS...: that build's ramppi
  local d=$root/$(dir "$1")
  shift
  LD_LIBRARY_PATH=$d/framework:$d/framework/sim:$d/framework/study:$deps "$d/ramppi" "$@"
}
row() {  # row STEP LABEL ARGS...: one bench row, 1000 iterations after 50
  local s=$1 label=$2
  shift 2
  printf '%-4s %-44s ' "$s" "$label"
  R "$s" bench "$@" --iterations "${ITERS:-1000}" --warmup 50 2>&1 | grep -E "iteration ms|rror" | sed 's/  iteration ms: //'
}
jit() {  # jit STEP LABEL ARGS...: the setup line of a short bench (compile or cache read)
  local s=$1 label=$2
  shift 2
  printf '%-4s %-44s ' "$s" "$label"
  R "$s" bench "$@" --iterations 3 --warmup 1 2>&1 | grep -E "setup|rror" |
    sed -E 's/.*setup \(plugins loaded, backend built\) ([0-9.]+) ms.*fused kernel (.*) in ([0-9.]+) ms, module.*/setup \1 ms, kernel \2 in \3 ms/'
}
{
nvidia-smi --query-gpu=name,driver_version,persistence_mode,clocks.max.sm --format=csv,noheader
date -u
echo "== speed, per step (median ms over 1000 after 50, end to end)"
for s in $steps; do
  export RAMPPI_CACHE_DIR=/tmp/jit-$s
  row "$s" "RA 1024x300 precise" $cfg
  row "$s" "RA 1024x300 fast" $cfg --fast-math
done

echo "== cold start (empty cache) and warm start"
for s in s0 rel; do
  export RAMPPI_CACHE_DIR=/tmp/jit-cold-$s
  rm -rf "$RAMPPI_CACHE_DIR"
  jit "$s" "cold RA 1024x300 precise" $cfg
  jit "$s" "warm RA 1024x300 precise" $cfg
  jit "$s" "new alpha (0.7; a plugin float), after the above" $cfg --set controller.risk.alpha=0.7
  jit "$s" "cold RA 1024x300 fast" $cfg --fast-math
  jit "$s" "cold RA 1024x100 precise (block)" $cfg --rollouts 100
  jit "$s" "cold MPPI 307200 precise" $cfg --rollouts 0 --samples 307200
  jit "$s" "cold MPPI unicycle 2048" $uni
  jit "$s" "cold filtering RA 1024x300 precise" $filt
done

echo "== CUDA tests (the last build)"
export RAMPPI_CACHE_DIR=/tmp/jit-tests
timeout 100 ./build-rel/tests/test_cuda > "$O/test_cuda.txt" 2>&1
echo "test_cuda rc=$?"
grep -E "test cases|assertions" "$O/test_cuda.txt"
grep -B2 -A12 "ERROR" "$O/test_cuda.txt" | head -40
grep -E "mean S rel|cache" "$O/test_cuda.txt" | head -8

echo "== a study of 20 parameter points (C_u x alpha), 4 workers, empty cache"
for b in s0 rel; do
  export RAMPPI_CACHE_DIR=/tmp/jit-study-$b
  rm -rf "$RAMPPI_CACHE_DIR" /tmp/study-$b
  t0=$(date +%s.%N)
  timeout 90 env LD_LIBRARY_PATH=$root/$(dir $b)/framework:$root/$(dir $b)/framework/sim:$root/$(dir $b)/framework/study:$deps \
    ./$(dir $b)/ramppi study bench/study_jit_20.toml --out /tmp/study-$b --quiet --no-plot > "$O/study_$b.txt" 2>&1
  rc=$?
  t1=$(date +%s.%N)
  echo "$b study rc=$rc wall $(awk "BEGIN { print $t1 - $t0 }") s, cubins compiled: $(ls "$RAMPPI_CACHE_DIR" 2>/dev/null | grep -c cubin)"
  tail -2 "$O/study_$b.txt"
done
echo "== variants of the last build"
export RAMPPI_CACHE_DIR=/tmp/jit-rel
row rel "RA 1024x300 precise, params baked" $cfg --set controller.cuda.params=baked
row rel "RA 1024x300 fast, params baked" $cfg --fast-math --set controller.cuda.params=baked
row rel "RA 1024x300 precise, max_registers 64" $cfg --set controller.cuda.max_registers=64
row rel "RA 1024x300 precise, -DRAMPPI_NO_LDG" $cfg --set 'controller.cuda.extra_flags="-DRAMPPI_NO_LDG"'
echo "== the filter at iteration 0 and after 20 iterations (the CPU backend's figures: docs/benchmarks.md)"
printf 'rel  filtering, iteration 0: '; R rel bench $filt --iterations 1 --warmup 0 --diagnostics | grep "risk filter"
printf 'rel  filtering, 20 iterations: '; R rel bench $filt --iterations 20 --warmup 0 --diagnostics | grep "risk filter"
echo "== the filter at the timed state (after 1050 iterations)"
for b in s0 rel; do
  export RAMPPI_CACHE_DIR=/tmp/jit-$b
  for c in $cfg $filt; do
    printf '%-4s %s precise: ' $b "$c"; R $b bench $c --iterations 1000 --warmup 50 --diagnostics | grep -E "risk filter|iteration ms" | tr '\n' ' '; echo
  done
done
echo "== more rows, s0 and the last build"
for b in s0 rel; do
  export RAMPPI_CACHE_DIR=/tmp/jit-$b
  row $b "RA 1024x100 precise" $cfg --rollouts 100
  row $b "RA 1024x100 fast" $cfg --rollouts 100 --fast-math
  row $b "MPPI 307200 precise" $cfg --rollouts 0 --samples 307200
  row $b "MPPI 307200 fast" $cfg --rollouts 0 --samples 307200 --fast-math
  row $b "filtering RA 1024x300 fast" $filt --fast-math
  row $b "MPPI unicycle 2048 K100" $uni
done
echo "== per kernel (events), last build"
export RAMPPI_CACHE_DIR=/tmp/jit-rel
R rel bench $cfg --set controller.cuda.profile=true --iterations 100 --warmup 5 2>&1 | grep profile
R rel bench $cfg --fast-math --set controller.cuda.profile=true --iterations 100 --warmup 5 2>&1 | grep profile
} 2>&1 | tee "$O/summary.txt"
