"""The configuration file of ``dobadrc run`` / ``dobadrc sweep --config`` (TOML) -> Scenario.

Contract (names kept, more may be added)::

    t_final = 5.0                  # s
    [plant]
    kind = "python"                # "python" | "lti" | "crane" | "pendulum" | "dc_motor" | ...
    file = "my_plant.py"           # "python": relative to the config file (or module = "pkg.mod")
    rhs = "my_rhs"                 # f(t, x, u, p) -> dx/dt
    output = "my_out"              # h(t, x, u, p) -> y
    x0 = [0.0, 0.0]                # ("lti": A, B, C, D as lists of rows)
    [plant.params]                 # p in this order; built-ins: overrides by name
    J = 0.05
    [[channel]]
    name = "theta"; output = 0; input = 0; order = 2; scheme = "dob_adrc"
    beta = 20.0; wn = 6.0; zeta = 1.0; eps = 0.2; eps_on = "observer"
    # or Gao's bandwidths instead of wn/zeta/eps: wc = 6.0; wo = 30.0 (rad/s)
    # schemes: "roeso_adrc", "dob_adrc", "leso_adrc", "pid" (n <= 2)
    feedforward = true; beta_scale = 1.0
    # sampled: sample_time, discretization, limit, rate_limit, delay, observer_input
    tracking_band = 0.01           # the tracked verdict's band (default: 2 % of |r(T) - y(0)|)
    [channel.reference]
    kind = "bezier"                # initial, final, t0, tf, r | "constant": value
    [[disturbance]]
    input = 0; kind = "step"       # step: amplitude, time | sine: amplitude, omega, phase, start
                                   # spec: amplitude, step, step_time
    [solver]                       # rtol, atol, output_dt, max_steps

A config is code where it names a Python file or module (``kind = "python"``): reading it
imports that file or module and calls its functions, as running the file would.  Read a
config from someone else as you would their script.  Modules of Python's standard library
are refused (``module = "builtins"`` is not a plant).  ``[solver]``: ``rtol`` in
``[1e-14, 1e-3]``, ``atol`` in ``(0, 1e-2]``; a channel's ``order`` is an integer
``1..20``.

Every error names the field (``channel[0].wn: ...``).  Every key, its type and default is
in :mod:`dobadrc.simulation.config_schema`, which this parser checks against (and which the
documentation's configuration reference is rendered from).
"""

from __future__ import annotations

import importlib
import importlib.util
import math
import os
import sys

import numpy as np

from .._files import protect
from .._toml import read_toml
from ..disturbances import SineDisturbance, SpecWaveform, StepDisturbance
from ..plants import BUILTIN, Plant
from ..references import ConstantReference, RestToRest
from .config_schema import table
from .loop import Channel, Scenario, SolverSettings

__all__ = ["load_config", "scenario_from_config"]

_DIST = {"step": StepDisturbance, "sine": SineDisturbance, "spec": SpecWaveform}


def _err(field, msg):
    return ValueError(f"config {field}: {msg}")


def _table(v, field):
    if not isinstance(v, dict):
        raise _err(field, "must be a table")
    return v


def _unknown(d, allowed, field):
    for k in d:
        if k not in allowed:
            raise _err(
                f"{field}.{k}" if field else k, f"unknown key (known: {', '.join(sorted(allowed))})"
            )


def _number(v, field, positive=False):
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise _err(field, f"must be a finite number (got {v!r})")
    if positive and v <= 0:
        raise _err(field, f"must be > 0 (got {v!r})")
    return float(v)


def _kind(d, field, default=None):
    """``d["kind"]`` as a string (``default`` when absent)."""
    v = d.get("kind", default)
    if not isinstance(v, str):
        raise _err(f"{field}.kind" if field else "kind", f"must be a string (got {v!r})")
    return v


def _vector(v, field):
    """A non-empty list of finite numbers, as a float array."""
    if not isinstance(v, list) or not v:
        raise _err(field, f"must be a non-empty list of numbers (got {v!r})")
    return np.array([_number(x, field) for x in v])


def _index(v, field):
    if isinstance(v, bool) or not isinstance(v, int) or v < 0:
        raise _err(field, f"must be an index >= 0 (got {v!r})")
    return v


