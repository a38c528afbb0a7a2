"""ramppi.Controller against the C++ CLI: the same numbers, the same errors."""

import csv
import os
import shutil
import threading
import tomllib
from pathlib import Path

import numpy as np
import pytest

import ramppi
from conftest import CVAR, SMALL, SRC, cli, cli_error, sets_of


def bench_samples(tmp_path, config, overrides, iterations, extra=()):
    """`ramppi bench --samples-csv` of the last of `iterations` iterations at the plant's
    initial state: {column: float32 array}."""
    out = tmp_path / "samples.csv"
    args = ["bench", config, "--iterations", iterations, "--warmup", 0, "--samples-csv", out]
    for s in sets_of(overrides):
        args += ["--set", s]
    cli(*args, *extra)
    with open(out) as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows], dtype=np.float64).astype(np.float32)
            for k in rows[0]}


def initial_state(config):
    with open(config, "rb") as f:
        return np.array(tomllib.load(f)["plant"]["initial_state"], dtype=np.float64)


def test_compute_matches_cli_bench_bit_for_bit(tmp_path):
    c = ramppi.Controller.from_file(CVAR, overrides=SMALL)
    x = initial_state(CVAR)
    for _ in range(3):
        u = c.compute(x)
    ref = bench_samples(tmp_path, CVAR, SMALL, 3)
    d = c.diagnostics(controls=True)
    # bench prints %.9g: float32 values round-trip exactly.
    np.testing.assert_array_equal(d.S, ref["cost"])
    np.testing.assert_array_equal(d.rho, ref["risk"])
    np.testing.assert_array_equal(d.S_tilde, ref["total_cost"])
    np.testing.assert_array_equal(d.weights, ref["weight"])
    for j in range(c.control_size):
        np.testing.assert_array_equal(d.controls[:, 0, j], ref[f"u0_{j}"])
    assert u.dtype == np.float32 and u.shape == (2,)
    assert d.penalised == int(np.sum(d.rho > 0.05))
    assert abs(float(d.weights.sum()) - 1.0) < 1e-5


def test_probe_restart_matches_cli(tmp_path):
    """restart(V, i) repeats an iteration in another controller: bench --probe's columns."""
    x = initial_state(CVAR)
    main = ramppi.Controller.from_file(CVAR, overrides=SMALL)
    for _ in range(2):
        main.compute(x)
    V, it = main.mean_sequence, main.iteration
    main.compute(x)
    probe = ramppi.Controller.from_file(CVAR, overrides={**SMALL, "controller.risk.alpha": 0.5})
    probe.restart(V, it)
    probe.compute(x)
    ref = bench_samples(tmp_path, CVAR, SMALL, 3, ["--probe", "controller.risk.alpha=0.5"])
    np.testing.assert_array_equal(probe.diagnostics().S, main.diagnostics().S)
    np.testing.assert_array_equal(probe.diagnostics().rho, ref["risk_p1"])
    np.testing.assert_array_equal(probe.diagnostics().weights, ref["weight_p1"])


def test_float32_float64_list_inputs_agree():
    x = initial_state(CVAR)
    outs = []
    for arg in (x, x.astype(np.float32), list(x), x[::1].copy()):
        c = ramppi.Controller.from_file(CVAR, overrides=SMALL)
        outs.append(c.compute(arg))
    for o in outs[1:]:
        np.testing.assert_array_equal(o, outs[0])
    # A strided view reads the right values.
    c = ramppi.Controller.from_file(CVAR, overrides=SMALL)
    wide = np.zeros(8)
    wide[::2] = x
    np.testing.assert_array_equal(c.compute(wide[::2]), outs[0])


def test_compute_argument_errors():
    c = ramppi.Controller.from_file(CVAR, overrides=SMALL)
    with pytest.raises(ValueError, match="state has 3 values"):
        c.compute(np.zeros(3))
    with pytest.raises(ValueError, match="1-D"):
        c.compute(np.zeros((2, 4)))
    with pytest.raises(TypeError, match="dtype int64"):
        c.compute(np.zeros(4, dtype=np.int64))
    with pytest.raises(ValueError, match="finite"):
        c.compute(np.array([0, np.nan, 0, 0]))


