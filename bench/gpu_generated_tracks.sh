#!/usr/bin/env bash
# The generated-track benchmark at the paper's size on one GPU (docs/reproduction.md,
# "Generated tracks"): configs/studies/generated_tracks.toml, 20 tracks x 4 disturbances x
# RA-MPPI / MPPI = 160 runs of 1 warm-up + LAPS scored laps (default 12), M 1024 x N 300 with
# fast math, MPPI with the same 307 200 trajectories. Sized from gpu_race.sh's rate (twelve runs
# of 100 laps share an H100 in about 3.5 minutes, about 5.7 laps a second): 160 x 13 laps is
# about 6 minutes of laps plus the runs' starts, about 8 minutes in all. Runs on a build carried
# from the CPU machine (build/deps: libfmt, libtomlplusplus); the study folder is tarred into
# $OUT (the device has no python: run tools/generated_tracks_summary.py on the tarball here).
#   bench/gpu_generated_tracks.sh [SECONDS (default 560)] [extra ramppi study args...]
#   e.g. LAPS=6 bench/gpu_generated_tracks.sh 300        # a shorter try
set -u
source "$(dirname "$0")/device_env.sh"
limit=${1:-560}; shift || true
laps=${LAPS:-12}
name=generated_tracks_gpu
nvidia-smi --query-gpu=name,driver_version,persistence_mode,clocks.max.sm --format=csv,noheader | tee "$OUTDIR/gpu.txt"
start=$(date +%s)
timeout "$limit" ./build/ramppi study configs/studies/generated_tracks.toml --out "/tmp/runs/$name" \
  --quiet --no-plot --laps "$laps" \
  --set controller.backend=cuda --set controller.samples=1024 --set controller.rollouts=300 \
  --set controller.cuda.fast_math=true --set run.log_every=4 "$@" > "$OUTDIR/$name.txt" 2>&1
rc=$?
echo "study $name rc=$rc wall $(( $(date +%s) - start )) s (laps $laps; rc 124: the time limit, the folder resumes)"
tail -n 25 "$OUTDIR/$name.txt"
# Without the per-step logs (the summary needs results.csv and the points' world.json).
tar -C /tmp/runs --exclude=log.csv --exclude='log.csv.tmp' -czf "$OUTDIR/$name.tar.gz" "$name"
ls -la "$OUTDIR/$name.tar.gz"
