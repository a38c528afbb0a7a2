#!/usr/bin/env bash
# The per-call (`lanes`) path's gap to b863567, split into framework and plugin maths: b863567's
# dynamic bicycle source built against this SDK as an out-of-tree plugin, run in this build's
# `lanes` path, against b863567 (build-base) with the same plugin and against this build with the
# shipped bicycle. Usage, from the repository root with build/ and build-base/ (bench/cpu_wall.sh's
# trees): experiments/2026-12-25-per-call-gap/run.sh [ROUNDS]
set -eu
rounds=${1:-2}
w=$(mktemp -d)
git show b863567:plugins/dynamics/dynamic_bicycle.cpp |
  sed 's/"dynamic_bicycle"/"dynamic_bicycle_b863567"/' > "$w/old_bicycle.cpp"
g++ -O3 -DNDEBUG -fPIC -shared -std=c++20 -fvisibility=hidden -fvisibility-inlines-hidden \
  -I framework/include "$w/old_bicycle.cpp" -o "$w/ramppi_dynamic_bicycle_b863567.so"
sed -e "s#plugin_path = \[\]#plugin_path = [\"$w\"]#" \
    -e 's#plugin = "dynamic_bicycle"#plugin = "dynamic_bicycle_b863567"#' \
    -e "s#\"../tracks/paper.toml\"#\"$PWD/configs/tracks/paper.toml\"#" \
    configs/bench/ra_mppi_bicycle.toml > "$w/old_bicycle.toml"
run() {  # run TREE CONFIG ARGS...
  local t=$1 c=$2; shift 2
  LD_LIBRARY_PATH=$t/framework:$t/framework/sim:$t/framework/study "$t/ramppi" bench "$c" \
    --backend cpu --set controller.threads=1 "$@" 2>&1 | grep -o 'median [0-9.]*'
}
lanes=(--set 'controller.cpu.kernels="lanes"')
uptime
for size in "--rollouts 0 --samples 1024 --iterations 30 --warmup 3" \
            "--rollouts 100 --samples 1024 --iterations 3 --warmup 1"; do
  for r in $(seq "$rounds"); do
    echo "$size | b863567, its bicycle | $(run build-base configs/bench/ra_mppi_bicycle.toml $size)"
    echo "$size | lanes, b863567's bicycle | $(run build "$w/old_bicycle.toml" $size "${lanes[@]}")"
    echo "$size | lanes, shipped bicycle | $(run build configs/bench/ra_mppi_bicycle.toml $size "${lanes[@]}")"
  done
done
uptime
rm -rf "$w"
