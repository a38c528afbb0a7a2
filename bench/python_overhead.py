"""The Python package's costs (docs/benchmarks.md, "Python"):

1. overhead per compute() call: Controller.compute from a Python loop against the same
   config's Controller::compute looped in C++ (Controller.bench_cpp), for small configs where
   the overhead matters;
2. the GIL: two controllers in two Python threads against one after the other (compute
   releases the GIL, so on 2 cores two threads should take about the time of one);
3. a Python-defined plugin: the time per call of a Python cost (the shipped quadratic
   re-written in numpy) against the C++ quadratic, per compute and per call.

    PYTHONPATH=build/python python3 bench/python_overhead.py [--repeat 5] [--cpus 0,1]
"""

import argparse
import os
import statistics
import threading
import time
from pathlib import Path

import numpy as np

import ramppi

ROOT = Path(__file__).resolve().parents[1]
CVAR = ROOT / "configs" / "examples" / "risk_cvar.toml"
UNICYCLE = ROOT / "configs" / "bench" / "mppi_unicycle.toml"

SMALL = {
    # Almost no work: what is left is the call itself.
    "mppi unicycle M 1 K 1": (UNICYCLE, {"controller.backend": "cpu", "controller.samples": 1,
                                         "controller.horizon": 1, "controller.threads": 1}),
    "mppi unicycle M 16 K 10": (UNICYCLE, {"controller.backend": "cpu", "controller.samples": 16,
                                           "controller.horizon": 10, "controller.threads": 1}),
    "mppi unicycle M 64 K 20": (UNICYCLE, {"controller.backend": "cpu", "controller.samples": 64,
                                           "controller.horizon": 20, "controller.threads": 1}),
    "ra-mppi double integrator M 16 N 4 K 10": (CVAR, {"controller.samples": 16, "controller.rollouts": 4,
                                                       "controller.horizon": 10, "controller.threads": 1}),
}


def best(f, repeat):
    return min(f() for _ in range(repeat))


def overhead(repeat, n):
    # Interleaved rounds, the fastest of each kind: on a shared machine the minimum is the
    # figure least touched by other processes.
    rounds = 10 * repeat
    print(f"## overhead per compute() (1 worker thread; fastest of {rounds} interleaved rounds "
          f"of {n} calls)")
    print("| config | C++ loop us/call | Python loop us/call | overhead us |")
    print("|---|---|---|---|")
    for name, (cfg, ov) in SMALL.items():
        c = ramppi.Controller.from_file(cfg, overrides=ov)
        x = np.zeros(c.state_size)
        x32 = x.astype(np.float32)
        for _ in range(200):
            c.compute(x)

        def py_loop():
            compute = c.compute
            t0 = time.perf_counter()
            for _ in range(n):
                compute(x)
            return time.perf_counter() - t0

        cpp, py = [], []
        for _ in range(rounds):
            cpp.append(c.bench_cpp(x32, n))
            py.append(py_loop())
        cpp_us, py_us = min(cpp) / n * 1e6, min(py) / n * 1e6
        print(f"| {name} | {cpp_us:.2f} | {py_us:.2f} | {py_us - cpp_us:.2f} |")


def cuda(repeat, n):
    """The same comparison on the CUDA backend, for the benchmark configs (where there is one)."""
    print()
    print("## overhead per compute() on the CUDA backend (fastest of interleaved rounds)")
    bicycle = ROOT / "configs" / "bench" / "ra_mppi_bicycle.toml"
    cases = {"MPPI unicycle M 2048 K 100": (UNICYCLE, {}),
             "RA-MPPI bicycle M 1024 N 300 K 30, fast math": (bicycle, {"controller.cuda.fast_math": True})}
    print("| config | C++ loop us/call | Python loop us/call | overhead us |")
    print("|---|---|---|---|")
    for name, (cfg, ov) in cases.items():
        try:
            c = ramppi.Controller.from_file(cfg, overrides={**ov, "controller.backend": "cuda"})
        except ramppi.BackendError as e:
            print(f"| {name} | no CUDA backend: {str(e).splitlines()[0]} | | |")
            return
        x = np.zeros(c.state_size)
        if c.state_size == 6:
            x = np.array([2.22, 1.6, -1.5708, 1.0, 0.0, 0.0])
        x32 = x.astype(np.float32)
        for _ in range(50):
            c.compute(x)
        cpp, py = [], []
        for _ in range(4 * repeat):
            cpp.append(c.bench_cpp(x32, n))
            t0 = time.perf_counter()
            for _ in range(n):
                c.compute(x)
            py.append(time.perf_counter() - t0)
        cpp_us, py_us = min(cpp) / n * 1e6, min(py) / n * 1e6
        print(f"| {name} | {cpp_us:.1f} | {py_us:.1f} | {py_us - cpp_us:.1f} |")
    print(f"({c.backend_info})")


