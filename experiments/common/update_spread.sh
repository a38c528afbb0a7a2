#!/usr/bin/env bash
# How much the weighted first control sum_m w_m U^m_0 spreads over controller seeds at fixed
# states (experiments/2026-12-13-cpu-alpha-noise, 2026-12-14-boundary-in-risk-cost): per state x alpha x seed, 2 warm-up
# iterations and one more, M 1024 x N 300 on the CPU unless SAMPLES / ROLLOUTS say otherwise.
# WARMUP sets the warm-up iterations; EXTRA adds options to every `ramppi bench` (e.g.
# EXTRA="--set risk_cost.0.weight=0").
#   experiments/common/update_spread.sh CONFIG STATES_FILE "ALPHAS" BOUND PENALTY "SEEDS" > out.txt
set -euo pipefail
config=$1 states=$2 alphas=$3 bound=$4 penalty=$5 seeds=$6
source "$(dirname "$0")/state_loop.sh"
at_state() {
  local i=$1 state=$2 alpha seed
  for alpha in $alphas; do
    for seed in $seeds; do
      "$root/build/ramppi" bench "$config" --set controller.risk.alpha="$alpha" \
        --set controller.risk.bound="$bound" --set controller.risk.penalty="$penalty" \
        --set controller.seed="$seed" --samples "${SAMPLES:-1024}" --rollouts "${ROLLOUTS:-300}" \
        --state "$state" --iterations 1 --warmup "${WARMUP:-2}" ${EXTRA:-} --samples-csv "$work/s${i}_a${alpha}_seed${seed}.csv" > /dev/null
    done
  done
}
each_state "$states" at_state
/usr/bin/env python3 - "$work" <<'PY'
import csv, glob, os, re, statistics as st, sys
res = {}
for f in glob.glob(os.path.join(sys.argv[1], "*.csv")):
    s, a = re.search(r"s(\d+)_a([\d.]+)_seed", os.path.basename(f)).groups()
    rows = list(csv.DictReader(open(f)))
    w = [float(r["weight"]) for r in rows]
    nu = sum(1 for k in rows[0] if k.startswith("u0_"))
    u = [sum(float(r[f"u0_{j}"]) * wi for r, wi in zip(rows, w)) for j in range(nu)]
    res.setdefault((int(s), float(a)), []).append((u, 1.0 / sum(x * x for x in w)))
for (s, a), v in sorted(res.items()):
    cols = ", ".join(f"u0[{j}] mean {st.mean(x[0][j] for x in v):.3f} sd {st.stdev([x[0][j] for x in v]):.3f}"
                     for j in range(len(v[0][0])))
    print(f"state {s} alpha {a}: {len(v)} seeds, {cols}, ESS median {st.median(x[1] for x in v):.1f}")
PY
