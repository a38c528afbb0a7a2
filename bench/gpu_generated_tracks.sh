#!/usr/bin/env bash
# The generated-track benchmark at the paper's size on one GPU (docs/reproduction.md,
# "Generated tracks"): configs/studies/generated_tracks.toml, 20 tracks x 4 disturbances x
# RA-MPPI / MPPI = 160 runs of 1 warm-up + LAPS scored laps (default 10), M 1024 x N 300 with
# fast math, MPPI with the same 307 200 trajectories. Measured: 160 x 11 laps took 379 s of one
# H200 (2026-12-25; 16 workers), inside one 10-minute device call with room. Runs on a build carried
# from the CPU machine (build/deps: libfmt, libtomlplusplus); the study folder is tarred into
# $OUT (the device has no python: run tools/generated_tracks_summary.py on the tarball here).
#   bench/gpu_generated_tracks.sh [SECONDS (default 560)] [extra ramppi study args...]
#   e.g. LAPS=6 bench/gpu_generated_tracks.sh 300        # a shorter try
set -u
source "$(dirname "$0")/device_env.sh"
limit=${1:-560}; shift || true
laps=${LAPS:-10}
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
