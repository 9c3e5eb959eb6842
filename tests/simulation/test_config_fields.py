"""Every config field, given a value of the wrong type, shape or range, is refused with one
line that names it (issue 10, item 2), or accepted: never a TypeError, a numpy warning or a
MemoryError from deep inside.

Each base config below sets every field its reader knows; each leaf is replaced in turn by
each value of ``BAD``.  Accepted values are fine (``2.5`` is a valid time), so the test
checks the way a value is refused, not that it is."""

from __future__ import annotations

import copy
import math
import warnings

import pytest

from dobadrc.config import scenario_from_config
from dobadrc.experiments.crane import scenario_from_dict
from dobadrc.loop import build

BAD = ["x", [1, 2], [], -1, 0, 1e308, -1e308, True, {"a": 1}, math.nan, math.inf, 2.5, 10**30]

CHANNEL = {
    "name": "th", "output": 0, "input": 0, "order": 2, "scheme": "dob_adrc", "beta": 20.0,
    "wn": 6.0, "zeta": 1.0, "eps": 0.2, "eps_on": "observer", "feedforward": True,
    "beta_scale": 1.0, "sample_time": 0.01, "discretization": "zoh", "limit": [-50.0, 50.0],
    "rate_limit": 1e4, "delay": False, "observer_input": "applied",
    "reference": {"kind": "bezier", "initial": 0.0, "final": 1.0, "t0": 0.2, "tf": 1.0, "r": 4},
}  # fmt: skip
GENERIC = {
    "t_final": 2.0,
    "name": "fuzz",
    "plant": {"kind": "pendulum", "x0": [0.1, 0.0], "params": {"m": 1.0}},
    "channel": [CHANNEL],
    "disturbance": [
        {"input": 0, "kind": "step", "amplitude": 1.0, "time": 0.5},
        {"input": 0, "kind": "sine", "amplitude": 1.0, "omega": 2.0, "phase": 0.0, "start": 0.1},
        {"input": 0, "kind": "spec", "amplitude": 1.0, "step": 0.5, "step_time": 0.3},
    ],
    "solver": {"rtol": 1e-6, "atol": 1e-8, "output_dt": 0.01, "max_steps": 100000},
}
PLANTS = {
    "lti": {"kind": "lti", "A": [[0.0, 1.0], [-1.0, -0.5]], "B": [[0.0], [2.0]],
            "C": [[1.0, 0.0]], "D": [[0.0]], "x0": [0.0, 0.0], "name": "m"},
    "chain": {"kind": "chain", "order": 2, "x0": [0.0, 0.0]},
    "python": {"kind": "python", "file": "plant.py", "rhs": "rhs", "output": "out",
               "x0": [0.0, 0.0], "params": {"k": 20.0, "b": 0.5}, "name": "p"},
}  # fmt: skip
GAO = {**{k: v for k, v in CHANNEL.items() if k not in ("wn", "zeta", "eps", "eps_on")},
       "scheme": "leso_adrc", "wc": 5.0, "wo": 20.0,
       "reference": {"kind": "constant", "value": 1.0}}  # fmt: skip
CRANE = {
    "eps_on": "observer", "disturbance": "force", "beta_scale": 1.0, "t0": 1.0, "tf": 6.0,
    "T": 12.0, "target": [2.5, 2.5], "with_motors": True, "motor_inductance": False,
    "waveform": "sine", "sine_amplitude": [1.0, 0.1], "sine_omega": 1.0, "sample_time": 0.001,
    "discretization": "tustin", "voltage_limit": [800.0, 50.0], "rate_limit": [1e5, 1e4],
    "delay": False, "observer_input": "applied", "y1": {"wn": 4.0, "zeta": 1.0, "eps": 0.2},
    "y2": {"wn": 12.0, "zeta": 1.5, "eps": 0.3}, "crane": {"m2": 60.0},
    "solver": {"rtol": 1e-8, "atol": 1e-8, "output_dt": 0.01},
}  # fmt: skip


def _leaves(d, path=()):
    if isinstance(d, dict):
        for k, v in d.items():
            yield from _leaves(v, (*path, k))
    elif isinstance(d, list) and d and isinstance(d[0], dict):
        for i, v in enumerate(d):
            yield from _leaves(v, (*path, i))
    else:
        yield path


def _set(d, path, v):
    for p in path[:-1]:
        d = d[p]
    d[path[-1]] = v


def _fuzz(base, make, where):
    """Every leaf of ``base`` set to every value of BAD; returns the refusals seen."""
    refused = 0
    for path in _leaves(base):
        for v in BAD:
            d = copy.deepcopy(base)
            _set(d, path, v)
            with warnings.catch_warnings():
                warnings.simplefilter("error")  # a numpy/scipy warning is a failure too
                try:
                    make(d)
                except (ValueError, OSError) as exc:
                    refused += 1
                    msg = str(exc)
                    assert "\n" not in msg and len(msg) < 400, (path, v, msg)
                    # the field, or the table it sits in (a channel's tuning as a whole)
                    named = [str(path[-1]), *where(path)]
                    assert any(n in msg for n in named), (path, v, msg)
                except Exception as exc:  # noqa: BLE001 - the point of the test
                    pytest.fail(f"{path} = {v!r}: {type(exc).__name__}: {exc}")
    return refused


def _generic_where(path):
    if path[0] == "channel":
        return [f"channel[{path[1]}]", "channel th"]
    return [".".join(str(p) for p in path[:-1])] if len(path) > 1 else []


@pytest.mark.parametrize("variant", ["pendulum", "lti", "chain", "python", "gao"])
def test_every_generic_config_field_is_checked(variant, tmp_path):
    (tmp_path / "plant.py").write_text(
        "import numpy as np\n"
        "def rhs(t, x, u, p):\n    return np.array([x[1], p[0] * u[0] - p[1] * x[1]])\n"
        "def out(t, x, u, p):\n    return np.array([x[0]])\n"
    )
    base = copy.deepcopy(GENERIC)
    if variant in PLANTS:
        base["plant"] = copy.deepcopy(PLANTS[variant])
    if variant == "gao":
        base["channel"] = [copy.deepcopy(GAO)]
    only = ("channel",) if variant == "gao" else ("plant",) if variant in PLANTS else None
    if only:  # the rest of the config is the pendulum's, fuzzed there
        keep = set(only)
        fuzzed = {k: v for k, v in base.items() if k in keep}

        def make(d):
            build(scenario_from_config({**base, **d}, str(tmp_path)))

        assert _fuzz(fuzzed, make, _generic_where) > 10
    else:
        assert _fuzz(base, lambda d: build(scenario_from_config(d, str(tmp_path))),
                     _generic_where) > 100  # fmt: skip


def test_every_crane_config_field_is_checked():
    def make(d):
        sc = scenario_from_dict(d)
        for scheme in ("roeso_adrc", "dob_adrc"):
            build(sc.to_scenario(scheme))

    def where(path):
        return [f"channel {path[0]}", f"field {path[0]}"] if len(path) > 1 else []

    assert _fuzz(CRANE, make, where) > 100
