#!/usr/bin/env bash
# On the device (carry build-rel from `bench/gpu_issue28.sh --pack build-m`): the shipped
# trade-off and risk-grid studies' RA-MPPI points at the paper's documented size (100 laps of
# seed 1, M 1024 x N 300, CUDA, fast math), both studies at once; their tables and results
# come back as tarballs in $OUT.
#   experiments/2026-12-25-paper-size-failures/run.sh [SECONDS, default 450]
set -u
cd "$(dirname "$0")/../.."
[ -x build-rel/ramppi ] || { echo "no build-rel: bench/gpu_issue28.sh --pack build-m"; exit 1; }
rm -rf build && cp -r build-rel build
here=experiments/2026-12-25-paper-size-failures
for s in tradeoff_a3_a1 risk_grid_ra; do
  bench/gpu_race.sh "${1:-450}" $here/$s.toml $s --laps 100 --seeds 1 \
    --set controller.cuda.fast_math=true > /tmp/$s.console 2>&1 &
done
wait
cat /tmp/tradeoff_a3_a1.console /tmp/risk_grid_ra.console
