#!/usr/bin/env bash
# The whole test suite from a fresh machine: dependencies, build, ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install_deps.sh --slurm
tools/check_format.sh
tools/build.sh
# A one-node Slurm for the Slurm executor's test (tests/slurm); without root it cannot start and
# that test says so and skips.
if [ "$(id -u)" -eq 0 ]; then tools/start_local_slurm.sh || echo "warning: the local Slurm did not start"; fi
cd build && ctest --output-on-failure -j"$(nproc)"
