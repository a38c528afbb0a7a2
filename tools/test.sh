#!/usr/bin/env bash
# The whole test suite from a fresh machine: dependencies, build, ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install_deps.sh
tools/check_format.sh
tools/build.sh
cd build && ctest --output-on-failure -j"$(nproc)"
