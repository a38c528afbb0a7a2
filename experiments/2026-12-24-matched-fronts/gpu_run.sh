#!/usr/bin/env bash
# Issue 28, the GPU confirmation of the CPU-size fronts of experiments/2026-12-24-matched-fronts:
# every front point of each search (MPPI and RA-MPPI x Gaussian, uniform, impulse; front.csv)
# run as its own study (the folder's study_<controller>_<disturbance>.toml with the point's
# values as --set) at the paper's size, M 1024 x N 300 with fast math on the CUDA backend, MPPI
# with the same 307 200 trajectories, on seeds no search or evaluation saw (21-24), LAPS laps
# (default 25; about 6 minutes of one H100 for about 20 points, from gpu_race.sh's rate of
# about 5.7 laps a second with a dozen runs at once). The study folders (without the per-step
# logs) come back as a tarball. Carry the build: bench/gpu_issue28.sh --pack build (build-rel).
#   experiments/2026-12-24-matched-fronts/gpu_run.sh [SECONDS (default 540)]
set -u
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
cd "$root"
if [ -x build-rel/ramppi ] && [ ! -x build/ramppi ]; then cp -r build-rel build; fi
source bench/device_env.sh
limit=${1:-540}
laps=${LAPS:-25}
seeds=${SEEDS:-21,22,23,24}
workers=${WORKERS:-2}
# The study files cap a run at 150 s (their 3 tuning laps); LAPS laps need up to 15 s each.
duration=${DURATION:-$(( laps * 15 + 20 ))}
exp=experiments/2026-12-24-matched-fronts
runs=/tmp/runs/${NAME:-matched_fronts_gpu}
mkdir -p "$runs"
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | tee "$OUTDIR/gpu.txt"
start=$(date +%s)
pids=()
for d in gaussian uniform impulse; do
  for c in mppi ra_mppi; do
    f=$exp/out_${c}_$d/front.csv
    [ -f "$f" ] || { echo "no $f" | tee -a "$OUTDIR/fronts_gpu.txt"; continue; }
    # The front's searched keys are its dotted columns; one --set per key and point.
    awk -F, -v n="${c}_$d" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i ~ /\./) k[i] = $i; next }
      { s = ""; for (i in k) s = s " --set " k[i] "=" $i; print n "-trial" $1 s }' "$f" > "$runs/${c}_$d.points"
    while read -r name sets; do
      # ONLY (an extended regex of point names, e.g. 'mppi_uniform-trial3[23]') runs a subset.
      [[ -z "${ONLY:-}" || "$name" =~ ^(${ONLY:-})$ ]] || continue
      # shellcheck disable=SC2086
      timeout "$limit" ./build/ramppi study "$exp/study_${c}_$d.toml" --out "$runs/$name" \
        --quiet --no-plot --seeds "$seeds" --laps "$laps" --workers "$workers" $sets \
        --set controller.backend=cuda --set controller.samples=1024 --set controller.rollouts=300 \
        --set controller.cuda.fast_math=true --set run.log_every=4 --set run.duration_s="$duration" > "$runs/$name.txt" 2>&1 &
      pids+=($!)
      echo "$name:$sets" >> "$OUTDIR/fronts_gpu.txt"
    done < "$runs/${c}_$d.points"
  done
done
for p in "${pids[@]}"; do wait "$p"; done
echo "wall $(( $(date +%s) - start )) s (seeds $seeds, $laps laps; a study cut by the time limit resumes)" | tee -a "$OUTDIR/fronts_gpu.txt"
tar -C /tmp/runs --exclude=log.csv --exclude='log.csv.tmp' -czf "$OUTDIR/${NAME:-matched_fronts_gpu}.tar.gz" "${NAME:-matched_fronts_gpu}"
ls -la "$OUTDIR/${NAME:-matched_fronts_gpu}.tar.gz"
