#!/usr/bin/env bash
# How much the Monte-Carlo error of rho moves the MPPI weights (experiments/2026-12-13-cpu-alpha-noise). At each state and alpha, one iteration from the config's initial
# mean sequence with N and with 10 N rollouts: the same M samples and S (the exploration
# stream does not depend on N), rho from fewer or more disturbed rollouts. Then, per
# (state, alpha): rank correlation of rho, its rms error, the total-variation distance between
# the two weight vectors, and the effective sample sizes (risk_filter_noise.py beside this script).
#   experiments/2026-12-13-cpu-alpha-noise/risk_filter_noise.sh CONFIG STATES_FILE "ALPHAS" BOUND PENALTY [N] > out.txt
set -euo pipefail
config=$1 states=$2 alphas=$3 bound=$4 penalty=$5 N=${6:-300}
source "$(dirname "$0")/../common/state_loop.sh"
at_state() {
  local i=$1 state=$2 alpha n
  for alpha in $alphas; do
    for n in "$N" $((10 * N)); do
      "$root/build/ramppi" bench "$config" --set controller.risk.alpha="$alpha" \
        --set controller.risk.bound="$bound" --set controller.risk.penalty="$penalty" \
        --samples "${SAMPLES:-1024}" --rollouts "$n" --state "$state" \
        --iterations 1 --warmup 0 --samples-csv "$work/state${i}_alpha${alpha}_n${n}.csv" > /dev/null
    done
  done
}
each_state "$states" at_state
/usr/bin/env python3 "$root/experiments/2026-12-13-cpu-alpha-noise/risk_filter_noise.py" "$work" "$N"