def test_properties_and_plugins():
    c = ramppi.Controller.from_file(CVAR, overrides=SMALL)
    with open(CVAR, "rb") as f:
        cfg = tomllib.load(f)
    assert (c.state_size, c.control_size) == (4, 2)
    assert c.backend == "cpu"
    s = c.settings
    assert (s["samples"], s["rollouts"], s["horizon"]) == (64, 16, 12)
    assert s["lambda"] == pytest.approx(cfg["controller"]["lambda"])
    names = c.plugin_names
    assert names == {"dynamics": "double_integrator", "cost": ["quadratic", "obstacles"],
                     "terminal_cost": [], "risk_cost": ["obstacles"], "risk": "cvar",
                     "disturbance": "gaussian"}
    p = c.plugins
    q = p["cost"][0]["params"]
    assert q["target"] == pytest.approx(cfg["cost"][0]["target"])
    assert q["q"] == pytest.approx(cfg["cost"][0]["q"])
    assert p["cost"][1]["weight"] == 10.0
    assert p["risk"]["params"]["alpha"] == pytest.approx(0.8)
    assert p["risk"]["bound"] == pytest.approx(0.05) and p["risk"]["penalty"] == 20.0
    assert p["dynamics"]["params"]["drag"] == pytest.approx(1.0)
    assert Path(p["dynamics"]["file"]).name == "ramppi_double_integrator.so"
    assert p["disturbance"]["params"]["std"] == pytest.approx([0.05, 0.05, 0.0, 0.0])
    assert c.state_names == ["x", "y", "vx", "vy"] or len(c.state_names) == 4


def test_diagnostics_views_and_shapes():
    c = ramppi.Controller.from_file(CVAR, overrides=SMALL)
    x = initial_state(CVAR)
    with pytest.raises(RuntimeError, match="no compute"):
        c.diagnostics()
    c.compute(x)
    d = c.diagnostics(controls=True, trajectories=True)
    M, K = 64, 12
    assert d.S.shape == d.rho.shape == d.S_tilde.shape == d.weights.shape == (M,)
    assert d.mean_sequence.shape == (K, 2) and d.controls.shape == (M, K, 2)
    assert d.trajectories.shape == (M, K + 1, 4) and d.mean_trajectory.shape == (K + 1, 4)
    np.testing.assert_array_equal(d.trajectories[:, 0], np.broadcast_to(x.astype(np.float32), (M, 4)))
    # The arrays took over the controller's buffers: no copy, and the same objects until the
    # next compute().
    assert not d.S.flags.owndata and d.S.base is not None
    d2 = c.diagnostics()
    assert d2.S is d.S and d2.weights is d.weights
    assert d2.controls is None
    c.compute(x)
    assert c.diagnostics().S is not d.S
    # The first control applied is V+ clamped to the limits.
    u_min, u_max = np.array([-1.5, -1.5]), np.array([1.5, 1.5])
    assert d.iteration == 0
    c2 = ramppi.Controller.from_file(CVAR, overrides=SMALL)
    u = c2.compute(x)
    np.testing.assert_array_equal(u, np.clip(c2.diagnostics().mean_sequence[0], u_min, u_max).astype(np.float32))
    # Each nominal trajectory is its control sequence through the dynamics: the last state
    # differs between samples, and the samples' costs come from them.
    assert np.ptp(d.trajectories[:, -1, 0]) > 0


def test_reset_repeats_the_start():
    c = ramppi.Controller.from_file(CVAR, overrides=SMALL)
    x = initial_state(CVAR)
    first = [c.compute(x) for _ in range(3)]
    c.reset()
    assert c.iteration == 0
    again = [c.compute(x) for _ in range(3)]
    for a, b in zip(first, again):
        np.testing.assert_array_equal(a, b)


