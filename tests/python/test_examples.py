"""examples/python/ run (small sizes) and say what they should."""

import os
import re
import subprocess
import sys

import pytest

from conftest import BUILD, SRC

EXAMPLES = SRC / "examples" / "python"


def run(script, *args, tmp_path):
    env = dict(os.environ, MPLBACKEND="Agg", TMPDIR=str(tmp_path))
    p = subprocess.run([sys.executable, EXAMPLES / script, *map(str, args)], capture_output=True,
                       text=True, env=env, cwd=tmp_path)
    assert p.returncode == 0, p.stdout + p.stderr
    return p.stdout


def test_compare_risk_metrics(tmp_path):
    pytest.importorskip("matplotlib")
    out = run("compare_risk_metrics.py", "--samples", 32, "--rollouts", 4, "--time", 1.0,
              "--warmup", 2, "--out", tmp_path / "fig.png", tmp_path=tmp_path)
    for metric in ("mean", "var", "cvar", "worst_case", "entropic", "mean_variance", "chance"):
        assert re.search(rf"^\s*{metric}: +\d+ of 32 penalised", out, re.M), out
    assert (tmp_path / "fig.png").stat().st_size > 10000


def test_custom_cost(tmp_path):
    out = run("custom_cost.py", "--ramppi-dir", BUILD, "--samples", 32, "--rollouts", 4,
              "--iterations", 3, tmp_path=tmp_path)
    m = re.search(r"max relative difference (\S+)", out)
    assert m and float(m.group(1)) < 1e-5, out
    m = re.search(r"max \|u_py - u_cpp\| = (\S+)", out)
    assert m and float(m.group(1)) < 1e-4, out
    assert out.count("Python calls per compute") == 2
