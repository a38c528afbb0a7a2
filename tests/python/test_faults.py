"""Faults at the Python door (issue 26): values from Python, threads and re-entrancy, Python
plugins that fail, and the arguments of run/study/load_study. Each test failed before its fix
(docs/faults.md, "Python")."""

import os
import subprocess
import sys
import textwrap
import threading
import time
import tomllib
from pathlib import Path

import numpy as np
import pytest

import ramppi
from conftest import CVAR, SMALL, SRC

FIXTURES = Path(os.environ.get("RAMPPI_FIXTURE_DIR", SRC / "build" / "test_fixtures"))
X0 = np.zeros(4)


def config(**controller):
    with open(CVAR, "rb") as f:
        cfg = tomllib.load(f)
    for k, v in SMALL.items():
        cfg["controller"][k.split(".")[1]] = v
    cfg["controller"].update(controller)
    return cfg


def with_cost(name, **controller):
    cfg = config(**controller)
    cfg["cost"].append({"plugin": name})
    return ramppi.Controller.from_dict(cfg, base_dir=CVAR.parent)


@pytest.fixture
def cost_plugin():
    """Registers Python costs for one test (name, fn) and removes them after."""
    names = []

    def register(name, fn, params=None):
        ramppi.register_cost(name, fn, params=params)
        names.append(name)

    yield register
    for n in names:
        ramppi.unregister(n)


def zero_cost(x, u, k, p):
    return np.zeros(len(x))


def in_subprocess(script, timeout=60, before_ramppi=""):
    """Runs `script` in a fresh interpreter (a deadlock there is a failure here, not a hung
    suite); returns its stdout, failing with its output when it did not exit 0. A child still
    running 10 s before the timeout prints every thread's Python stack (faulthandler) and
    exits, so a deadlock's failure says where each thread waits. `before_ramppi`: a line run
    after numpy's import and before ramppi's."""
    env = dict(os.environ)
    prelude = textwrap.dedent(f"""
        import faulthandler
        faulthandler.dump_traceback_later({timeout - 10}, exit=True)
        import sys, threading, numpy as np
        {before_ramppi}
        import ramppi, tomllib
        with open({str(CVAR)!r}, "rb") as f:
            cfg = tomllib.load(f)
        cfg["controller"].update({{k.split(".")[1]: v for k, v in {SMALL!r}.items()}})
        base = {str(CVAR.parent)!r}
    """)
    try:
        p = subprocess.run([sys.executable, "-c", prelude + textwrap.dedent(script)],
                           capture_output=True, text=True, timeout=timeout, env=env)
    except subprocess.TimeoutExpired as e:
        pytest.fail(f"deadlock: no exit within {timeout} s\n{e.stdout}\n{e.stderr}")
    if "Timeout (0:" in p.stderr:
        pytest.fail(f"deadlock: no exit within {timeout - 10} s; the threads' stacks:\n{p.stderr}")
    assert p.returncode == 0, p.stdout + p.stderr
    return p.stdout


# ---- values from Python (py_values.hpp) -------------------------------------------------

def test_big_endian_state_is_converted_not_byte_swapped():
    x = np.array([0.1, -0.2, 0.3, 0.05])
    ref = ramppi.Controller.from_file(CVAR, overrides=SMALL).compute(x)
    for dt in (">f8", ">f4", "<f4", "float16", np.longdouble):
        c = ramppi.Controller.from_file(CVAR, overrides=SMALL)
        got = c.compute(x.astype(dt))
        want = ramppi.Controller.from_file(CVAR, overrides=SMALL).compute(
            x.astype(dt).astype(np.float64))
        np.testing.assert_array_equal(got, want)
        np.testing.assert_array_equal(c.diagnostics().state, x.astype(dt).astype(np.float32))
    np.testing.assert_array_equal(
        ramppi.Controller.from_file(CVAR, overrides=SMALL).compute(x.astype(">f8")), ref)