def _load_module(pl, base_dir):
    if "file" in pl:
        path = pl["file"]
        if not isinstance(path, str):
            raise _err("plant.file", "must be a path")
        path = os.path.join(base_dir, path)
        if not os.path.isfile(path):
            raise _err("plant.file", f"{path} does not exist")
        protect(path)  # an input of the running command: no writer replaces it
        name = "dobadrc_user_" + os.path.splitext(os.path.basename(path))[0]
        spec = importlib.util.spec_from_file_location(name, path)
        mod = importlib.util.module_from_spec(spec)
        sys.modules[name] = mod
        try:
            # the file's code run directly, not through importlib's loader: Ctrl-C during a
            # slow plant import is then raised at once (the console script holds an
            # interrupt back only inside the import machinery, where raising is unsafe)
            with open(path, "rb") as fh:
                code = compile(fh.read(), path, "exec")
            exec(code, mod.__dict__)  # noqa: S102 - a config's plant file is code (module doc)
        except SystemExit as exc:  # a plant file's sys.exit() ends no dobadrc command
            raise _err("plant.file", f"{path} called sys.exit({exc.code!r}) while it was "
                       "imported") from None  # fmt: skip
        except Exception as exc:
            raise _err("plant.file", f"{path} failed to import: {exc}") from None
        return mod
    if "module" in pl:
        if not isinstance(pl["module"], str):
            raise _err("plant.module", "must be a module name")
        if pl["module"].split(".")[0] in sys.stdlib_module_names:
            raise _err("plant.module", f"{pl['module']!r} is a module of Python's standard "
                       "library, not a plant (a config's module is imported and run)")  # fmt: skip
        try:
            return importlib.import_module(pl["module"])
        except SystemExit as exc:
            raise _err("plant.module", f"{pl['module']!r} called sys.exit({exc.code!r}) while "
                       "it was imported") from None  # fmt: skip
        except Exception as exc:
            raise _err("plant.module", f"cannot import {pl['module']!r}: {exc}") from None
    raise _err("plant", 'kind "python" needs file or module')


def _plant(pl, base_dir, need_inputs=1) -> Plant:
    pl = _table(pl, "plant")
    kind = _kind(pl, "plant")
    params = _table(pl.get("params", {}), "plant.params")
    for k, v in params.items():
        _number(v, f"plant.params.{k}")
    x0 = pl.get("x0")
    if x0 is not None:
        x0 = _vector(x0, "plant.x0")
    if not isinstance(pl.get("name", ""), str):
        raise _err("plant.name", f"must be a string (got {pl['name']!r})")
    if kind == "python":
        _unknown(pl, table("plant_python").names(), "plant")
        mod = _load_module(pl, base_dir)
        fns = []
        for key in ("rhs", "output"):
            if key not in pl:
                raise _err(f"plant.{key}", "missing (name of a function in the plant file)")
            fn = getattr(mod, str(pl[key]), None)
            if not callable(fn):
                raise _err(f"plant.{key}", f"no function {pl[key]!r} in the plant file")
            fns.append(fn)
        if x0 is None:
            raise _err("plant.x0", "missing (the initial state fixes the number of states)")
        x0 = np.asarray(x0, dtype=float)
        p = np.array(list(params.values()), dtype=float)
        try:
            y = np.asarray(fns[1](0.0, x0.copy(), np.zeros(64), p), dtype=float)
            nu = _count_inputs(fns[0], x0, p)
        except ValueError:
            raise
        except Exception as exc:
            raise _err("plant.output", f"failed at x0: {exc}") from None
        stem = os.path.splitext(os.path.basename(pl.get("file", pl.get("module", "plant"))))[0]
        try:
            return Plant.from_functions(
                fns[0], fns[1], states=x0.size, inputs=max(nu, need_inputs),
                outputs=max(y.size, 1), params=params, x0=x0, name=pl.get("name", stem),
            )  # fmt: skip
        except ValueError as exc:
            raise _err("plant", str(exc)) from None
    if kind == "lti":
        _unknown(pl, table("plant_lti").names(), "plant")
        mats = []
        for key in ("A", "B", "C"):
            if key not in pl:
                raise _err(f"plant.{key}", "missing (a list of rows)")
            mats.append(pl[key])
        mats.append(pl.get("D", []))
        for key, m in zip("ABCD", mats, strict=True):  # numbers only: TOML true is not 1.0
            for i, row in enumerate(m if isinstance(m, list) else [m]):
                for j, v in enumerate(row if isinstance(row, list) else [row]):
                    _number(v, f"plant.{key}[{i}][{j}]")
        try:
            return Plant.from_lti(tuple(mats), x0=x0, name=pl.get("name", "lti"))
        except (ValueError, TypeError) as exc:
            raise _err("plant", str(exc)) from None
    if kind in BUILTIN:
        _unknown(pl, table("plant_builtin").names(), "plant")
        if kind == "crane":
            from ..plants import CraneParams, crane_plant

            try:
                return crane_plant(CraneParams().replace(**params))
            except ValueError as exc:
                raise _err("plant.params", str(exc)) from None
        kw = {} if x0 is None else {"x0": x0}
        if kind == "chain":
            kw["n"] = _index(
                pl.get("order", table("plant_builtin").default("order")), "plant.order"
            )
        try:
            plant = BUILTIN[kind](**kw)
        except ValueError as exc:
            raise _err("plant", str(exc)) from None
        try:
            plant.params = plant.with_params(**params)
        except ValueError as exc:
            raise _err("plant.params", str(exc)) from None
        return plant
    raise _err("plant.kind", f"must be python, lti or one of {', '.join(BUILTIN)} (got {kind!r})")


