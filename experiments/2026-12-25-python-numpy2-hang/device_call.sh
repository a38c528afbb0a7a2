#!/usr/bin/env bash
# one device call: CUDA tests of HEAD, then the Python hang diagnosis, then the deadlock tests
set -u
root=$(pwd); O=${OUT:-/tmp/o}; mkdir -p $O
rm -rf build && cp -r build-rel build
export LD_LIBRARY_PATH=$root/build/framework:$root/build/framework/sim:$root/build/framework/study:$root/build/deps
{ nvidia-smi --query-gpu=name,driver_version --format=csv,noheader; lscpu | grep -E "Model name|Flags" | cut -c1-200; python3 --version; } > $O/machine.txt 2>&1
timeout 200 build/tests/test_cuda > $O/test_cuda.txt 2>&1; echo "test_cuda rc $?" >> $O/test_cuda.txt
tail -3 $O/test_cuda.txt
# build the python module as gpu_python.sh does, then diagnose
timeout 60 bash bench/gpu_python.sh -k nothing_matches_this > $O/py_build.txt 2>&1
export PYTHONPATH=$root/build-dev/python RAMPPI_PLUGIN_PATH= RAMPPI_SOURCE_DIR=$root RAMPPI_CACHE_DIR=/tmp/jit-cache
export RAMPPI_CLI=$root/build-dev/ramppi RAMPPI_FIXTURE_DIR=$root/build-dev/test_fixtures LD_LIBRARY_PATH=$root/build-dev/lib
timeout 200 python3 experiments/2026-12-25-python-numpy2-hang/diag_hang.py > $O/diag.txt 2>&1; echo "diag rc $?" >> $O/diag.txt
cat $O/diag.txt | head -150
timeout 150 bash bench/gpu_python.sh -x -k deadlock > $O/pytest_deadlock.txt 2>&1; echo "rc $?" >> $O/pytest_deadlock.txt
tail -60 $O/pytest_deadlock.txt
