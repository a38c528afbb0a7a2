"""A cost prototyped in Python, then the same cost as a C++ plugin, and the speed difference.

The cost, for a planar point mass x = (px, py, vx, vy) (the double_integrator dynamics):

    c(x, u) = |p - goal|^2 + w_speed max(0, |v| - v_max)^2 + r |u|^2

1. written as a Python function over the batch (ramppi.register_cost), named in a config,
   run, and checked against its definition;
2. the same math as a C++ plugin (custom_cost_plugin/goal_speed.cpp), built out of tree
   against the ramppi build tree (cmake, find_package(ramppi)) and found through the config's
   plugin_path;
3. both controllers on the same seed: the same controls to float round-off, and the time per
   compute() of each.

    PYTHONPATH=build/python python3 examples/python/custom_cost.py [--ramppi-dir build]
"""

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

import ramppi

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]


def goal_speed(x, u, k, p):
    """The cost of one batch: x (count, 4), u (count, 2) or None at the terminal state."""
    e = x[:, 0:2] - p["goal"]
    speed = np.sqrt(x[:, 2] ** 2 + x[:, 3] ** 2)
    over = np.maximum(speed - p["v_max"], 0.0)
    c = (e * e).sum(axis=1) + p["w_speed"] * over * over
    if u is not None:
        c = c + p["r"] * (u * u).sum(axis=1)
    return c


def config(cost_plugin, samples, rollouts, plugin_path=None):
    cfg = {
        "controller": {"samples": samples, "rollouts": rollouts, "horizon": 25, "dt_s": 0.1,
                       "lambda": 0.1, "eta": 0.1, "seed": 1, "threads": 1,
                       "control_std": [0.6, 0.6], "u_min": [-1.5, -1.5], "u_max": [1.5, 1.5],
                       "risk": {"plugin": "cvar", "alpha": 0.8, "bound": 0.05, "penalty": 20.0}},
        "dynamics": {"plugin": "double_integrator", "drag": 1.0},
        "cost": [{"plugin": cost_plugin, "goal": [2.0, 0.0], "v_max": 0.5, "w_speed": 10.0,
                  "r": 0.01},
                 {"plugin": "obstacles", "weight": 10.0}],
        "risk_cost": [{"plugin": "obstacles"}],
        "disturbance": {"plugin": "gaussian", "std": [0.05, 0.05, 0.0, 0.0]},
        "world": {"obstacles": [[1.0, 0.14, 0.1]]},
    }
    if plugin_path:
        cfg["plugin_path"] = [str(plugin_path)]
    return cfg


def build_plugin(ramppi_dir):
    """Builds custom_cost_plugin/ against the ramppi build tree; returns its folder."""
    src = HERE / "custom_cost_plugin"
    out = Path(os.environ.get("TMPDIR", "/tmp")) / "ramppi-goal-speed-build"
    subprocess.run(["cmake", "-S", src, "-B", out, f"-Dramppi_DIR={ramppi_dir}",
                    "-DCMAKE_BUILD_TYPE=Release"], check=True, stdout=subprocess.DEVNULL)
    subprocess.run(["cmake", "--build", out], check=True, stdout=subprocess.DEVNULL)
    return out


def per_call_ms(c, x, n):
    c.reset()
    c.compute(x)
    t0 = time.perf_counter()
    for _ in range(n):
        c.compute(x)
    return 1000 * (time.perf_counter() - t0) / n


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--ramppi-dir", default=os.environ.get("RAMPPI_BINARY_DIR", ROOT / "build"),
                    help="the ramppi build tree the C++ plugin is built against")
    ap.add_argument("--samples", type=int, default=256)
    ap.add_argument("--rollouts", type=int, default=32)
    ap.add_argument("--iterations", type=int, default=20)
    a = ap.parse_args()

    # 1. The prototype.
    ramppi.register_cost("goal_speed_py", goal_speed,
                         params={"goal": [2.0, 0.0], "v_max": ramppi.param(0.5, lo=0.0, unit="m/s"),
                                 "w_speed": ramppi.param(10.0, lo=0.0), "r": ramppi.param(0.01, lo=0.0)},
                         doc="goal distance^2 + soft speed limit + control penalty")
    py = ramppi.Controller.from_dict(config("goal_speed_py", a.samples, a.rollouts))
    x = np.zeros(4)
    py.compute(x)
    d = py.diagnostics(controls=True, trajectories=True)
    # Check the prototype against its definition: S_m = sum_k 10 mu_obs(x_k) + c(x_k, u_k)
    # over the sample's nominal trajectory x_0 .. x_{K-1} (gamma = 0, no terminal cost).
    p = {k: np.asarray(v, dtype=np.float32) if isinstance(v, list) else v
         for k, v in py.plugins["cost"][0]["params"].items()}
    X, U = d.trajectories[:, :-1], d.controls
    inside = ((X[..., 0] - 1.0) ** 2 + (X[..., 1] - 0.14) ** 2 < 0.1 ** 2).sum(axis=1)
    S = np.array([goal_speed(X[m], U[m], 0, p).sum() for m in range(len(X))]) + 10.0 * inside
    print(f"prototype: S_m from the backend vs sum_k q(x_k, u_k) of each sample's trajectory: "
          f"max relative difference {np.max(np.abs(S - d.S) / np.maximum(1, np.abs(d.S))):.2g}")

    # 2. The same cost in C++.
    plugin_dir = build_plugin(a.ramppi_dir)
    cpp = ramppi.Controller.from_dict(config("goal_speed", a.samples, a.rollouts, plugin_dir))
    print(f"C++ plugin: {cpp.plugins['cost'][0]['file']}")

    # 3. Same seed, same samples: the same controls to round-off; then the speed.
    py.reset()
    worst = 0.0
    for _ in range(a.iterations):
        up, uc = py.compute(x), cpp.compute(x)
        worst = max(worst, float(np.max(np.abs(up - uc))))
    print(f"controls over {a.iterations} iterations: max |u_py - u_cpp| = {worst:.3g}")
    # The speed, with and without the risk rollouts (their risk cost is the C++ obstacle
    # indicator in both: the Python cost runs in the nominal rollouts, once per step and chunk
    # of 16 samples).
    for rollouts in (0, a.rollouts):
        py = ramppi.Controller.from_dict(config("goal_speed_py", a.samples, rollouts))
        cpp = ramppi.Controller.from_dict(config("goal_speed", a.samples, rollouts, plugin_dir))
        calls0 = ramppi.python_plugin_calls("goal_speed_py")
        t_py = per_call_ms(py, x, a.iterations)
        calls = (ramppi.python_plugin_calls("goal_speed_py") - calls0) / (a.iterations + 1)
        t_cpp = per_call_ms(cpp, x, a.iterations)
        print(f"M = {a.samples}, N = {rollouts}, K = 25, 1 thread: compute() {t_py:.2f} ms with the "
              f"Python cost, {t_cpp:.3f} ms with the C++ plugin ({t_py / t_cpp:.1f}x); "
              f"{calls:.0f} Python calls per compute, {1000 * (t_py - t_cpp) / calls:.1f} us more "
              f"per call")
    return 0 if worst < 1e-4 else 1


if __name__ == "__main__":
    sys.exit(main())
