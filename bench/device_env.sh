# Sourced by the bench/gpu_*.sh scripts: the device machine's setup for a build carried from
# the CPU machine (the device image has no Debian packages: build/deps holds libfmt and
# libtomlplusplus). Works from wherever the checkout is: it changes to the checkout that holds
# this script and finds the build's libraries there (the plugins and the CUDA backend are found
# beside libramppi.so). The test binaries read their configs from the source folder
# the build was configured in (a compiled-in path): configure the build in a checkout at the
# same path as the device's, or expect test_cuda to fail to find its configs.
# Sets root (the checkout), OUTDIR ($OUT, what comes back), b (the ramppi binary), cfg (the
# benchmark config), writes its fast-math twin to /tmp/fast.toml, and defines
#   bench LABEL ARGS...      one `ramppi bench` row (1000 iterations after 50; ITERS overrides)
#   sanitize SECONDS         compute-sanitizer memcheck and racecheck, split and block layouts
#   with_build DIR           the ramppi binary of another build folder (e.g. BASELINE=build-v4)
#                            with that build's own libraries
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
export LD_LIBRARY_PATH="$root/build/framework:$root/build/framework/sim:$root/build/framework/study:$root/build/deps${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
export RAMPPI_CACHE_DIR=/tmp/jit-cache
configured=$(sed -n 's/^ramppi_SOURCE_DIR:STATIC=//p' build/CMakeCache.txt 2>/dev/null)
if [ -n "$configured" ] && [ "$configured" != "$root" ]; then
  echo "note: the build was configured in $configured, the checkout is $root: the tests read their configs from $configured" >&2
fi
OUTDIR=${OUT:-/tmp/ramppi-out}; mkdir -p "$OUTDIR"
b=./build/ramppi
cfg=configs/bench/ra_mppi_bicycle.toml
sed -e 's/^\[controller\]/[controller.cuda]\nfast_math = true\n\n[controller]/' \
    -e "s|\"../tracks/paper.toml\"|\"$root/configs/tracks/paper.toml\"|" $cfg > /tmp/fast.toml

bench() {
  local label=$1; shift
  printf '%-36s ' "$label"
  $b bench "$@" --iterations ${ITERS:-1000} --warmup 50 | grep -E "iteration ms" | sed 's/  iteration ms: //'
}
sanitize() {
  local limit=$1 layout tool
  for layout in split block; do
    for tool in memcheck racecheck; do
      timeout "$limit" compute-sanitizer --tool $tool --print-limit 20 \
        $b bench $cfg --set controller.cuda.risk_layout=$layout --iterations 1 --warmup 1 > "$OUTDIR/sanitizer_${tool}_$layout.txt" 2>&1
      echo "compute-sanitizer $tool ($layout layout) rc=$?: $(grep -E 'ERROR SUMMARY|RACECHECK SUMMARY' "$OUTDIR/sanitizer_${tool}_$layout.txt" | tail -1)"
    done
  done
}
with_build() {
  echo "env LD_LIBRARY_PATH=$root/$1/framework:$root/build/deps ./$1/ramppi"
}
