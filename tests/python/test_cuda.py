"""The CUDA backend from Python, checked on the device (skipped where there is no GPU or no
CUDA backend): the same samples, costs and controls as the CPU backend to the tolerances of
tests/cuda/test_cuda_parity.cpp, the diagnostics copied from the device, several controllers
in Python threads."""

import threading

import numpy as np
import pytest

import ramppi
from conftest import CVAR

SIZE = {"controller.samples": 256, "controller.rollouts": 32, "controller.horizon": 25}


def cuda_or_skip(overrides=SIZE):
    try:
        return ramppi.Controller.from_file(CVAR, overrides=overrides, backend="cuda")
    except ramppi.BackendError as e:
        pytest.skip(f"no CUDA backend here: {str(e).splitlines()[0]}")


def rel(a, b):
    a, b = np.asarray(a, np.float64), np.asarray(b, np.float64)
    return float(np.max(np.abs(a - b) / np.maximum(1.0, np.abs(b))))


def test_cuda_matches_cpu():
    gpu = cuda_or_skip()
    cpu = ramppi.Controller.from_file(CVAR, overrides=SIZE)
    assert gpu.backend == "cuda" and cpu.backend == "cpu"
    x = np.zeros(4)
    for it in range(3):
        ug, uc = gpu.compute(x), cpu.compute(x)
        dg, dc = gpu.diagnostics(controls=True), cpu.diagnostics(controls=True)
        assert np.max(np.abs(dg.controls - dc.controls)) <= (1e-5 if it == 0 else 1e-4)
        assert rel(dg.S, dc.S) <= 1e-3
        assert rel(dg.rho, dc.rho) <= 1e-3
        assert np.max(np.abs(ug - uc)) <= 2e-2
        assert abs(float(dg.weights.astype(np.float64).sum()) - 1.0) < 1e-4
        assert dg.S.shape == (256,) and dg.mean_sequence.shape == (25, 2)
    assert "cuda" in gpu.backend_info.lower() or gpu.backend_info


def test_cuda_restart_repeats_an_iteration():
    gpu = cuda_or_skip()
    x = np.zeros(4)
    gpu.compute(x)
    V, it = gpu.mean_sequence, gpu.iteration
    u1 = gpu.compute(x)
    S1 = gpu.diagnostics().S.copy()
    gpu.restart(V, it)
    u2 = gpu.compute(x)
    np.testing.assert_allclose(u2, u1, rtol=1e-6, atol=1e-6)
    assert rel(gpu.diagnostics().S, S1) <= 1e-6


def test_cuda_controllers_in_threads():
    ctrls = [cuda_or_skip({**SIZE, "controller.seed": s}) for s in (1, 2)]
    x = np.zeros(4)
    alone = []
    for c in ctrls:
        alone.append([c.compute(x) for _ in range(4)])
        c.reset()
    got = [None, None]

    def work(i):
        got[i] = [ctrls[i].compute(x) for _ in range(4)]

    ts = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    for a, b in zip(alone, got):
        for ua, ub in zip(a, b):
            np.testing.assert_allclose(ua, ub, rtol=1e-6, atol=1e-6)
