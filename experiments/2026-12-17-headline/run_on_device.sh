#!/usr/bin/env bash
# The headline on a device machine with a build carried from the CPU machine (bench/device_env.sh):
#   experiments/2026-12-17-headline/run_on_device.sh tune SECONDS     tuning.toml, then choose.py
#   experiments/2026-12-17-headline/run_on_device.sh evaluate SECONDS "SETS"   evaluate.toml
# Each study folder is tarred into $OUT.
set -u
here=experiments/2026-12-17-headline
source "$(dirname "$0")/../../bench/device_env.sh"
mode=$1 limit=$2
paper=(--set controller.backend=cuda --set controller.samples=1024 --set controller.rollouts=300
       --set controller.cuda.fast_math=true --set run.log_every=4)
start=$(date +%s)
if [ "$mode" = tune ]; then
  timeout "$limit" $b study $here/tuning.toml --out /tmp/runs/tuning --quiet --no-plot "${paper[@]}" > "$OUTDIR/tuning.txt" 2>&1
  echo "tuning rc=$? wall $(( $(date +%s) - start )) s"
  python3 $here/choose.py /tmp/runs/tuning/results.csv $here/tuning.toml | tee "$OUTDIR/choose.txt"
  tar -C /tmp/runs -czf "$OUTDIR/tuning.tar.gz" tuning
else
  read -r -a sets <<< "$3"
  timeout "$limit" $b study $here/evaluate.toml --out /tmp/runs/evaluate --quiet --no-plot "${paper[@]}" "${sets[@]}" > "$OUTDIR/evaluate.txt" 2>&1
  echo "evaluate rc=$? wall $(( $(date +%s) - start )) s"
  tail -n 30 "$OUTDIR/evaluate.txt"
  tar -C /tmp/runs -czf "$OUTDIR/evaluate.tar.gz" evaluate
fi
