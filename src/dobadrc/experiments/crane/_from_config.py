"""The crane experiment a config of the one format describes: the inverse of
:func:`~dobadrc.experiments.crane.crane_config`, so that ``dobadrc reproduce --config``
reads the same files as every other command (``dobadrc config show crane`` is one).

The settings are read from the config's tables (``[plant] kind = "crane"`` and its parameters,
the ``y1`` and ``y2`` channels, the disturbances, the solver); the end-effector target is the
rest pose whose flat outputs are the references' final values.  The result is checked by
writing it back: a config that is not the crane experiment (another channel layout, a
reference or a disturbance the experiment does not make) is refused with the first key that
differs, and runs with ``dobadrc run`` instead.
"""

from __future__ import annotations

import math

from ...loop import SolverSettings
from ...plants.crane import CraneParams, flat_output_rows, rest_pose
from ._as_config import crane_config
from ._scenario import ChannelTuning, CraneScenario

__all__ = ["crane_scenario_from_config"]

_SAMPLED = ("sample_time", "discretization", "delay", "observer_input")


def _target(crane: CraneParams, y_final) -> tuple:
    """The end effector ``(X, Y)`` [m] of the rest pose with flat outputs ``y_final``."""
    from scipy.optimize import root

    r1, r3 = flat_output_rows(crane)

    def gap(xy):
        q = rest_pose(crane, float(xy[0]), float(xy[1]))
        return [r1 @ q - y_final[0], r3 @ q - y_final[1]]

    sol = root(gap, [2.5, 2.5], tol=1e-14)
    if not sol.success:
        raise ValueError("the references' final values are no rest pose of the crane")
    return float(sol.x[0]), float(sol.x[1])


def _differ(a, b, path=""):
    """The first key path where ``a`` and ``b`` differ (numbers to 1e-9 relative), or None."""
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                return f"{path}{k}"
            d = _differ(a[k], b[k], f"{path}{k}.")
            if d:
                return d
        return None
    if isinstance(a, list | tuple) and isinstance(b, list | tuple):
        if len(a) != len(b):
            return path.rstrip(".")
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            d = _differ(x, y, f"{path.rstrip('.')}[{i}].")
            if d:
                return d
        return None
    if isinstance(a, float | int) and isinstance(b, float | int) and not isinstance(a, bool):
        return None if math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12) else path.rstrip(".")
    return None if a == b else path.rstrip(".")


def crane_scenario_from_config(data: dict) -> tuple:
    """``(CraneScenario, scheme)`` of a crane config (TOML-shaped dict); ``ValueError`` naming
    the first setting the crane experiment cannot take."""
    plant = data.get("plant", {})
    if plant.get("kind") != "crane":
        raise ValueError('not the crane experiment: [plant] kind must be "crane"')
    chans = {c.get("name"): c for c in data.get("channel", [])}
    if sorted(chans) != ["y1", "y2"] or len(data.get("channel", [])) != 2:
        raise ValueError("the crane experiment has exactly the channels y1 and y2")
    try:
        crane = CraneParams().replace(**plant.get("params", {}))
    except (TypeError, ValueError) as exc:
        raise ValueError(f"plant.params: {exc}") from None
    y1, y2 = chans["y1"], chans["y2"]
    r1, r2 = y1.get("reference", {}), y2.get("reference", {})
    fields = dict(
        crane=crane, nominal=crane, T=float(data.get("t_final", 12.0)),
        y1=ChannelTuning(y1["wn"], y1["zeta"], y1["eps"]),
        y2=ChannelTuning(y2["wn"], y2["zeta"], y2["eps"]),
        eps_on=y1.get("eps_on", "observer"), beta_scale=y1.get("beta_scale", 1.0),
        t0=r1.get("t0", 1.0), tf=r1.get("tf", 6.0),
        target=_target(crane, (r1.get("final", 0.0), r2.get("final", 0.0))),
    )  # fmt: skip
    solver = dict(data.get("solver", {}))
    norm_size = solver.pop("norm_size", None)  # the experiment fills in its own when absent
    fields["solver"] = SolverSettings(**solver)
    if crane_config(CraneScenario(**fields))["solver"].get("norm_size") != norm_size:
        fields["solver"] = SolverSettings(**solver, norm_size=norm_size)
    for key in _SAMPLED:
        if key in y1:
            fields[key] = y1[key]
    limits = [(y2.get(k), y1.get(k)) for k in ("limit", "rate_limit")]  # (E1, E2) order
    for name, (e1, e2) in zip(("voltage_limit", "rate_limit"), limits, strict=True):
        if e1 is not None or e2 is not None:
            fields[name] = (e1, e2)
    scheme = y1.get("scheme", "dob_adrc")
    first = None
    for mode in ("force", "voltage", "none"):  # the one whose disturbances the config has
        sc = CraneScenario(**fields, disturbance=mode)
        first = _differ(crane_config(sc, scheme), {**data, "name": f"crane/{scheme}"})
        if first is None:
            return sc, scheme
    raise ValueError(f"not the crane experiment (it differs at {first}); run it with "
                     "dobadrc run instead")  # fmt: skip
