"""`python3 -m pip install .` into a fresh virtual environment, without any package index:
the installed package imports from the venv, finds its own plugins there (not the build
tree's) and gives the build tree's numbers.

The wheel is built from this test's build tree (--config-settings build-dir=...), which is
already built: the install takes seconds, not a rebuild.
"""

import json
import os
import subprocess
import sys
import textwrap

import pytest

from conftest import BUILD, CVAR, SMALL, SRC

pytestmark = pytest.mark.install

SCRIPT = textwrap.dedent("""
    import json, sys
    import numpy as np
    import ramppi
    c = ramppi.Controller.from_file(sys.argv[1], overrides=json.loads(sys.argv[2]))
    x = np.zeros(4)
    for _ in range(3):
        u = c.compute(x)
    summary, log = ramppi.run(sys.argv[1], overrides=json.loads(sys.argv[2]), duration_s=0.5,
                              progress=False)
    print(json.dumps({"file": ramppi.__file__, "u": u.tolist(),
                      "dynamics": c.plugins["dynamics"]["file"],
                      "search": ramppi.plugin_search_path(),
                      "iterations": summary["iterations"], "rows": len(log)}))
""")


def test_pip_install_into_a_fresh_venv(tmp_path):
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", venv], check=True)
    py = venv / "bin" / "python"
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "RAMPPI_PLUGIN_PATH")}
    env["PIP_NO_INDEX"] = "1"  # nothing from a package index
    p = subprocess.run([py, "-m", "pip", "install", "--no-index", "--no-cache-dir",
                        "--config-settings", f"build-dir={BUILD}", str(SRC)],
                       capture_output=True, text=True, env=env, cwd=tmp_path)
    assert p.returncode == 0, p.stdout + p.stderr
    site = subprocess.run([py, "-c", "import sysconfig; print(sysconfig.get_paths()['platlib'])"],
                          capture_output=True, text=True, env=env, check=True).stdout.strip()
    run = subprocess.run([py, "-c", SCRIPT, str(CVAR), json.dumps(SMALL)], capture_output=True,
                         text=True, env=env, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    got = json.loads(run.stdout)
    assert got["file"].startswith(site), got
    assert got["dynamics"].startswith(os.path.join(site, "ramppi", "plugins")), got
    assert got["search"][-1] == os.path.join(site, "ramppi", "plugins")
    assert got["iterations"] > 0 and got["rows"] > 0
    # The build tree's package gives the same control.
    import numpy as np
    import ramppi
    c = ramppi.Controller.from_file(CVAR, overrides=SMALL)
    for _ in range(3):
        u = c.compute(np.zeros(4))
    assert got["u"] == u.tolist()
    # The shared libraries are the venv's own, none from the build tree.
    ldd = subprocess.run(["ldd", *(str(p) for p in (venv.glob("lib/python*/site-packages/ramppi/_core*.so")))],
                         capture_output=True, text=True).stdout
    assert str(BUILD) not in ldd and "ramppi/lib/libramppi.so" in ldd, ldd
