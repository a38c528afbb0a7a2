# Sourced by the bench/gpu_*.sh scripts: the device machine's setup for a build carried from
# the CPU machine (the device image has no Debian packages: build/deps holds libfmt and
# libtomlplusplus). The build's paths are absolute (/work/main), so the tree is linked there.
# Sets OUTDIR ($OUT, what comes back), b (the ramppi binary), cfg (the benchmark config) and
# writes its fast-math twin to /tmp/fast.toml.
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
