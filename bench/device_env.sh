# Sourced by the bench/gpu_*.sh scripts: the device machine's setup for a build carried from
# the CPU machine (the device image has no Debian packages: build/deps holds libfmt and
# libtomlplusplus). The build's paths are absolute (/work/main), so the tree is linked there.
# Sets OUTDIR ($OUT, what comes back), b (the ramppi binary), cfg (the benchmark config),
# writes its fast-math twin to /tmp/fast.toml, and defines
#   bench LABEL ARGS...      one `ramppi bench` row (1000 iterations after 50; ITERS overrides)
#   sanitize SECONDS         compute-sanitizer memcheck and racecheck, split and block layouts
here=$(pwd)
if [ "$here" != /work/main ] && [ ! -e /work/main ]; then mkdir -p /work && ln -s "$here" /work/main; fi
cd /work/main
export LD_LIBRARY_PATH=/work/main/build/deps:${LD_LIBRARY_PATH:-}
export RAMPPI_CACHE_DIR=/tmp/jit-cache
OUTDIR=${OUT:-/tmp/ramppi-out}; mkdir -p "$OUTDIR"
b=./build/ramppi
cfg=configs/bench/ra_mppi_bicycle.toml
sed -e 's/^exploration = "integrated"/exploration = "integrated"\ncuda_fast_math = true/' \
    -e 's|"../tracks/paper.toml"|"/work/main/configs/tracks/paper.toml"|' $cfg > /tmp/fast.toml

bench() {
  local label=$1; shift
  printf '%-36s ' "$label"
  $b bench "$@" --iterations ${ITERS:-1000} --warmup 50 | grep -E "iteration ms" | sed 's/  iteration ms: //'
}
sanitize() {
  local limit=$1 layout tool
  for layout in split block; do
    for tool in memcheck racecheck; do
      RAMPPI_CUDA_RISK_LAYOUT=$layout timeout "$limit" compute-sanitizer --tool $tool --print-limit 20 \
        $b bench $cfg --iterations 1 --warmup 1 > "$OUTDIR/sanitizer_${tool}_$layout.txt" 2>&1
      echo "compute-sanitizer $tool ($layout layout) rc=$?: $(grep -E 'ERROR SUMMARY|RACECHECK SUMMARY' "$OUTDIR/sanitizer_${tool}_$layout.txt" | tail -1)"
    done
  done
}