def _count_inputs(f, x0, p):
    """Smallest number of inputs ``f`` accepts and returns the right shape for."""
    last = None
    for nu in range(1, 17):
        try:
            v = np.asarray(f(0.0, x0.copy(), np.zeros(nu), p), dtype=float)
        except IndexError as exc:
            last = exc
            continue
        except Exception as exc:
            raise _err("plant.rhs", f"failed at x0: {exc}") from None
        if v.shape != x0.shape:
            raise _err("plant.rhs", f"must return shape {x0.shape} (got {v.shape})")
        return nu
    raise _err("plant.rhs", f"failed at x0 for every input count: {last}")


def _reference(d, field):
    d = _table(d, field)
    kind = _kind(d, field, table("reference_bezier").default("kind"))
    if kind == "bezier":
        _unknown(d, table("reference_bezier").names(), field)
        kw = {k: _number(d[k], f"{field}.{k}") for k in ("initial", "final", "t0", "tf") if k in d}
        if "r" in d:
            kw["r"] = _index(d["r"], f"{field}.r")
        try:
            return RestToRest(**kw)
        except ValueError as exc:
            raise _err(field, str(exc)) from None
    if kind == "constant":
        _unknown(d, table("reference_constant").names(), field)
        return ConstantReference(
            _number(d.get("value", ConstantReference().value), f"{field}.value")
        )
    raise _err(f"{field}.kind", f"must be bezier or constant (got {kind!r})")


def _channel(d, k):
    f = f"channel[{k}]"
    d = _table(d, f)
    _unknown(d, table("channel").names(), f)
    kw = {}
    for key in ("output", "input"):
        kw[key] = _index(d.get(key, 0), f"{f}.{key}")
    for key in ("order",):
        if key not in d:
            raise _err(f"{f}.order", "missing")
        kw["order"] = _index(d["order"], f"{f}.order")
    if "beta" not in d:
        raise _err(f"{f}.beta", "missing")
    kw["beta"] = _number(d["beta"], f"{f}.beta")
    gao = "wc" in d or "wo" in d
    if gao and any(k in d for k in ("wn", "zeta", "eps")):
        raise _err(f, "give wn, zeta, eps or wc, wo (not both)")
    for key in ("wc", "wo") if gao else ("wn", "zeta", "eps"):
        if key not in d:
            raise _err(f"{f}.{key}", "missing")
    if gao:
        bw = (
            _number(d["wc"], f"{f}.wc", positive=True),
            _number(d["wo"], f"{f}.wo", positive=True),
        )
    else:
        kw["tuning"] = tuple(
            _number(d[k], f"{f}.{k}", positive=True) for k in ("wn", "zeta", "eps")
        )
    if "reference" in d:
        kw["reference"] = _reference(d["reference"], f"{f}.reference")
    for key in ("scheme", "eps_on", "discretization", "observer_input", "name"):
        if key in d:
            if not isinstance(d[key], str):
                raise _err(f"{f}.{key}", "must be a string")
            kw[key] = d[key]
    kw.setdefault("scheme", table("channel").default("scheme"))
    for key in ("beta_scale", "sample_time", "rate_limit", "tracking_band"):
        if key in d:
            kw[key] = _number(d[key], f"{f}.{key}", positive=True)
    if "feedforward" in d:
        v = d["feedforward"]
        kw["feedforward"] = v if isinstance(v, bool) else _number(v, f"{f}.feedforward")
    if "delay" in d:
        if not isinstance(d["delay"], bool):
            raise _err(f"{f}.delay", "must be true or false")
        kw["delay"] = d["delay"]
    if "limit" in d:
        v = d["limit"]
        kw["limit"] = (
            tuple(_number(x, f"{f}.limit") for x in v)
            if isinstance(v, list)
            else _number(v, f"{f}.limit", positive=True)
        )
    try:
        if gao:
            from ..design import design_from_bandwidths

            kw["controller"] = design_from_bandwidths(
                kw["scheme"], kw["order"], kw.pop("beta"), *bw
            )
            kw.pop("scheme")
        return Channel(**kw)
    except ValueError as exc:
        raise _err(f, str(exc).removeprefix("channel ")) from None


