#!/usr/bin/env bash
# Which samples each alpha's weights pick, measured on the same samples and disturbed rollouts
# (experiments/2026-12-14-cpu-risk-probe). At each state: WARM iterations with
# the config at WARM_ALPHA, then the last iteration again with `ramppi bench --probe` under
# CVaR alpha 0.5, CVaR alpha 0.9 and the chance metric (the fraction of a sample's N rollouts
# that collide: some step's risk cost above 0.5). risk_probe.py then compares, per state,
# the collision probability of the samples each alpha's weights pick.
#   experiments/2026-12-14-cpu-risk-probe/risk_probe.sh CONFIG STATES_FILE WARM_ALPHA BOUND PENALTY > out.txt
# KEEP=DIR keeps the per-state sample CSVs there (default: a temp folder, removed); EXTRA adds
# options to every `ramppi bench` (e.g. EXTRA="--set world.random_obstacles.seed=5").
set -euo pipefail
config=$1 states=$2 warm_alpha=$3 bound=$4 penalty=$5
source "$(dirname "$0")/../common/state_loop.sh"
at_state() {
  local i=$1 state=$2
  "$root/build/ramppi" bench "$config" --set controller.risk.alpha="$warm_alpha" \
    --set controller.risk.bound="$bound" --set controller.risk.penalty="$penalty" \
    --samples "${SAMPLES:-1024}" --rollouts "${ROLLOUTS:-300}" --state "$state" \
    --iterations 1 --warmup "${WARM:-4}" ${EXTRA:-} --samples-csv "$work/state$i.csv" \
    --probe controller.risk.alpha=0.5 --probe controller.risk.alpha=0.9 \
    --probe "controller.risk={plugin=\"chance\", mode=\"any_step\", threshold=0.5, bound=$bound, penalty=$penalty}" \
    > /dev/null
  echo "state $i: $state"
}
each_state "$states" at_state
echo "warm-up: ${WARM:-4} iterations at alpha $warm_alpha; C_u $bound, A $penalty; M ${SAMPLES:-1024} x N ${ROLLOUTS:-300}${EXTRA:+; $EXTRA}"
/usr/bin/env python3 "$root/experiments/2026-12-14-cpu-risk-probe/risk_probe.py" "$work"/state*.csv