def test_big_endian_plugin_result_is_converted(cost_plugin):
    def quadratic(x, u, k, p, dt=None):
        c = (x * x).sum(axis=1)
        return c.astype(dt) if dt else c

    cost_plugin("py_native", quadratic)
    cost_plugin("py_big", lambda x, u, k, p: quadratic(x, u, k, p, ">f8"))
    a, b = with_cost("py_native"), with_cost("py_big")
    np.testing.assert_array_equal(a.compute(X0 + 0.5), b.compute(X0 + 0.5))
    np.testing.assert_array_equal(a.diagnostics().S, b.diagnostics().S)


@pytest.mark.parametrize("ret, what", [
    (None, "is None"),
    ("cheap", "is a str"),
    (1 + 2j, "complex"),
])
def test_cost_returning_none_str_complex_is_a_plugin_error(cost_plugin, ret, what):
    cost_plugin("py_bad_return", lambda x, u, k, p: ret)
    c = with_cost("py_bad_return")
    with pytest.raises(ramppi.PluginError) as e:
        c.compute(X0)
    m = str(e.value)
    assert what in m and "cost plugin 'py_bad_return'" in m and "expected" in m, m


def test_cost_of_the_right_size_and_wrong_layout_is_refused(cost_plugin):
    cost_plugin("py_halves", lambda x, u, k, p: np.zeros((len(x) // 2, 2)))
    c = with_cost("py_halves")
    with pytest.raises(ramppi.PluginError, match=r"is shaped \(\d+, 2\); expected"):
        c.compute(X0)


def test_transposed_dynamics_result_is_refused():
    def transposed(x, u, dt, p):
        return np.ascontiguousarray(x.T)

    ramppi.register_dynamics("py_transposed", transposed, 4, 2)
    try:
        cfg = config()
        cfg["dynamics"] = {"plugin": "py_transposed"}
        c = ramppi.Controller.from_dict(cfg, base_dir=CVAR.parent)
        with pytest.raises(ramppi.PluginError, match=r"is shaped \(4, \d+\); expected"):
            c.compute(X0)
    finally:
        ramppi.unregister("py_transposed")


@pytest.mark.parametrize("ret, what", [
    (None, "is None"),
    ("0.5", "is a str"),
    (0.5 + 1j, "complex"),
    (np.zeros(3), r"is shaped \(3,\)"),
])
def test_risk_returning_none_str_array_complex_is_a_plugin_error(ret, what):
    ramppi.register_risk("py_bad_risk", lambda v, pk, p: ret)
    try:
        cfg = config()
        cfg["controller"]["risk"] = {"plugin": "py_bad_risk", "bound": 0.1, "penalty": 1e3}
        c = ramppi.Controller.from_dict(cfg, base_dir=CVAR.parent)
        with pytest.raises(ramppi.PluginError) as e:
            c.compute(X0)
        m = str(e.value)
        assert "risk plugin 'py_bad_risk'" in m and "one real number" in m, m
        assert __import__("re").search(what, m), m
    finally:
        ramppi.unregister("py_bad_risk")


def test_int_default_out_of_range_is_a_clear_error():
    with pytest.raises(ValueError, match=r"parameter 'n': the default is 1099511627776; "
                                         r"expected an integer in \[-2147483648, 2147483647\]"):
        ramppi.register_cost("py_big_default", zero_cost, params={"n": 2**40})
    assert "py_big_default" not in ramppi.registered_plugins()
    with pytest.raises(ValueError, match=r"parameter 'w': capacity is -1; expected an integer"):
        ramppi.register_cost("py_bad_capacity", zero_cost,
                             params={"w": ramppi.param([1.0], capacity=-1)})
    with pytest.raises(TypeError, match=r"parameter 'a': lo is a str .*expected a number"):
        ramppi.register_cost("py_bad_lo", zero_cost, params={"a": ramppi.param(1.0, lo="0")})


def test_restart_refuses_a_transposed_or_non_finite_mean_sequence():
    c = ramppi.Controller.from_file(CVAR, overrides=SMALL)
    K, nu = c.settings["horizon"], c.control_size
    V = np.arange(K * nu, dtype=np.float32).reshape(K, nu) * 0.01
    with pytest.raises(ValueError, match=r"restart\(V\): V is shaped \(2, 12\); expected "
                                         r"\(12, 2\) or \(24,\)"):
        c.restart(V.T.copy(), 0)
    for bad in (np.nan, np.inf):
        W = V.copy()
        W[3, 1] = bad
        with pytest.raises(ValueError, match="finite"):
            c.restart(W, 0)
    c.restart(V, 5)  # the right shape, flat or not, is taken
    np.testing.assert_array_equal(c.mean_sequence, V)
    c.restart(V.ravel(), 5)
    np.testing.assert_array_equal(c.mean_sequence, V)


def test_plugins_lists_every_value_of_a_long_list(cost_plugin):
    w = [i / 10 for i in range(36)]
    cost_plugin("py_long_list", zero_cost, params={"w": w, "a": 0.8})
    c = with_cost("py_long_list")
    params = [t for t in c.plugins["cost"] if t["name"] == "py_long_list"][0]["params"]
    assert params["w"] == w and params["a"] == 0.8  # as the config spells them


def test_from_dict_refuses_a_key_set_to_none():
    cfg = config()
    cfg["controller"]["samples"] = None
    with pytest.raises(TypeError, match="config key 'controller.samples' is None"):
        ramppi.Controller.from_dict(cfg, base_dir=CVAR.parent)


def test_plugin_path_as_one_string_is_one_folder():
    fixture = FIXTURES / "ramppi_failing_dynamics.so"
    if not fixture.is_file():
        pytest.skip(f"{fixture} not built")
    cfg = config()
    cfg["dynamics"] = {"plugin": "failing_dynamics"}
    for folder in (str(FIXTURES), FIXTURES):  # a str or a Path: one folder, not its characters
        c = ramppi.Controller.from_dict(cfg, base_dir=CVAR.parent, plugin_path=folder)
        assert c.plugins["dynamics"]["file"] == str(fixture)


def test_set_max_input_mib_names_the_value_given():
    before = ramppi.max_input_mib()
    with pytest.raises(ramppi.ConfigError, match=r"set_max_input_mib\(-5\)"):
        ramppi.set_max_input_mib(-5)
    assert ramppi.max_input_mib() == before


# ---- threads and re-entrancy (docs/python.md, "Threads and the GIL") ---------------------

def test_mean_sequence_from_another_thread_during_a_python_plugin_does_not_deadlock():
    out = in_subprocess("""
        reader_done = threading.Event()
        got, started = [], []
        def read():
            got.append(c.mean_sequence.shape)
            reader_done.set()
        def cost(x, u, k, p):
            if not started:
                started.append(threading.Thread(target=read))
                started[0].start()
                reader_done.wait(1)  # the reader waits for the lock; the plugin goes on
            return np.zeros(len(x))
        ramppi.register_cost("py_slow", cost)
        cfg["cost"].append({"plugin": "py_slow"})
        c = ramppi.Controller.from_dict(cfg, base_dir=base)
        c.compute(np.zeros(4))
        reader_done.wait(30)
        print("read", got)
    """)
    assert "read [(12, 2)]" in out


def test_first_arrays_of_two_threads_in_python_plugins_do_not_deadlock():
    # The first arrays made after `import ramppi` are the Python plugin's arguments, on the pool's
    # two workers at once. pybind11 < 2.12 fills its numpy API table on first use under a C++
    # static guard, importing numpy.core.multiarray: a module numpy 2 does not load, so the
    # import drops the GIL while the other worker waits on the guard holding it. Hung on a device
    # run (numpy 2.5, pybind11 2.10); here numpy 1 has the module loaded, so the test unloads it
    # first (the import then runs again, as under numpy 2). A race: it hung in 2 of 3 runs
    # before the fix, so five fresh interpreters.
    for _ in range(5):
        out = in_subprocess("""
            def cost(x, u, k, p):
                return np.zeros(len(x))
            ramppi.register_cost("py_first_arrays", cost)
            cfg["cost"].append({"plugin": "py_first_arrays"})
            cfg["controller"]["threads"] = 2
            c = ramppi.Controller.from_dict(cfg, base_dir=base)
            c.compute(np.zeros(4))
            print("computed")
        """, timeout=30, before_ramppi='sys.modules.pop("numpy.core.multiarray", None)')
        assert "computed" in out


@pytest.mark.parametrize("call", ["c.compute(np.zeros(4))", "c.mean_sequence",
                                  "c.reset()", "c.restart(np.zeros((12, 2)), 0)",
                                  "c.diagnostics()", "c.iteration"])
def test_a_plugin_calling_its_own_controller_gets_an_error_not_a_deadlock(call):
    out = in_subprocess(f"""
        def cost(x, u, k, p):
            {call}
            return np.zeros(len(x))
        ramppi.register_cost("py_reentrant", cost)
        cfg["cost"].append({{"plugin": "py_reentrant"}})
        c = ramppi.Controller.from_dict(cfg, base_dir=base)
        try:
            c.compute(np.zeros(4))
            print("no error")
        except ramppi.PluginError as e:
            print("PluginError", str(e))
    """)
    assert "PluginError" in out and "called from inside a Python plugin" in out, out


def test_compute_from_two_threads_uses_each_threads_own_state(cost_plugin):
    # Thread B's compute (a state of the wrong size) starts while thread A's compute runs (its
    # Python plugin starts B and lets it reach the lock): A's state must stay A's, and B alone
    # gets the size error.
    errors = []
    started = []

    def b():
        try:
            c.compute(np.zeros(3))
        except ValueError as e:
            errors.append(str(e))

    def cost(x, u, k, p):
        if not started:
            started.append(threading.Thread(target=b))
            started[0].start()
            time.sleep(0.3)
        return np.zeros(len(x))

    cost_plugin("py_starts_b", cost)
    c = with_cost("py_starts_b", threads=1)
    x = np.array([0.1, 0.2, 0.3, 0.4])
    c.compute(x)
    started[0].join()
    np.testing.assert_array_equal(c.diagnostics().state, x.astype(np.float32))
    assert len(errors) == 1 and "3 values" in errors[0], errors


def test_diagnostics_from_two_threads_both_get_the_arrays():
    c = ramppi.Controller.from_file(CVAR, overrides=SMALL)
    M = c.settings["samples"]
    bad = []
    for _ in range(60):
        c.compute(X0)
        barrier = threading.Barrier(2)

        def read():
            barrier.wait()
            d = c.diagnostics()
            if d.S.shape != (M,) or d.weights.shape != (M,):
                bad.append(d.S.shape)

        ts = [threading.Thread(target=read) for _ in range(2)]
        for t in ts:
            t.start()
        for t in ts:
            t.join()
    assert not bad, f"{len(bad)} of 120 reads: shapes {bad[:3]}"


# ---- Python plugins that fail ------------------------------------------------------------

def test_a_plugin_exception_does_not_stick(cost_plugin):
    state = {"fail": True}

    def cost(x, u, k, p):
        if state["fail"]:
            raise ZeroDivisionError("once")
        return np.zeros(len(x))

    cost_plugin("py_once", cost)
    c = with_cost("py_once")
    with pytest.raises(ramppi.PluginError, match="once"):
        c.compute(X0)
    state["fail"] = False
    before = ramppi.python_plugin_calls("py_once")
    c.compute(X0)  # the plugin runs again, and this compute succeeds
    assert ramppi.python_plugin_calls("py_once") > before
    with_cost("py_once").compute(X0)  # and a new controller too


def test_a_plugin_exception_in_a_study_is_that_points_only(tmp_path, cost_plugin):
    calls = {"n": 0}

    def cost(x, u, k, p):
        calls["n"] += 1
        if calls["n"] == 1:
            raise ZeroDivisionError("the first call only")
        return np.zeros(len(x))

    cost_plugin("py_study_once", cost)
    cfg = config(threads=1)
    cfg["cost"].append({"plugin": "py_study_once"})
    (tmp_path / "base.toml").write_text(ramppi.to_toml(cfg))
    (tmp_path / "s.toml").write_text(textwrap.dedent("""
        [study]
        base = "base.toml"
        seeds = [1, 2]
        workers = 1
        [set]
        "run.duration_s" = 0.5
        [variants.controller]
        ra_mppi = { }
        mppi = { risk = false }
    """))
    with pytest.warns(RuntimeWarning, match="1 point"):
        df = ramppi.study(tmp_path / "s.toml", tmp_path / "out", quiet=True)
    failures = df["failure"].fillna("").astype(str)
    assert (failures.str.contains("the first call only")).sum() == 1, list(failures)
    assert df.attrs["errors"] == 1


def test_keyboard_interrupt_in_a_plugin_is_a_keyboard_interrupt(cost_plugin):
    state = {"interrupt": True}

    def cost(x, u, k, p):
        if state["interrupt"]:
            raise KeyboardInterrupt
        return np.zeros(len(x))

    cost_plugin("py_ctrl_c", cost)
    c = with_cost("py_ctrl_c")
    with pytest.raises(KeyboardInterrupt):
        c.compute(X0)
    state["interrupt"] = False
    c.compute(X0)  # not stuck


def test_trajectories_check_the_dynamics_status():
    fixture = FIXTURES / "ramppi_failing_dynamics.so"
    if not fixture.is_file():
        pytest.skip(f"{fixture} not built")
    cfg = config(u_max=[1.0, 1.0], u_min=[-1.0, -1.0])
    cfg["dynamics"] = {"plugin": "failing_dynamics", "fail_above": 5.0}
    c = ramppi.Controller.from_dict(cfg, base_dir=CVAR.parent, plugin_path=[FIXTURES])
    c.compute(X0)
    d = c.diagnostics(trajectories=True)  # controls within [-1, 1]: no failure
    assert np.isfinite(d.trajectories).all()
    K = c.settings["horizon"]
    with pytest.raises(ramppi.PluginError, match="failing_dynamics.*fail_above"):
        c._c.rollout(np.full((3, K, 2), 10.0, dtype=np.float32))


# ---- run, study, load_study --------------------------------------------------------------

@pytest.mark.parametrize("kw, exc, match", [
    ({"workers": -3}, ValueError, "workers = -3"),
    ({"workers": 0}, ValueError, "workers = 0"),
    ({"seeds": "12"}, TypeError, "seeds = '12'"),
    ({"seeds": []}, ValueError, r"seeds = \[\]"),
    ({"seeds": [1.5]}, TypeError, "1.5 is not a whole number"),
    ({"laps": -5}, ValueError, "laps = -5"),
])
def test_study_arguments_are_checked(tmp_path, kw, exc, match):
    with pytest.raises(exc, match=match):
        ramppi.study(SRC / "configs" / "studies" / "quick.toml", tmp_path / "s", quiet=True, **kw)
    assert not (tmp_path / "s").exists()


def test_run_refuses_negative_laps():
    with pytest.raises(ValueError, match="laps = -5"):
        ramppi.run(CVAR, laps=-5, overrides=SMALL, progress=False)


def test_load_study_of_a_cut_results_csv_is_an_error(tmp_path):
    header = "point,controller,seed,laps,failed,failure\n"
    rows = "0,a,1,2,false,\n1,a,2,2,false,\n"
    d = tmp_path / "s"
    d.mkdir()
    (d / "results.csv").write_text(header + rows)
    assert len(ramppi.load_study(d, aggregate=False)) == 2
    for cut in (len(header) - 7, len(header) + 5, len(header + rows) - 1):
        (d / "results.csv").write_text((header + rows)[:cut])
        with pytest.raises(ValueError, match="results.csv:.*cut short"):
            ramppi.load_study(d, aggregate=False)
