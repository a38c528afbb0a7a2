#!/usr/bin/env bash
# The risk filter at given states, over a grid of C_u and alpha (experiments/2026-12-13-cpu-risk-filter): one `ramppi bench --diagnostics` line per state x bound x alpha, on the CPU
# backend at the paper's size unless SAMPLES / ROLLOUTS say otherwise.
#   experiments/2026-12-13-cpu-risk-filter/filter_diagnostics.sh CONFIG STATES_FILE "BOUNDS" "ALPHAS" PENALTY > out.txt
# STATES_FILE: one comma-separated state per line (e.g. from a run's log.csv).
set -euo pipefail
config=$1 states=$2 bounds=$3 alphas=$4 penalty=$5
root=$(cd "$(dirname "$0")/../.." && pwd)
while read -r state; do
  [ -n "$state" ] || continue
  for bound in $bounds; do
    for alpha in $alphas; do
      line=$("$root/build/ramppi" bench "$config" --set controller.risk.alpha="$alpha" \
             --set controller.risk.bound="$bound" --set controller.risk.penalty="$penalty" \
             --samples "${SAMPLES:-1024}" --rollouts "${ROLLOUTS:-300}" \
             --state "$state" --diagnostics --iterations 1 --warmup 4 | grep "risk filter")
      echo "state $state C_u $bound alpha $alpha A $penalty: $line"
    done
  done
done < "$states"
