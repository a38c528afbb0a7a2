#!/usr/bin/env bash
# Closed-loop studies on the GPU at the paper's size (docs/reproduction.md). Runs on a build
# carried from the CPU machine (build/deps: libfmt, libtomlplusplus). Each study's folder is
# tarred into $OUT (the device tool returns files at most two folders deep).
#   bench/gpu_race.sh SECONDS STUDY NAME [extra ramppi study args...]
set -u
source "$(dirname "$0")/device_env.sh"
limit=$1 study=$2 name=$3; shift 3
start=$(date +%s)
timeout "$limit" ./build/ramppi study "$study" --out "/tmp/runs/$name" --quiet --no-plot \
  --set controller.backend=cuda --set controller.samples=1024 --set controller.rollouts=300 \
  --set run.log_every=4 "$@" > "$OUTDIR/$name.txt" 2>&1
echo "study $name rc=$? wall $(( $(date +%s) - start )) s"
tail -n 25 "$OUTDIR/$name.txt"
tar -C /tmp/runs -czf "$OUTDIR/$name.tar.gz" "$name"
