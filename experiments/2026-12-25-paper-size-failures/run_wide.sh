#!/usr/bin/env bash
# On the device (carry build-rel): risk_grid_wide_ra.toml at the paper's size (100 laps of
# seed 1, M 1024 x N 300, CUDA, fast math); the table and results come back in $OUT.
#   experiments/2026-12-25-paper-size-failures/run_wide.sh [SECONDS, default 295]
set -u
cd "$(dirname "$0")/../.."
[ -x build-rel/ramppi ] || { echo "no build-rel: bench/gpu_issue28.sh --pack build-m"; exit 1; }
rm -rf build && cp -r build-rel build
bench/gpu_race.sh "${1:-295}" experiments/2026-12-25-paper-size-failures/risk_grid_wide_ra.toml \
  risk_grid_wide_ra --laps 100 --seeds 1 --set controller.cuda.fast_math=true
