"""The crane experiment as a generic configuration (the TOML of ``dobadrc run``).

:func:`crane_config` writes a :class:`~dobadrc.experiments.crane.CraneScenario` as the
config dict :func:`dobadrc.config.scenario_from_config` reads: the built-in
``crane`` plant, the two flat-output channels with their betas (eq 25, 28) and Bezier
references, SPEC's disturbances and the experiment's solver settings.  Simulated, it is the
same run as :func:`~dobadrc.experiments.crane.simulate_crane` (tested to the last bit), so a
tuning found on the crane (``dobadrc app``, ``dobadrc tune``) is a file every command takes.
"""

from __future__ import annotations

from ...plants.crane import CraneParams
from ._scenario import CraneScenario

__all__ = ["crane_config"]


def crane_config(scenario: CraneScenario | None = None, scheme: str = "dob_adrc") -> dict:
    """The generic config of ``scenario`` (default: SPEC's) with both channels on ``scheme``.

    Only what the generic config can say is supported: the DC-motor crane (``with_motors``,
    no inductance), the Table I nominal model equal to the simulated one, SPEC's or no
    disturbance; anything else raises :class:`ValueError` naming the setting.
    """
    sc = scenario or CraneScenario()
    if sc.motor_model != 1:
        raise ValueError("crane_config: only the DC-motor crane without inductance")
    if sc.nominal != sc.crane:
        raise ValueError("crane_config: the nominal model must be the simulated crane")
    if sc.disturbance != "none" and sc.waveform != "spec":
        raise ValueError(f"crane_config: waveform {sc.waveform!r} has no config form")
    gen = sc.to_scenario(scheme)  # the one mapping of the experiment onto the engine
    dist = [{"input": d.input, "kind": "spec", "amplitude": d.amplitude, "step": d.step,
             "step_time": d.step_time} for d in gen.disturbances]  # fmt: skip
    default = CraneParams().as_dict()
    changed = {k: v for k, v in sc.crane.as_dict().items() if v != default[k]}
    plant = {"kind": "crane"} | ({"params": changed} if changed else {})
    s = gen.solver
    solver = {"method": s.method, "rtol": s.rtol, "atol": s.atol, "output_dt": s.output_dt,
              "max_steps": s.max_steps}  # fmt: skip
    if s.norm_size is not None:  # Dormand-Prince's first-release norm (22 states)
        solver["norm_size"] = s.norm_size
    return {"name": gen.name, "t_final": gen.t_final, "plant": plant,
            "channel": [_channel(ch) for ch in gen.channels], "disturbance": dist,
            "solver": solver}  # fmt: skip


def _channel(ch) -> dict:
    """One engine channel as its ``[[channel]]`` table."""
    wn, zeta, eps = ch.tuning
    ref = ch.reference
    d = {"name": ch.name, "output": ch.output, "input": ch.input, "order": ch.order,
         "beta": float(ch.beta), "wn": wn, "zeta": zeta, "eps": eps, "scheme": ch.scheme,
         "eps_on": ch.eps_on, "beta_scale": ch.beta_scale,
         "reference": {"kind": "bezier", "initial": ref.initial, "final": ref.final,
                       "t0": ref.t0, "tf": ref.tf, "r": ref.r}}  # fmt: skip
    if ch.sample_time is not None:
        d |= {"sample_time": ch.sample_time, "discretization": ch.discretization,
              "delay": ch.delay, "observer_input": ch.observer_input}  # fmt: skip
    for key in ("limit", "rate_limit"):
        if getattr(ch, key) is not None:
            d[key] = getattr(ch, key)
    return d
