#!/usr/bin/env bash
# On the device (carry build-rel from `bench/gpu_issue28.sh --pack build-m`), what this folder
# has not run yet at the paper's size: seed 2 of configs/studies/disturbances_speed.toml (the
# trade-off study's A = 10 points and MPPI baseline for its second documented seed, and Student-t)
# and seed 2 of configs/studies/risk_grid_speed_wide.toml, both at once (18 runs of 100 laps,
# about 6 minutes of one H100). The generated tracks are a call of their own:
# bench/gpu_generated_tracks.sh 560 (after cp -r build-rel build).
#   experiments/2026-12-25-paper-size-failures/run_rest.sh [SECONDS, default 540]
set -u
cd "$(dirname "$0")/../.."
[ -x build-rel/ramppi ] || { echo "no build-rel: bench/gpu_issue28.sh --pack build-m"; exit 1; }
rm -rf build && cp -r build-rel build
bench/gpu_race.sh "${1:-540}" configs/studies/disturbances_speed.toml disturbances_seed2 \
  --laps 100 --seeds 2 --set controller.cuda.fast_math=true > /tmp/disturbances_seed2.console 2>&1 &
bench/gpu_race.sh "${1:-540}" configs/studies/risk_grid_speed_wide.toml risk_grid_wide_seed2 \
  --laps 100 --seeds 2 --set controller.cuda.fast_math=true > /tmp/risk_grid_wide_seed2.console 2>&1 &
wait
cat /tmp/disturbances_seed2.console /tmp/risk_grid_wide_seed2.console
