"""The configuration file of ``dobadrc run`` / ``dobadrc sweep --config`` (TOML) -> Scenario.

Contract (names kept, more may be added)::

    t_final = 5.0                  # s
    [plant]
    kind = "python"                # "python" | "lti" | "crane" | "pendulum" | "dc_motor" | ...
    file = "my_plant.py"           # "python": relative to the config file (or module = "pkg.mod")
    rhs = "my_rhs"                 # f(t, x, u, p) -> dx/dt (with sample_time = Ts: x_{k+1})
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
    [channel.noise]                # std, bandwidth_hz (continuous), quantization (sampled), seed
    [[disturbance]]
    input = 0; kind = "step"       # step: amplitude, time | sine: amplitude, omega, phase, start
                                   # spec: amplitude, step, step_time
    [solver]                       # rtol, atol, output_dt, max_steps

A config is code where it names a Python file or module (``kind = "python"``): reading it
imports that file or module and calls its functions, as running the file would.  Read a
config from someone else as you would their script.  Modules of Python's standard library
are refused (``module = "builtins"`` is not a plant).  ``[solver]``: ``rtol`` in
``[1e-14, 1e-3]``, ``atol`` in ``(0, 1e-2]``; a channel's ``order`` is an integer ``1..20``.

Every error names the field (``channel[0].wn: ...``).  Every key, its type and default is in
:mod:`dobadrc.config._schema`, which this parser checks against (the configuration reference
is rendered from it).
"""

from __future__ import annotations

import os

from .._files import protect
from .._toml import read_toml
from ..disturbances import SineDisturbance, SpecWaveform, StepDisturbance
from ..loop._groups import ChannelGroup
from ..loop._scenario import Channel, Scenario
from ..loop._solver import SolverSettings
from ..noise import MeasurementNoise
from ..plants import Plant
from ..references import ConstantReference, RestToRest
from ._fields import (
    as_index,
    as_kind,
    as_number,
    as_table,
    as_vector,
    check_unknown,
    field_error,
)
from ._plant_table import plant_from_table
from ._schema import table

__all__ = ["load_config", "scenario_from_config"]

_DIST = {"step": StepDisturbance, "sine": SineDisturbance, "spec": SpecWaveform}


def _reference(d, field):
    d = as_table(d, field)
    kind = as_kind(d, field, table("reference_bezier").default("kind"))
    if kind == "bezier":
        check_unknown(d, table("reference_bezier").names(), field)
        keys = ("initial", "final", "t0", "tf")
        kw = {k: as_number(d[k], f"{field}.{k}") for k in keys if k in d}
        if "r" in d:
            kw["r"] = as_index(d["r"], f"{field}.r")
        try:
            return RestToRest(**kw)
        except ValueError as exc:
            raise field_error(field, str(exc)) from None
    if kind == "constant":
        check_unknown(d, table("reference_constant").names(), field)
        return ConstantReference(
            as_number(d.get("value", ConstantReference().value), f"{field}.value")
        )
    raise field_error(f"{field}.kind", f"must be bezier or constant (got {kind!r})")


def _noise(d, field):
    d = as_table(d, field)
    check_unknown(d, table("noise").names(), field)
    kw = {}
    for key in ("std", "bandwidth_hz", "quantization"):
        if key in d:
            kw[key] = as_number(d[key], f"{field}.{key}")
    if "seed" in d:
        kw["seed"] = as_index(d["seed"], f"{field}.seed")
    try:
        return MeasurementNoise(**kw)
    except ValueError as exc:
        raise field_error(field, str(exc).removeprefix("noise ")) from None


def _channel(d, k):
    f = f"channel[{k}]"
    d = as_table(d, f)
    check_unknown(d, table("channel").names(), f)
    kw = {}
    for key in ("output", "input"):
        kw[key] = as_index(d.get(key, 0), f"{f}.{key}")
    for key in ("order",):
        if key not in d:
            raise field_error(f"{f}.order", "missing")
        kw["order"] = as_index(d["order"], f"{f}.order")
    if "beta" not in d:
        raise field_error(f"{f}.beta", "missing")
    kw["beta"] = as_number(d["beta"], f"{f}.beta")
    gao = "wc" in d or "wo" in d
    if gao and any(k in d for k in ("wn", "zeta", "eps")):
        raise field_error(f, "give wn, zeta, eps or wc, wo (not both)")
    for key in ("wc", "wo") if gao else ("wn", "zeta", "eps"):
        if key not in d:
            raise field_error(f"{f}.{key}", "missing")
    if gao:
        bw = (
            as_number(d["wc"], f"{f}.wc", positive=True),
            as_number(d["wo"], f"{f}.wo", positive=True),
        )
    else:
        kw["tuning"] = tuple(
            as_number(d[k], f"{f}.{k}", positive=True) for k in ("wn", "zeta", "eps")
        )
    if "reference" in d:
        kw["reference"] = _reference(d["reference"], f"{f}.reference")
    if "noise" in d:
        kw["noise"] = _noise(d["noise"], f"{f}.noise")
    for key in ("scheme", "eps_on", "discretization", "observer_input", "name"):
        if key in d:
            if not isinstance(d[key], str):
                raise field_error(f"{f}.{key}", "must be a string")
            kw[key] = d[key]
    kw.setdefault("scheme", table("channel").default("scheme"))
    if "extension" in d:
        kw["extension"] = as_index(d["extension"], f"{f}.extension")
    for key in ("beta_scale", "sample_time", "rate_limit", "tracking_band"):
        if key in d:
            kw[key] = as_number(d[key], f"{f}.{key}", positive=True)
    if "feedforward" in d:
        v = d["feedforward"]
        kw["feedforward"] = v if isinstance(v, bool) else as_number(v, f"{f}.feedforward")
    if "delay" in d:
        if not isinstance(d["delay"], bool):
            raise field_error(f"{f}.delay", "must be true or false")
        kw["delay"] = d["delay"]
    if "limit" in d:
        v = d["limit"]
        kw["limit"] = (
            tuple(as_number(x, f"{f}.limit", infinite=True) for x in v)  # -inf: no lower
            if isinstance(v, list)
            else as_number(v, f"{f}.limit", positive=True)
        )
    try:
        if gao:
            from ..design import design_from_bandwidths

            kw["controller"] = design_from_bandwidths(
                kw["scheme"],
                kw["order"],
                kw.pop("beta"),
                **dict(zip(("wc", "wo"), bw, strict=True)),
            )
            kw.pop("scheme")
        return Channel(**kw)
    except ValueError as exc:
        raise field_error(f, str(exc).removeprefix("channel ")) from None


