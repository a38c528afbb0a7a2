"""Fixtures of the Python package's tests: the source tree, the CLI, small configs."""

import os
import subprocess
from pathlib import Path

import pytest

SRC = Path(os.environ.get("RAMPPI_SOURCE_DIR", Path(__file__).resolve().parents[2]))
BUILD = Path(os.environ.get("RAMPPI_BINARY_DIR", SRC / "build"))
CLI = os.environ.get("RAMPPI_CLI", str(BUILD / "ramppi"))

# A small RA-MPPI config (double integrator past an obstacle, quadratic + obstacles cost, CVaR,
# Gaussian disturbance): configs/examples/risk_cvar.toml with these overrides.
CVAR = SRC / "configs" / "examples" / "risk_cvar.toml"
SMALL = {"controller.samples": 64, "controller.rollouts": 16, "controller.horizon": 12,
         "controller.threads": 2}


def pytest_configure(config):
    config.addinivalue_line("markers", "install: pip install into a fresh virtual environment (slow)")


def sets_of(overrides):
    import ramppi._controller as rc
    return rc.override_sets(overrides)


def cli(*args, check=True, cwd=None):
    """Runs the ramppi CLI; returns the CompletedProcess (text)."""
    env = dict(os.environ, RAMPPI_PLUGIN_PATH="")
    p = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, cwd=cwd, env=env)
    if check and p.returncode != 0:
        raise AssertionError(f"ramppi {' '.join(map(str, args))} failed ({p.returncode}):\n"
                             f"{p.stdout}\n{p.stderr}")
    return p


def cli_error(*args):
    """The message of a CLI command that fails with a config error (after "error: ")."""
    p = cli(*args, check=False)
    assert p.returncode != 0, p.stdout
    line = p.stderr.strip()
    assert line.startswith("error: "), p.stderr
    return line[len("error: "):]


@pytest.fixture
def small_overrides():
    return dict(SMALL)
