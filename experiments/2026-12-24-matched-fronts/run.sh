#!/usr/bin/env bash
# The six searches of this folder (MPPI and RA-MPPI x Gaussian, uniform, impulse), niced, on the
# CPU backend's fused kernels, each with the same trial budget; each resumes where it stopped.
# Started with the tune files' 24 trials; after 30 minutes (3 to 7 trials each on the loaded
# machine) cut to 16 trials each with --trials (the resume route: the finished trials kept).
# MPPI's uniform and impulse searches were slower (half their trials failed, each failed run
# driving the full 150 s): at 23:20 UTC they were cut at 8 trials, and resumed to 16 on
# 2026-12-25 (this script as it is; the four finished searches had nothing left to do).
#   experiments/2026-12-24-matched-fronts/run.sh   (from anywhere; build/ built)
set -euo pipefail
cd "$(dirname "$0")"
R=../../build/ramppi
for t in tune_*.toml; do
  n=${t#tune_}
  n=${n%.toml}
  nice -n 10 "$R" tune "$t" --out "out_$n" --trials "${TRIALS:-16}" >> "$n.log" 2>&1 &
done
wait
