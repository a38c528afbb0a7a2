"""Plugins written in Python, for prototyping: a dynamics, cost or risk metric as a Python
function over numpy batches, registered in-process and then named in a config like any
other plugin (``plugin = "my_cost"``).

The function sees the batches the C++ plugin ops receive (copies, float32):

* cost ``fn(x, u, k, params) -> (count,)``: x (count, nx) states at step k, u (count, nu)
  the controls applied at step k, or None where the cost is a terminal cost phi(x_K).
  The framework adds ``weight * cost`` to each sample's total.
* risk ``fn(values, peaks, params) -> float``: rho_m of one sample from its N risk costs
  (values, already scaled by B, the paper's (16)) and the largest step cost of each rollout
  (peaks).
* dynamics ``fn(x, u, dt, params) -> (count, nx)``: x_{k+1} = F(x_k, u_k). The disturbed
  step of the risk rollouts is F(x, u) + g * w unless ``disturbed_step(x, u, w, g, dt,
  params)`` is given.

``params`` is a dict of the declared parameters with the config's values (floats, ints,
bools, strings for choices, read-only float32 arrays for lists). Declare them as defaults
(``params={"q": [1.0, 1.0], "alpha": 0.9}``) or with ``ramppi.param(default, lo=..., ...)``
for a range, unit and doc; the loader checks and lists them as for a C++ plugin.

Cost: every call takes the GIL and runs Python: about 5-15 us per call on top of the
function's own work, and the CPU backend calls a cost once per horizon step for each chunk
of 16 samples and once per step for each sample's N risk rollouts, a risk metric once per
sample (docs/python.md has the measured figures). Calls from the backend's worker threads
are serialised by the GIL. CPU backend only: a config that uses a Python plugin with
``backend = "cuda"`` raises BackendError. An exception in the function makes that
``compute()`` raise PluginError with the traceback (the iteration's outputs are NaN: the
controller holds its control).
"""

import numbers

from . import _core

__all__ = ["param", "register_cost", "register_risk", "register_dynamics", "unregister",
           "registered_plugins", "python_plugin_calls"]


class param:
    """A declared parameter: its default, and optionally its range (``lo``/``hi``, open or
    closed), ``unit``, ``doc``, ``choices`` (a string parameter), ``capacity`` (the most
    values a list holds; default max(64, len(default))) and ``row`` (numbers per row of a
    list given as [[...], ...])."""

    def __init__(self, default, *, lo=None, hi=None, lo_open=False, hi_open=False, unit="1",
                 doc="", choices=None, capacity=None, row=0):
        self.default, self.lo, self.hi = default, lo, hi
        self.lo_open, self.hi_open, self.unit, self.doc = lo_open, hi_open, unit, doc
        self.choices, self.capacity, self.row = choices, capacity, row

    def spec(self, name):
        d = self.default
        if hasattr(d, "tolist"):
            d = d.tolist()
        s = {"name": name, "unit": self.unit, "doc": self.doc, "lo": self.lo, "hi": self.hi,
             "lo_open": self.lo_open, "hi_open": self.hi_open, "row": self.row}
        if isinstance(d, bool):
            s["type"] = "bool"
        elif isinstance(d, numbers.Integral):
            s["type"] = "int"
        elif isinstance(d, numbers.Real):
            s["type"] = "float"
            d = float(d)
        elif isinstance(d, str):
            if not self.choices:
                raise ValueError(f"parameter '{name}': a string parameter needs choices=[...]")
            s["type"] = "enum"
            s["choices"] = list(self.choices)
        elif isinstance(d, (list, tuple)):
            flat = []
            for e in d:
                flat.extend(e if isinstance(e, (list, tuple)) else [e])
            d = [float(e) for e in flat]
            s["type"] = "float_list"
            s["capacity"] = int(self.capacity or max(64, len(d)))
        else:
            raise TypeError(f"parameter '{name}': default {self.default!r} is not a number, "
                            f"bool, string or list of numbers")
        s["default"] = d
        return s


def _specs(params):
    out = []
    for name, v in (params or {}).items():
        p = v if isinstance(v, param) else param(v)
        out.append(p.spec(name))
    return out


def register_cost(name, fn, params=None, *, doc="", validate=None):
    """Registers ``fn(x, u, k, params) -> costs`` as the cost plugin ``name``.
    ``validate(params, state_dim, control_dim)`` may return a message (str) for values that
    do not fit together, or None."""
    _core._register_plugin("cost", name, fn, _specs(params), doc, validate=validate)


def register_risk(name, fn, params=None, *, doc="", validate=None):
    """Registers ``fn(values, peaks, params) -> rho`` as the risk plugin ``name``."""
    _core._register_plugin("risk", name, fn, _specs(params), doc, validate=validate)


def register_dynamics(name, fn, state_dim, control_dim, params=None, *, state_names=None,
                      control_names=None, disturbed_step=None, doc="", validate=None):
    """Registers ``fn(x, u, dt, params) -> x_next`` as the dynamics plugin ``name`` with
    ``state_dim`` states and ``control_dim`` controls (names: lists of strings, for logs)."""
    _core._register_plugin("dynamics", name, fn, _specs(params), doc, int(state_dim),
                           int(control_dim), ",".join(state_names or []),
                           ",".join(control_names or []), validate, disturbed_step)


def unregister(name):
    """Removes the in-process plugin ``name`` (configs loaded later no longer find it);
    False where there was none."""
    return _core._unregister_plugin(name)


def registered_plugins():
    """The in-process plugins: {name: kind}."""
    return dict(_core._registered_plugins())


def python_plugin_calls(name):
    """How many times the Python plugin ``name`` has been called (for cost accounting)."""
    return _core._python_plugin_calls(name)
