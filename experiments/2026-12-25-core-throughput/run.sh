#!/bin/bash
# The core's clock and vector throughput (microbenchmarks), then where the fused RA kernel's time
# goes (ramppi bench of configs/bench/ra_mppi_bicycle.toml with one part removed at a time).
#   experiments/2026-12-25-core-throughput/run.sh [BUILD (default build)]
# Run from the repository root on an idle machine; each line is one run's median.
set -e
cd "$(dirname "$0")/../.."
B=${1:-build}
here=experiments/2026-12-25-core-throughput
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for p in clk vec mix gather; do gcc -O2 -mavx512f -mavx512dq "$here/$p.c" -o "$tmp/$p"; "$tmp/$p"; done
src=configs/bench/ra_mppi_bicycle.toml
track="$(pwd)/configs/tracks/paper.toml"
sed "s|\.\./tracks/paper.toml|$track|" $src > "$tmp/full.toml"
# Without the obstacle and lateral-deviation costs; without the track boundary cost; Euler
# (1 derivative per step) instead of RK4 (4).
drop() { sed "/^\[\[cost\]\]\$/{N;/plugin = \"\($1\)\"/{N;d}}" "$tmp/full.toml"; }
drop 'obstacles\|lateral_deviation' > "$tmp/boundary_only.toml"
drop track_boundary > "$tmp/no_boundary.toml"
sed 's/integrator = "rk4"/integrator = "euler"/' "$tmp/full.toml" > "$tmp/euler.toml"
bench() { "$B/ramppi" bench "$@" --backend cpu --set controller.threads=1 --rollouts 100 --samples 1024 \
  --iterations 3 --warmup 1 2>&1 | grep -o 'median [0-9.]*'; }
for c in full boundary_only no_boundary euler; do echo "RA 1024x100x30 $c: $(bench "$tmp/$c.toml")"; done
echo "RA 1024x100x30 noise none: $(bench "$tmp/full.toml" --set 'disturbance={plugin="none"}')"
