#!/usr/bin/env bash
# The whole test suite from a fresh machine (CI runs this, on 2 cores, no GPU): dependencies,
# build, ctest; then the same suite under ASan + UBSan with CUDA off (tools/sanitize.sh) and a
# bounded fuzzing run of the config, track and study loaders (tools/fuzz.sh, 120 s). Each step
# prints its wall time. RAMPPI_TEST_SANITIZE=0 or RAMPPI_TEST_FUZZ=0 skip a step;
# RAMPPI_FUZZ_SECONDS sets the fuzzing time.
set -euo pipefail
cd "$(dirname "$0")/.."
step() {
  local name=$1
  shift
  local t0=$SECONDS
  echo "== test.sh: $name"
  "$@"
  echo "== test.sh: $name: $((SECONDS - t0)) s"
}
step "dependencies" tools/install_deps.sh
step "build" tools/build.sh
step "tests" bash -c 'cd build && ctest --output-on-failure -j"$(nproc)"'
if [ "${RAMPPI_TEST_SANITIZE:-1}" != 0 ]; then step "tests under ASan + UBSan" tools/sanitize.sh; fi
if [ "${RAMPPI_TEST_FUZZ:-1}" != 0 ]; then step "fuzzing" tools/fuzz.sh "${RAMPPI_FUZZ_SECONDS:-120}"; fi
echo "== test.sh: all passed in $SECONDS s"