def threads(repeat, n):
    print()
    print("## two controllers, two Python threads (each controller 1 worker thread)")
    ov = {"controller.samples": 256, "controller.rollouts": 16, "controller.horizon": 25,
          "controller.threads": 1}
    cs = [ramppi.Controller.from_file(CVAR, overrides={**ov, "controller.seed": s}) for s in (1, 2)]
    x = np.zeros(4)
    for c in cs:
        c.compute(x)

    def run(c):
        for _ in range(n):
            c.compute(x)

    def one():
        t0 = time.perf_counter()
        run(cs[0])
        return time.perf_counter() - t0

    def sequential():
        t0 = time.perf_counter()
        run(cs[0])
        run(cs[1])
        return time.perf_counter() - t0

    def parallel():
        ts = [threading.Thread(target=run, args=(c,)) for c in cs]
        t0 = time.perf_counter()
        for t in ts:
            t.start()
        for t in ts:
            t.join()
        return time.perf_counter() - t0

    t1, ts, tp = best(one, repeat), best(sequential, repeat), best(parallel, repeat)
    print(f"M 256 x N 16 x K 25, {n} computes each, {len(os.sched_getaffinity(0))} cores: one controller "
          f"{t1 * 1e3:.0f} ms; two one after the other {ts * 1e3:.0f} ms; two in two threads "
          f"{tp * 1e3:.0f} ms ({tp / t1:.2f}x one)")


def py_quadratic(x, u, k, p):
    n = len(p["q"])
    target = np.zeros(n, dtype=np.float32)
    target[: len(p["target"])] = p["target"]
    e = x[:, :n] - target
    c = (e * e) @ p["q"]
    if u is not None and len(p["r"]):
        c = c + (u * u) @ p["r"]
    return c


def plugin_cost(repeat, n):
    print()
    print("## a Python cost against the C++ one (quadratic; 1 worker thread)")
    ramppi.register_cost("py_quadratic_bench", py_quadratic,
                         params={"target": [], "q": [], "r": []})
    print("| config | C++ ms/compute | Python ms/compute | Python calls/compute | us/Python call |")
    print("|---|---|---|---|---|")
    for name, ov in (("MPPI M 256 K 25", {"controller.rollouts": 0}),
                     ("RA-MPPI M 256 N 16 K 25, l = the obstacle cost", {"controller.rollouts": 16})):
        ov = {**ov, "controller.samples": 256, "controller.horizon": 25, "controller.threads": 1}
        ref = ramppi.Controller.from_file(CVAR, overrides=ov)
        py = ramppi.Controller.from_file(CVAR, overrides={**ov, "cost.0.plugin": "py_quadratic_bench"})
        x = np.zeros(4)

        def per(c):
            c.compute(x)
            t0 = time.perf_counter()
            for _ in range(n):
                c.compute(x)
            return (time.perf_counter() - t0) / n

        t_ref = best(lambda: per(ref), repeat)
        c0 = ramppi.python_plugin_calls("py_quadratic_bench")
        t_py = best(lambda: per(py), repeat)
        calls = (ramppi.python_plugin_calls("py_quadratic_bench") - c0) / (repeat * (n + 1))
        print(f"| {name} | {t_ref * 1e3:.3f} | {t_py * 1e3:.2f} | {calls:.0f} | "
              f"{(t_py - t_ref) / calls * 1e6:.1f} |")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--cpus", help="run on these cores only, e.g. 0,1 (a 2-core machine's share)")
    ap.add_argument("--only", choices=["overhead", "threads", "plugin", "cuda"], help="one part")
    a = ap.parse_args()
    if a.cpus:
        os.sched_setaffinity(0, {int(c) for c in a.cpus.split(",")})
    print(f"cores: {sorted(os.sched_getaffinity(0))} of {os.cpu_count()}; ramppi {ramppi.__version__} "
          f"from {Path(ramppi.__file__).parent}")
    if a.only:
        {"overhead": lambda: overhead(a.repeat, 200), "threads": lambda: threads(a.repeat, 20),
         "plugin": lambda: plugin_cost(a.repeat, 5), "cuda": lambda: cuda(a.repeat, 100)}[a.only]()
        return
    overhead(a.repeat, 200)
    threads(a.repeat, 20)
    plugin_cost(a.repeat, 5)
    cuda(a.repeat, 100)


if __name__ == "__main__":
    main()
