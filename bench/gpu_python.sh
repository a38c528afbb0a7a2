#!/usr/bin/env bash
# The Python package on a device machine (docs/python.md, docs/benchmarks.md "Python"): the
# device's python3 (its own numpy and pybind11) gets a ramppi._core compiled there, against a
# build carried from the CPU machine in build-dev/ (made by `bench/gpu_python.sh --pack BUILD`
# on the CPU machine: lib/ with libramppi*, libramppi_cuda, libfmt, libtomlplusplus; plugins/;
# include/ with the fmt and toml++ headers; the ramppi CLI; test_fixtures/). Then the whole
# Python test suite (tests/python, but the pip install and the example that builds a C++
# plugin against the CPU machine's build tree) with the device's Python and numpy (numpy 2.x
# there: machine.txt says which), and bench/python_overhead.py on 2 cores (the development
# VM's share) with the CUDA rows. Everything lands in $OUT (or /tmp/ramppi-out).
#   CPU machine:    bench/gpu_python.sh --pack build-cuda     (a build with -DRAMPPI_CUDA=ON)
#   device machine: bench/gpu_python.sh [PYTEST ARGS...]      (carry build-dev; e.g. -x -k deadlock:
#                   the chosen tests only, and no overhead benchmark)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
d=build-dev
if [ "${1:-}" = "--pack" ]; then
  b=${2:?the build folder}
  rm -rf $d && mkdir -p $d/lib $d/plugins $d/include $d/test_fixtures
  cp -L $b/framework/libramppi.so.0 $b/framework/sim/libramppi_sim.so.0 \
        $b/framework/study/libramppi_study.so.0 $d/lib/
  [ -f $b/framework/libramppi_cuda.so ] && cp -L $b/framework/libramppi_cuda.so $d/lib/
  cp -L /usr/lib/x86_64-linux-gnu/libfmt.so.9 /usr/lib/x86_64-linux-gnu/libtomlplusplus.so.3 $d/lib/
  cp $b/plugins/ramppi_*.so $d/plugins/
  cp $b/ramppi $d/
  # test_faults.py's fixture (skipped where it was not built)
  [ -f $b/test_fixtures/ramppi_failing_dynamics.so ] && cp $b/test_fixtures/ramppi_failing_dynamics.so $d/test_fixtures/
  # Debian's pybind11 2.10 headers too, used before the device's own: the combination that failed
  # with numpy 2 (2026-12-24) is the one Debian users have
  cp -r /usr/include/fmt /usr/include/toml++ /usr/include/pybind11 $d/include/
  du -sh $d
  exit 0
fi
OUTDIR=${OUT:-/tmp/ramppi-out}
mkdir -p "$OUTDIR" $d/python/ramppi
cp python/ramppi/*.py $d/python/ramppi/
cp tools/animate.py $d/python/ramppi/_animate.py  # as the install rules ship it
ext=$(python3 -c "import sysconfig; print(sysconfig.get_config_var('EXT_SUFFIX'))")
{ python3 --version; python3 -c "import sys; print(sys.executable)";
  python3 -c "import numpy, pybind11; print('numpy', numpy.__version__, 'pybind11', pybind11.__version__)";
  python3 -c "import pandas; print('pandas', pandas.__version__)" || echo "no pandas";
  nvidia-smi --query-gpu=name,driver_version --format=csv,noheader; nproc; } 2>&1 | tee "$OUTDIR/machine.txt"
g++ -O2 -std=c++20 -shared -fPIC -fvisibility=hidden -I $d/include $(python3 -m pybind11 --includes) \
  -I framework/include -I framework/sim/include -I framework/study/include -I python/src -I $d/include \
  -DTOML_HEADER_ONLY=0 -DTOML_SHARED_LIB=1 -DRAMPPI_PY_VERSION='"0.1.0"' \
  python/src/module.cpp python/src/py_plugins.cpp python/src/py_values.cpp \
  -L$d/lib -l:libramppi_study.so.0 -l:libramppi_sim.so.0 -l:libramppi.so.0 -l:libfmt.so.9 \
  -l:libtomlplusplus.so.3 -Wl,-rpath,'$ORIGIN/../../lib' -o $d/python/ramppi/_core$ext
export PYTHONPATH=$root/$d/python RAMPPI_PLUGIN_PATH= RAMPPI_SOURCE_DIR=$root RAMPPI_CACHE_DIR=/tmp/jit-cache
export RAMPPI_CLI=$root/$d/ramppi RAMPPI_FIXTURE_DIR=$root/$d/test_fixtures LD_LIBRARY_PATH=$root/$d/lib
export PYTHONUNBUFFERED=1 PYTHONDONTWRITEBYTECODE=1
set +e
{ echo "== $(python3 --version) $(python3 -c 'import numpy; print("numpy", numpy.__version__)')";
  python3 -m pytest -q -p no:cacheprovider -rs -m "not install" tests/python \
    --deselect tests/python/test_examples.py::test_custom_cost "$@"; } 2>&1 | tee "$OUTDIR/pytest.txt"
[ $# -gt 0 ] && exit 0
python3 bench/python_overhead.py --cpus 0,1 --repeat ${REPEAT:-3} 2>&1 | tee "$OUTDIR/bench_2cores.txt"
