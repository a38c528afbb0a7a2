#!/usr/bin/env bash
# Configures and builds ramppi into build/ (Release). With the CUDA toolkit at
# /usr/local/cuda the CUDA backend is built too (it runs only where a GPU is).
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH=/usr/local/cuda/bin:$PATH
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release ${RAMPPI_CMAKE_ARGS:-} >/dev/null
cmake --build build -j"$(nproc)"