def _disturbance(d, k):
    f = f"disturbance[{k}]"
    d = as_table(d, f)
    kind = as_kind(d, f, "")
    if kind not in _DIST:
        raise field_error(f"{f}.kind", f"must be one of {', '.join(_DIST)} (got {kind!r})")
    keys = table(f"disturbance_{kind}").names()
    check_unknown(d, keys, f)
    kw = {k2: as_number(d[k2], f"{f}.{k2}") for k2 in keys - {"kind", "input"} if k2 in d}
    inp = as_index(d.get("input", 0), f"{f}.input")
    try:
        return _DIST[kind](inp, **kw)
    except (TypeError, ValueError) as exc:
        raise field_error(f, str(exc)) from None


def _group(d, k):
    f = f"group[{k}]"
    d = as_table(d, f)
    check_unknown(d, table("group").names(), f)
    for key in ("channels", "B_hat"):
        if key not in d:
            raise field_error(f"{f}.{key}", "missing")
    if not isinstance(d["channels"], list) or not all(isinstance(c, str) for c in d["channels"]):
        raise field_error(f"{f}.channels", "must be a list of channel names")
    rows = d["B_hat"]
    if not isinstance(rows, list) or not all(isinstance(r, list) for r in rows):
        raise field_error(f"{f}.B_hat", "must be a list of rows")
    B = [[as_number(v, f"{f}.B_hat[{i}][{j}]") for j, v in enumerate(r)]
         for i, r in enumerate(rows)]  # fmt: skip
    fh = None
    if "f_hat" in d:
        fh = as_vector(d["f_hat"], f"{f}.f_hat")
    try:
        return ChannelGroup(tuple(d["channels"]), B, fh)
    except ValueError as exc:
        raise field_error(f, str(exc).removeprefix("group ")) from None


def scenario_from_config(data: dict, base_dir: str = ".", plant: Plant | None = None) -> Scenario:
    """Build a :class:`Scenario` from a configuration dict (TOML-shaped).

    ``plant``: the plant already built from this ``data["plant"]`` (a session that changes
    only the loop, such as ``dobadrc app``, builds it once); ``None`` builds it.
    """
    check_unknown(data, table("top").names(), "")
    if "plant" not in data:
        raise field_error("plant", "missing")
    wanted = [c.get("input", 0) for c in data.get("channel", []) if isinstance(c, dict)]
    wanted += [d.get("input", 0) for d in data.get("disturbance", []) if isinstance(d, dict)]
    need = max([int(v) + 1 for v in wanted if isinstance(v, int) and v >= 0] or [1])
    plant = plant if plant is not None else plant_from_table(data["plant"], base_dir, need)
    chans = data.get("channel")
    if not isinstance(chans, list) or not chans:
        raise field_error("channel", "need at least one [[channel]]")
    channels = [_channel(c, k) for k, c in enumerate(chans)]
    dists = [_disturbance(d, k) for k, d in enumerate(data.get("disturbance", []))]
    groups = [_group(g, k) for k, g in enumerate(data.get("group", []))]
    solver = SolverSettings()
    if "solver" in data:
        s = as_table(data["solver"], "solver")
        check_unknown(s, table("solver").names(), "solver")
        try:
            solver = SolverSettings(**s)
        except (TypeError, ValueError) as exc:
            raise field_error("solver", str(exc)) from None
    t_final = as_number(
        data.get("t_final", table("top").default("t_final")), "t_final", positive=True
    )
    try:
        return Scenario(plant, channels, dists, t_final, solver, name=str(data.get("name", "")),
                        groups=groups)  # fmt: skip
    except ValueError as exc:
        raise field_error("channel" if "channel" in str(exc) else "scenario", str(exc)) from None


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