def _disturbance(d, k):
    f = f"disturbance[{k}]"
    d = _table(d, f)
    kind = _kind(d, f, "")
    if kind not in _DIST:
        raise _err(f"{f}.kind", f"must be one of {', '.join(_DIST)} (got {kind!r})")
    keys = table(f"disturbance_{kind}").names()
    _unknown(d, keys, f)
    kw = {k2: _number(d[k2], f"{f}.{k2}") for k2 in keys - {"kind", "input"} if k2 in d}
    inp = _index(d.get("input", 0), f"{f}.input")
    try:
        return _DIST[kind](inp, **kw)
    except (TypeError, ValueError) as exc:
        raise _err(f, str(exc)) from None


def scenario_from_config(data: dict, base_dir: str = ".", plant: Plant | None = None) -> Scenario:
    """Build a :class:`Scenario` from a configuration dict (TOML-shaped).

    ``plant``: the plant already built from this ``data["plant"]`` (a session that changes
    only the loop, such as ``dobadrc app``, builds it once); ``None`` builds it.
    """
    _unknown(data, table("top").names(), "")
    if "plant" not in data:
        raise _err("plant", "missing")
    wanted = [c.get("input", 0) for c in data.get("channel", []) if isinstance(c, dict)]
    wanted += [d.get("input", 0) for d in data.get("disturbance", []) if isinstance(d, dict)]
    need = max([int(v) + 1 for v in wanted if isinstance(v, int) and v >= 0] or [1])
    plant = plant if plant is not None else _plant(data["plant"], base_dir, need)
    chans = data.get("channel")
    if not isinstance(chans, list) or not chans:
        raise _err("channel", "need at least one [[channel]]")
    channels = [_channel(c, k) for k, c in enumerate(chans)]
    dists = [_disturbance(d, k) for k, d in enumerate(data.get("disturbance", []))]
    solver = SolverSettings()
    if "solver" in data:
        s = _table(data["solver"], "solver")
        _unknown(s, table("solver").names(), "solver")
        try:
            solver = SolverSettings(**s)
        except (TypeError, ValueError) as exc:
            raise _err("solver", str(exc)) from None
    t_final = _number(
        data.get("t_final", table("top").default("t_final")), "t_final", positive=True
    )
    try:
        return Scenario(plant, channels, dists, t_final, solver, name=str(data.get("name", "")))
    except ValueError as exc:
        raise _err("channel" if "channel" in str(exc) else "scenario", str(exc)) from None


def load_config(path: str) -> Scenario:
    """Read a configuration file (see module docstring); errors name the field or the line."""
    protect(path)  # an input of the running command: no writer replaces it
    return scenario_from_config(read_toml(path), os.path.dirname(os.path.abspath(path)))


def is_generic_config(path: str) -> bool:
    """Whether a TOML file is a generic config (has a ``[plant]`` table) or a crane scenario."""
    try:
        return "plant" in read_toml(path)
    except ValueError:
        return False
