"""Plugins written in Python against the shipped C++ plugins they re-implement."""

import tomllib

import numpy as np
import pytest

import ramppi
from conftest import CVAR, SMALL


def py_quadratic(x, u, k, p):
    n = len(p["q"])
    target = np.zeros(n, dtype=np.float32)
    target[: len(p["target"])] = p["target"]
    e = x[:, :n] - target
    c = (e * e) @ p["q"]
    if u is not None and len(p["r"]):
        nr = len(p["r"])
        c = c + (u[:, :nr] * u[:, :nr]) @ p["r"]
    return c


def py_cvar(values, peaks, p):
    # The shipped cvar: the mean of the k = ceil((1 - alpha) N) largest values (k within
    # round-off of an integer counts as it, clamped to [1, N]), summed in double.
    n = len(values)
    if n == 0:
        return 0.0
    f = np.float32(1.0 - p["alpha"]) * np.float32(n)
    k = min(n, max(1, int(np.ceil(f - np.float32(1e-6 + 2e-7 * n)))))
    return float(np.sort(values)[-k:].astype(np.float64).sum() / k)


def py_double_integrator(x, u, dt, p):
    # The shipped double_integrator: [x, y, vx, vy], a = u - drag v, exact under a held a.
    a = u - p["drag"] * x[:, 2:4]
    pos = x[:, 0:2] + x[:, 2:4] * dt + 0.5 * a * dt * dt
    v = x[:, 2:4] + a * dt
    return np.concatenate([pos, v], axis=1)


@pytest.fixture(scope="module", autouse=True)
def registered():
    ramppi.register_cost("py_quadratic", py_quadratic,
                         params={"target": [], "q": [], "r": ramppi.param([], lo=0.0, doc="control weights")})
    ramppi.register_risk("py_cvar", py_cvar, params={"alpha": ramppi.param(0.5, lo=0.0, hi=1.0, lo_open=True, hi_open=True)})
    yield
    for n in ("py_quadratic", "py_cvar"):
        ramppi.unregister(n)


def config():
    with open(CVAR, "rb") as f:
        cfg = tomllib.load(f)
    for k, v in SMALL.items():
        cfg["controller"][k.split(".")[1]] = v
    return cfg


def run(cfg, n=4):
    c = ramppi.Controller.from_dict(cfg, base_dir=CVAR.parent)
    x = np.array(cfg["plant"]["initial_state"], dtype=np.float64)
    out = []
    for _ in range(n):
        u = c.compute(x)
        d = c.diagnostics()
        out.append((u, d.S.copy(), d.rho.copy()))
    return c, out


def test_python_quadratic_and_cvar_give_the_cpp_controls():
    ref_c, ref = run(config())
    cfg = config()
    cfg["cost"][0]["plugin"] = "py_quadratic"
    cfg["controller"]["risk"]["plugin"] = "py_cvar"
    c, got = run(cfg)
    assert c.plugin_names["cost"] == ["py_quadratic", "obstacles"]
    assert c.plugin_names["risk"] == "py_cvar"
    assert ramppi.python_plugin_calls("py_quadratic") > 0
    for (u, S, rho), (ur, Sr, rhor) in zip(got, ref):
        np.testing.assert_allclose(S, Sr, rtol=2e-6, atol=1e-6)
        np.testing.assert_allclose(rho, rhor, rtol=2e-6, atol=1e-6)
        # u is the softmax-weighted mean at lambda = 0.1 and feeds the next iteration's V: the
        # S differences of float rounding (numpy against C++) grow to 1.3e-5 in u by iteration
        # 4 with the normals of issue 21 (sincos_pi; 1e-5 held with the earlier draws).
        np.testing.assert_allclose(u, ur, rtol=3e-5, atol=1e-6)
    # The parameters the config gave reached the function, as for the C++ plugin.
    p = c.plugins["cost"][0]["params"]
    assert p["q"] == pytest.approx([1.0, 1.0, 0.0, 0.0]) and p["r"] == pytest.approx([0.01, 0.01])


