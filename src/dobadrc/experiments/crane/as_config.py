"""The crane experiment as a generic configuration (the TOML of ``dobadrc run``).

:func:`crane_config` writes a :class:`~dobadrc.experiments.crane.CraneScenario` as the
config dict :func:`dobadrc.simulation.config.scenario_from_config` reads: the built-in
``crane`` plant, the two flat-output channels with their betas (eq 25, 28) and Bezier
references, SPEC's disturbances and the experiment's solver settings.  Simulated, it is the
same run as :func:`~dobadrc.experiments.crane.simulate_crane` (tested to the last bit), so a
tuning found on the crane (``dobadrc app``, ``dobadrc tune``) is a file every command takes.
"""

from __future__ import annotations

from dataclasses import astuple

from .scenario import CraneScenario, nominal_model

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
    gains, y_f = nominal_model(sc.nominal, sc.target)
    common = {"scheme": scheme, "eps_on": sc.eps_on, "beta_scale": sc.beta_scale}
    if sc.sample_time is not None:
        common |= {"sample_time": sc.sample_time, "discretization": sc.discretization,
                   "delay": sc.delay, "observer_input": sc.observer_input}  # fmt: skip
    vl = sc.voltage_limit or (None, None)
    rl = sc.rate_limit or (None, None)
    channels = []
    # y1 (n = 2) drives E2 (input 1), y2 (n = 4) drives E1 (input 0); limits are (E1, E2)
    for name, out, inp, n, beta, tun, k in (
        ("y1", 0, 1, 2, gains["beta11_star"], sc.y1, 1),
        ("y2", 1, 0, 4, gains["beta22_star"], sc.y2, 0),
    ):
        wn, zeta, eps = astuple(tun)
        ch = {"name": name, "output": out, "input": inp, "order": n, "beta": float(beta),
              "wn": wn, "zeta": zeta, "eps": eps, **common,
              "reference": {"kind": "bezier", "initial": 0.0, "final": float(y_f[out]),
                            "t0": sc.t0, "tf": sc.tf, "r": 4}}  # fmt: skip
        if vl[k] is not None:
            ch["limit"] = vl[k]
        if rl[k] is not None:
            ch["rate_limit"] = rl[k]
        channels.append(ch)
    # SPEC: xi_ex1 = 10 w + 5 [t >= 5] on F_ext (input 2) or E2, xi_ex2 = w + 0.5 [t >= 5]
    # on tau_ext (input 3) or E1
    d1, d2 = (2, 3) if sc.disturbance == "force" else (1, 0)
    dist = [] if sc.disturbance == "none" else [
        {"input": d1, "kind": "spec", "amplitude": 10.0, "step": 5.0, "step_time": 5.0},
        {"input": d2, "kind": "spec", "amplitude": 1.0, "step": 0.5, "step_time": 5.0},
    ]  # fmt: skip
    changed = {k: v for k, v in sc.crane.as_dict().items()
               if v != type(sc.crane)().as_dict()[k]}  # fmt: skip
    plant = {"kind": "crane"} | ({"params": changed} if changed else {})
    s = sc.solver
    solver = {"rtol": s.rtol, "atol": s.atol, "output_dt": s.output_dt,
              "max_steps": s.max_steps, "norm_size": s.norm_size or 22}  # fmt: skip
    return {"name": f"crane/{scheme}", "t_final": sc.T, "plant": plant, "channel": channels,
            "disturbance": dist, "solver": solver}  # fmt: skip
