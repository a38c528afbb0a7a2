#!/usr/bin/env bash
# The local executor on one GPU against the runner before it (issue 16's measurement): one
# small paper-size grid (configs/studies/risk_grid_speed.toml: C_u x alpha, 9 RA-MPPI points
# and the MPPI baseline, 3 laps, M 1024 x N 300, fast math) run by
#   BASE  a build of the commit before the executors (today's runner: all points at once on
#         the GPU, workers = cores capped at the points),
#   NEW   this build the same way (no --gpus), with --gpus 0 (one run at a time on device 0),
#         and with --gpus 0 --workers W (W at once, as BASE does);
# wall time of each (at most LIMIT s, default 120) and results.csv compared (wall-clock columns
# aside); AGAIN=1 runs BASE a second time (the noise). Then --gpus all, and
# controller.cuda.device = 1 on a machine of one GPU (an error that says so).
# Builds carried from the CPU machine: NEW (default build-cuda) and BASE (default build-base),
# their libraries found beside the binaries, libfmt and libtomlplusplus in NEW/deps. Made with
#   cmake -S . -B build-cuda -DCMAKE_BUILD_TYPE=Release -DRAMPPI_CUDA=ON
#   cmake --build build-cuda --target ramppi_cli ramppi_plugins ramppi_cuda
#   mkdir -p build-cuda/deps && cp -a /lib/x86_64-linux-gnu/lib{fmt.so.9,tomlplusplus.so.3}* build-cuda/deps/
# and the same from `git archive b863567` (the commit before the executors) into build-base
# (its ramppi, framework/{,sim/,study/}*.so*, plugins/); carry both (about 20 MB).
#   bench/gpu_executors.sh [NEW BASE]
set -u
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
new=${1:-build-cuda} base=${2:-build-base}
OUTDIR=${OUT:-/tmp/ramppi-out}; mkdir -p "$OUTDIR"
export RAMPPI_CACHE_DIR=/tmp/jit-cache
libs() { echo "$root/$1/framework:$root/$1/framework/sim:$root/$1/framework/study:$root/$new/deps"; }
NEW=(env LD_LIBRARY_PATH="$(libs "$new")" "./$new/ramppi")
BASE=(env LD_LIBRARY_PATH="$(libs "$base")" "./$base/ramppi")
nvidia-smi --query-gpu=name,driver_version,clocks.max.sm --format=csv,noheader | tee "$OUTDIR/gpu.txt"
study=configs/studies/risk_grid_speed.toml
sets=(--set controller.backend=cuda --set controller.samples=1024 --set controller.rollouts=300
      --set controller.cuda.fast_math=true --set run.log_every=4 --quiet --no-plot)
masked() {  # results.csv without wall_s and iteration_ms_* (split at every comma: alike for both)
  awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) if ($i == "wall_s" || $i ~ /^iteration_ms/) w[i] = 1; print; next }
           { for (i in w) $i = "*"; print }' OFS=, "$1"
}
timed() {  # LABEL COMMAND...
  local label=$1; shift
  local t0=$(date +%s.%N)
  timeout "${LIMIT:-120}" "$@" > "$OUTDIR/$label.txt" 2>&1
  local rc=$?
  printf '%-28s rc=%d wall %.1f s  (%s)\n' "$label" $rc "$(awk "BEGIN { print $(date +%s.%N) - $t0 }")" \
    "$(grep -m1 -o '[0-9]* workers.*' "$OUTDIR/$label.txt")"
}
# A first run of each kernel compiles it (the cache then serves every run): warm it outside the timings.
timeout 90 "${NEW[@]}" study $study --out /tmp/warm --seeds 9 --laps 1 "${sets[@]}" > "$OUTDIR/warm.txt" 2>&1
echo "warm-up (every kernel compiled once) rc=$?"
{
timed base            "${BASE[@]}" study $study --out /tmp/base "${sets[@]}"
timed new             "${NEW[@]}" study $study --out /tmp/new "${sets[@]}"
timed new-gpus0       "${NEW[@]}" study $study --out /tmp/new-gpus0 --gpus 0 "${sets[@]}"
w=$(grep -o '[0-9]* workers' "$OUTDIR/base.txt" | head -1 | cut -d' ' -f1)
timed new-gpus0-workers "${NEW[@]}" study $study --out /tmp/new-gpus0-w --gpus 0 --workers "${w:-10}" "${sets[@]}"
[ -n "${AGAIN:-}" ] && timed base-again "${BASE[@]}" study $study --out /tmp/base2 "${sets[@]}"
masked /tmp/base/results.csv > /tmp/base.masked
for d in base2 new new-gpus0 new-gpus0-w; do
  [ -f /tmp/$d/results.csv ] || continue
  masked /tmp/$d/results.csv > /tmp/$d.masked
  if cmp -s /tmp/base.masked /tmp/$d.masked; then echo "results.csv $d = base (bit for bit, wall-clock columns aside), $(($(wc -l < /tmp/$d/results.csv) - 1)) rows"
  else echo "results.csv $d DIFFERS from base:"; diff /tmp/base.masked /tmp/$d.masked | head -8; fi
done
grep -h "GPU 0" "$OUTDIR/new-gpus0.txt" | head -3
"${NEW[@]}" study $study --out /tmp/all --seeds 9 --laps 1 --gpus all "${sets[@]}" 2>&1 | grep -E "workers|GPU" | head -3
"${NEW[@]}" run configs/ra_mppi_race_speed.toml --out /tmp/dev1 --set controller.backend=cuda \
  --set controller.cuda.device=1 --duration 1 --quiet > /tmp/dev1.txt 2>&1
echo "controller.cuda.device = 1: rc=$? $(tail -1 /tmp/dev1.txt)"
} 2>&1 | tee "$OUTDIR/summary.txt"
cp /tmp/base/results.csv "$OUTDIR/results_base.csv"; cp /tmp/new-gpus0/results.csv "$OUTDIR/results_new_gpus0.csv"
