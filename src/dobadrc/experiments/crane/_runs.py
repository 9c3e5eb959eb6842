"""Runs of the crane experiment through the generic engine, and their paper-style records
(ISE per flat output, end-effector error, target reached)."""

from __future__ import annotations

import numpy as np

from ..._vocabulary import PAPER_SCHEMES
from ...plants.crane import end_effector
from ...simulation import simulate
from ._scenario import CraneScenario

__all__ = ["SCHEME_LABELS", "SCHEMES", "crane_record", "end_effector_error", "simulate_crane"]

SCHEMES = PAPER_SCHEMES
SCHEME_LABELS = {"roeso_adrc": "ROESO-ADRC", "dob_adrc": "DOB+ADRC"}


def simulate_crane(
    scenario: CraneScenario | None = None,
    scheme: str = "dob_adrc",
    engine: str = "fast",
    *,
    record: bool = True,
    rtol=None,
    atol=None,
    crane=None,
):
    """One run of the crane experiment (``crane`` overrides the simulated parameters)."""
    sc = scenario or CraneScenario()
    return simulate(sc.to_scenario(scheme, crane), engine, record, rtol=rtol, atol=atol)


def end_effector_error(res, scenario: CraneScenario) -> float:
    """Distance of the end effector from the target at the end of the run [m]."""
    p = res.setup.run.p
    X, Y = end_effector(p, res.final_state[:3])
    return float(np.hypot(X - scenario.target[0], Y - scenario.target[1]))


def crane_record(res, scenario: CraneScenario) -> dict:
    """The run as the paper's tables report it (the ``summary.json`` entry)."""
    ee = end_effector_error(res, scenario)
    d = {
        "ISE_y1": res.ISE("y1"),
        "ISE_y2": res.ISE("y2"),
        "stable": res.stable,
        "reached_target": res.completed and ee < 0.01,
        "status": res.status,
        "t_end": res.t_end,
        "end_effector_error_m": ee,
        "spectral_abscissa": res.spectral_abscissa,
        "beta_scale": res.scenario.channels[0].beta_scale,
        "engine": res.engine,
        "n_rhs": res.n_rhs,
    }
    if res.states is not None:
        for name, m in res.metrics().items():
            for k, v in m.items():
                if k != "ISE":
                    d[f"{k}_{name}"] = v
    sc = scenario
    if sc.sample_time is not None:
        d.update(
            sample_time=sc.sample_time,
            discretization=sc.discretization,
            voltage_limit=list(sc.voltage_limit) if sc.voltage_limit else None,
            rate_limit=list(sc.rate_limit) if sc.rate_limit else None,
            delay=sc.delay,
            observer_input=sc.observer_input,
        )
    return d