def test_python_dynamics_gives_the_cpp_controls():
    ramppi.register_dynamics("py_double_integrator", py_double_integrator, 4, 2,
                             params={"drag": ramppi.param(0.0, lo=0.0)},
                             state_names=["x", "y", "vx", "vy"], control_names=["ax", "ay"])
    try:
        ref_c, ref = run(config(), 3)
        cfg = config()
        cfg["dynamics"]["plugin"] = "py_double_integrator"
        c, got = run(cfg, 3)
        assert c.state_names == ["x", "y", "vx", "vy"]
        for (u, S, _), (ur, Sr, _) in zip(got, ref):
            np.testing.assert_allclose(S, Sr, rtol=1e-5, atol=1e-5)
            np.testing.assert_allclose(u, ur, rtol=1e-4, atol=1e-5)
    finally:
        ramppi.unregister("py_double_integrator")


def test_python_plugin_parameters_are_checked_like_cpp_ones():
    cfg = config()
    cfg["controller"]["risk"]["plugin"] = "py_cvar"
    cfg["controller"]["risk"]["alpha"] = 1.5
    with pytest.raises(ramppi.ConfigError) as e:
        ramppi.Controller.from_dict(cfg, base_dir=CVAR.parent)
    assert e.value.key == "controller.risk.alpha"
    # The C++ cvar's message, with the Python plugin's name.
    cfg2 = config()
    cfg2["controller"]["risk"]["alpha"] = 1.5
    with pytest.raises(ramppi.ConfigError) as ref:
        ramppi.Controller.from_dict(cfg2, base_dir=CVAR.parent)
    assert str(e.value) == str(ref.value).replace("cvar.alpha", "py_cvar.alpha")
    cfg["controller"]["risk"]["alpha"] = 0.8
    cfg["controller"]["risk"]["alhpa"] = 0.8
    with pytest.raises(ramppi.ConfigError, match="unknown key 'alhpa'"):
        ramppi.Controller.from_dict(cfg, base_dir=CVAR.parent)


def test_python_plugin_exception_is_a_plugin_error():
    def broken(x, u, k, p):
        raise ZeroDivisionError("boom in the cost")

    ramppi.register_cost("py_broken", broken)
    try:
        cfg = config()
        cfg["cost"].append({"plugin": "py_broken"})
        c = ramppi.Controller.from_dict(cfg, base_dir=CVAR.parent)
        x = np.zeros(4)
        with pytest.raises(ramppi.PluginError, match="boom in the cost") as e:
            c.compute(x)
        assert "ZeroDivisionError" in str(e.value) and "py_broken" in str(e.value)
    finally:
        ramppi.unregister("py_broken")


def test_wrong_return_shape_is_a_plugin_error():
    ramppi.register_cost("py_short", lambda x, u, k, p: np.zeros(len(x) + 1))
    try:
        cfg = config()
        cfg["cost"].append({"plugin": "py_short"})
        c = ramppi.Controller.from_dict(cfg, base_dir=CVAR.parent)
        with pytest.raises(ramppi.PluginError, match="one cost per row"):
            c.compute(np.zeros(4))
    finally:
        ramppi.unregister("py_short")


def test_python_plugin_with_cuda_is_a_backend_error():
    cfg = config()
    cfg["cost"][0]["plugin"] = "py_quadratic"
    cfg["controller"]["backend"] = "cuda"
    with pytest.raises(ramppi.BackendError, match="py_quadratic.*CPU backend only"):
        ramppi.Controller.from_dict(cfg, base_dir=CVAR.parent)


def test_registered_plugins_and_validate_hook():
    assert ramppi.registered_plugins()["py_cvar"] == "risk"
    ramppi.register_cost("py_checked", lambda x, u, k, p: np.zeros(len(x)),
                         params={"n": 2}, validate=lambda p, nx, nu: None if p["n"] <= nx else f"n = {p['n']} > {nx} states")
    try:
        cfg = config()
        cfg["cost"].append({"plugin": "py_checked", "n": 9})
        with pytest.raises(ramppi.ConfigError, match="plugin 'py_checked': n = 9 > 4 states"):
            ramppi.Controller.from_dict(cfg, base_dir=CVAR.parent)
    finally:
        ramppi.unregister("py_checked")
    assert "py_checked" not in ramppi.registered_plugins()
