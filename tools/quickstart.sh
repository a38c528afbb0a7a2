#!/usr/bin/env bash
# From nothing to the main result: dependencies, build, the default study (a small version of
# the paper's first study: RA-MPPI vs MPPI on the paper's track with 10 obstacles under
# Gaussian disturbance), its table on stdout and its plots in out/quickstart/.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install_deps.sh
tools/build.sh
build/ramppi study configs/studies/quick.toml --out out/quickstart
echo "plots and results: out/quickstart/ (results.csv, aggregate.csv, *.png, points/)"
