#!/bin/sh
# Instructions per controller iteration of the CPU backend (valgrind callgrind, counted inside
# Controller::compute() only, 1 worker thread): repeatable on a loaded machine, unlike wall
# time. Usage: bench/cpu_callgrind.sh [RAMPPI] [extra bench args, e.g. --set controller.cpu.kernels="scalar"]
# The RA-MPPI case runs at M 64 (instructions scale with M x N x K); docs/benchmarks.md scales it.
set -e
cd "$(dirname "$0")/.."
R=${1:-build-c/ramppi}
[ $# -gt 0 ] && shift
ITER=1
run() {
  name=$1; shift
  out=$(mktemp)
  valgrind --tool=callgrind --callgrind-out-file=/dev/null --toggle-collect='ramppi::Controller::compute(*)' \
    $R bench "$@" --backend cpu --set controller.threads=1 --iterations $ITER --warmup 0 $EXTRA >/dev/null 2>"$out" || { cat "$out"; exit 1; }
  ir=$(grep -o 'Collected : [0-9]*' "$out" | grep -o '[0-9]*$')
  rm -f "$out"
  echo "$name: $((ir / ITER)) instructions per iteration"
}
EXTRA="$*"
run "unicycle M 2048 K 100" configs/bench/mppi_unicycle.toml
run "bicycle M 1024 K 30" configs/bench/ra_mppi_bicycle.toml --rollouts 0 --samples 1024
run "RA bicycle M 64 x N 100 x K 30" configs/bench/ra_mppi_bicycle.toml --rollouts 100 --samples 64
run "race M 256 x N 8 (rk4 x 2)" configs/ra_mppi_race.toml
