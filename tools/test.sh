#!/usr/bin/env bash
# The whole test suite from a fresh machine (CI runs this, on 2 cores, no GPU): dependencies,
# format check, build, ctest; then the same suite under ASan + UBSan with CUDA off
# (tools/sanitize.sh) and a bounded fuzzing run of the config, track and study loaders
# (tools/fuzz.sh, 120 s). Each step prints its wall time (docs/testing.md gives the measured ones).
#
#   tools/test.sh [--no-sanitize] [--no-fuzz] [--fuzz-seconds N]
set -euo pipefail
cd "$(dirname "$0")/.."
sanitize=1 fuzz=1 fuzz_seconds=120
while [ $# -gt 0 ]; do
  case "$1" in
    --no-sanitize) sanitize=0 ;;
    --no-fuzz) fuzz=0 ;;
    --fuzz-seconds) fuzz_seconds=${2:?--fuzz-seconds needs a number}; shift ;;
    *) echo "test.sh: unknown option $1 (--no-sanitize, --no-fuzz, --fuzz-seconds N)" >&2; exit 2 ;;
  esac
  shift
done
step() {
  local name=$1
  shift
  local t0=$SECONDS
  echo "== test.sh: $name"
  "$@"
  echo "== test.sh: $name: $((SECONDS - t0)) s"
}
step "dependencies" tools/install_deps.sh --slurm --fuzz
step "format" tools/check_format.sh
step "build" tools/build.sh
# A one-node Slurm for the Slurm executor's test (tests/slurm); without root it cannot start and
# that test says so and skips.
if [ "$(id -u)" -eq 0 ]; then
  step "local Slurm" bash -c 'tools/start_local_slurm.sh || echo "warning: the local Slurm did not start"'
fi
step "tests" bash -c 'cd build && ctest --output-on-failure -j"$(nproc)"'
if [ "$sanitize" = 1 ]; then step "tests under ASan + UBSan" tools/sanitize.sh; fi
if [ "$fuzz" = 1 ]; then step "fuzzing" tools/fuzz.sh "$fuzz_seconds"; fi
echo "== test.sh: all passed in $SECONDS s"
