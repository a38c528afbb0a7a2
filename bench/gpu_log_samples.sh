#!/usr/bin/env bash
# The cost of [run] log_samples on the CUDA backend (issue 29): the racing config at the
# paper's size (M 1024 x N 300) in closed loop for 10 s, without logged samples and with 32,
# interleaved three times; per run the wall time of the whole run and the median iteration
# (summary.json: Controller::compute only), and a check that samples.npz loads with the
# shapes it should have. Needs a GPU and a build with CUDA in build/ (tools/build.sh).
#   bench/gpu_log_samples.sh [RAMPPI]     -> $OUT/log_samples.txt (or /tmp/o)
set -u
cd "$(dirname "$0")/.."
R=${1:-build/ramppi}
O=${OUT:-/tmp/o}
mkdir -p "$O"
f=$O/log_samples.txt
cfg=configs/ra_mppi_race.toml
common=(--set controller.backend=cuda --set controller.samples=1024 --set controller.rollouts=300
        --duration 10 --quiet)
"$R" run "$cfg" --out "$O/warm" "${common[@]}" >/dev/null 2>&1  # the kernel compile, cached
for rep in 1 2 3; do
  for k in 0 32; do
    d=$O/run_k${k}_$rep
    t0=$(date +%s.%N)
    "$R" run "$cfg" --out "$d" "${common[@]}" --set run.log_samples=$k >/dev/null 2>"$d.err"
    t1=$(date +%s.%N)
    it=$(grep -o '"iteration_ms_median": [0-9.]*' "$d/summary.json" | grep -o '[0-9.]*$')
    n=$(grep -o '"iterations": [0-9]*' "$d/summary.json" | grep -o '[0-9]*$')
    printf 'log_samples %2d rep %d: wall %.2f s for %s iterations, iteration median %s ms\n' \
      "$k" "$rep" "$(awk "BEGIN{print $t1 - $t0}")" "$n" "$it" | tee -a "$f"
  done
done
# The device image's numpy is in the python3 on PATH (its /usr/bin/python3 has none).
"${PYTHON:-python3}" - "$O/run_k32_1/samples.npz" <<'PY' 2>&1 | tee -a "$f"
import sys
import numpy as np
z = np.load(sys.argv[1])
print("samples.npz:", {k: z[k].shape for k in ("t", "xy", "rho", "mean_xy")},
      "M", int(z["samples"]), "penalised median", float(np.median(z["penalised"])),
      "ESS median", float(np.median(z["ess"])),
      "paths start at the state:", bool(np.allclose(z["xy"][:, :, 0], z["state"][:, None, :2])))
PY