def test_from_dict_and_from_toml_equal_from_file():
    with open(CVAR, "rb") as f:
        cfg = tomllib.load(f)
    for k, v in SMALL.items():
        _, key = k.split(".")
        cfg["controller"][key] = v
    x = initial_state(CVAR)
    a = ramppi.Controller.from_file(CVAR, overrides=SMALL)
    b = ramppi.Controller.from_dict(cfg, base_dir=CVAR.parent)
    c = ramppi.Controller.from_toml(ramppi.to_toml(cfg), "mine.toml", base_dir=CVAR.parent)
    for _ in range(2):
        ua, ub, uc = a.compute(x), b.compute(x), c.compute(x)
        np.testing.assert_array_equal(ua, ub)
        np.testing.assert_array_equal(ua, uc)
    assert b.source == "<dict>" and c.source == "mine.toml"


def write_broken(tmp_path):
    """risk_cvar.toml with samples = 0 (at its line) and the track-free world as it is."""
    text = CVAR.read_text().replace("samples = 256", "samples = 0")
    f = tmp_path / "broken.toml"
    f.write_text(text)
    line = next(i for i, l in enumerate(text.splitlines(), 1) if l.startswith("samples = 0"))
    return f, line


def test_config_error_matches_cli_validate(tmp_path):
    f, line = write_broken(tmp_path)
    with pytest.raises(ramppi.ConfigError) as e:
        ramppi.Controller.from_file(f)
    err = e.value
    assert str(err) == cli_error("validate", f)
    assert (err.file, err.line, err.key) == (str(f), line, "controller.samples")
    assert err.column == 11  # the value's column: "samples = 0"
    with pytest.raises(ramppi.ConfigError) as e2:
        ramppi.validate(f)
    assert str(e2.value) == str(err)


def test_unknown_key_error(tmp_path):
    f = tmp_path / "typo.toml"
    f.write_text(CVAR.read_text().replace("lambda = 0.1", "lambda = 0.1\nsampels = 3"))
    with pytest.raises(ramppi.ConfigError) as e:
        ramppi.Controller.from_file(f)
    assert str(e.value) == cli_error("validate", f)
    assert e.value.key == "controller.sampels" and "did you mean 'samples'" in str(e.value)


def test_input_size_cap(tmp_path):
    """ramppi.set_max_input_mib is the CLI's --max-input-mb: the same cap, the same message."""
    f = tmp_path / "big.toml"
    f.write_text(CVAR.read_text() + ("# " + "x" * 1022 + "\n") * 2048)  # 2 MiB of comments
    assert ramppi.max_input_mib() == 16
    ramppi.Controller.from_file(f, overrides=SMALL)
    try:
        ramppi.set_max_input_mib(1)
        assert ramppi.max_input_mib() == 1
        with pytest.raises(ramppi.ConfigError) as e:
            ramppi.Controller.from_file(f)
        assert str(e.value) == cli_error("validate", f, "--max-input-mb", "1")
        assert "more than the 1 MiB a config file may have" in str(e.value)
        for bad in (0, -1, 1 << 21):
            with pytest.raises(ramppi.ConfigError):
                ramppi.set_max_input_mib(bad)
        assert ramppi.max_input_mib() == 1
    finally:
        ramppi.set_max_input_mib(16)
    # Not a regular file: refused at once (before, Controller.from_file read /dev/zero forever).
    with pytest.raises(ramppi.ConfigError) as e:
        ramppi.Controller.from_file("/dev/zero")
    assert "/dev/zero: is a character device, not a config file" in str(e.value)


def test_override_error_names_the_override():
    with pytest.raises(ramppi.ConfigError) as e:
        ramppi.Controller.from_file(CVAR, overrides={"controller.risk.alpha": 1.5})
    assert str(e.value) == cli_error("bench", CVAR, "--set", "controller.risk.alpha=1.5")
    assert e.value.key == "controller.risk.alpha"
    assert e.value.override == "controller.risk.alpha=1.5"
    assert e.value.file == str(CVAR)
    # Keyword form.
    with pytest.raises(ramppi.ConfigError) as e2:
        ramppi.Controller.from_file(CVAR, controller__risk__alpha=1.5)
    assert str(e2.value) == str(e.value)


def test_from_dict_error_positions():
    with open(CVAR, "rb") as f:
        cfg = tomllib.load(f)
    cfg["controller"]["samples"] = 0
    with pytest.raises(ramppi.ConfigError) as e:
        ramppi.Controller.from_dict(cfg, base_dir=CVAR.parent)
    err = e.value
    assert err.file == "<dict>" and err.key == "controller.samples"
    text_line = ramppi.to_toml(cfg).splitlines()[err.line - 1]
    assert text_line == "samples = 0"
    # The same message after the position as the file's.
    file_msg = None
    try:
        ramppi.Controller.from_toml(ramppi.to_toml(cfg), "x.toml", base_dir=CVAR.parent)
    except ramppi.ConfigError as fe:
        file_msg = str(fe)
    assert str(err).split(": ", 1)[1] == file_msg.split(": ", 1)[1]
    # A wrong type in a plugin's parameters.
    cfg["controller"]["samples"] = 64
    cfg["controller"]["risk"]["alpha"] = "high"
    with pytest.raises(ramppi.ConfigError) as e:
        ramppi.Controller.from_dict(cfg, base_dir=CVAR.parent)
    assert e.value.key == "controller.risk.alpha" and "expected a number" in str(e.value)


def test_missing_plugin_is_a_config_error_naming_it():
    with open(CVAR, "rb") as f:
        cfg = tomllib.load(f)
    cfg["controller"]["risk"]["plugin"] = "no_such_metric"
    with pytest.raises(ramppi.ConfigError, match="risk plugin 'no_such_metric' not found") as e:
        ramppi.Controller.from_dict(cfg, base_dir=CVAR.parent)
    assert e.value.key == "controller.risk.plugin"


def _has_gpu():
    return os.path.exists("/dev/nvidia0") or shutil.which("nvidia-smi") is not None


@pytest.mark.skipif(_has_gpu(), reason="a GPU is here: the CUDA backend may work")
def test_cuda_backend_without_gpu_raises_backend_error():
    with pytest.raises(ramppi.BackendError, match="cuda"):
        ramppi.Controller.from_file(CVAR, overrides=SMALL, backend="cuda")


def test_exception_classes():
    assert issubclass(ramppi.ConfigError, ramppi.Error) and issubclass(ramppi.ConfigError, ValueError)
    assert issubclass(ramppi.PluginError, ramppi.Error)
    assert issubclass(ramppi.BackendError, ramppi.Error)
    e = ramppi.ConfigError("a.toml:3:5: controller.eta = 2: must be in [0, 1]")
    assert (e.file, e.line, e.column, e.key) == ("a.toml", 3, 5, "controller.eta")


def run_sequence(c, x, n):
    return [c.compute(x) for _ in range(n)]


def test_threads_give_the_sequential_results():
    """Four controllers (seeds 1..4) in four Python threads: each gives what it gives alone."""
    x = initial_state(CVAR)
    seq = []
    for seed in range(1, 5):
        c = ramppi.Controller.from_file(CVAR, overrides={**SMALL, "controller.seed": seed,
                                                         "controller.threads": 1})
        seq.append(run_sequence(c, x, 5))
    ctrls = [ramppi.Controller.from_file(CVAR, overrides={**SMALL, "controller.seed": seed,
                                                          "controller.threads": 1})
             for seed in range(1, 5)]
    results = [None] * 4

    def work(i):
        results[i] = run_sequence(ctrls[i], x, 5)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for a, b in zip(seq, results):
        for ua, ub in zip(a, b):
            np.testing.assert_array_equal(ua, ub)
    # Different seeds, different controls (the test would pass trivially otherwise).
    assert not np.array_equal(seq[0][-1], seq[1][-1])


def rss_kb():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") // 1024


@pytest.mark.skipif("libasan" in os.environ.get("LD_PRELOAD", ""),
                    reason="under ASan (tools/sanitize.sh) its quarantine holds freed memory, so RSS grows")
def test_memory_is_flat_over_10000_computes():
    c = ramppi.Controller.from_file(CVAR, overrides={"controller.samples": 16, "controller.rollouts": 4,
                                                     "controller.horizon": 5, "controller.threads": 1})
    x = initial_state(CVAR)
    for _ in range(500):
        c.compute(x)
        c.diagnostics()
    before = rss_kb()
    for i in range(10000):
        c.compute(x)
        if i % 10 == 0:
            c.diagnostics(controls=True)
    grown = rss_kb() - before
    assert grown < 3 * 1024, f"grew {grown} kB over 10 000 compute() calls"
