"""Pins of the pre-redesign engine (commit abb18ef): every crane number of today."""

import json
import sys

import numpy as np
from dobadrc.experiments.sampled_study import instability_onset

from dobadrc.simulation import Scenario, grid_points, run_sweep, simulate
from dobadrc.simulation.sweep import monte_carlo_points

SCHEMES = ("roeso_adrc", "dob_adrc")


def rec(r):
    return {
        "ISE_y1": r.ISE_y1,
        "ISE_y2": r.ISE_y2,
        "spectral_abscissa": r.spectral_abscissa,
        "stable": r.stable,
        "status": r.status,
        "t_end": r.t_end,
        "end_effector_error_m": r.end_effector_error,
        "n_rhs": int(r.n_rhs),
    }


cases = {
    "voltage": {},
    "force": {"disturbance": "force"},
    "none": {"disturbance": "none"},
    "eps_controller": {"eps_on": "controller"},
    "no_motors": {"with_motors": False},
    "inductance": {"motor_inductance": True},
    "sine": {"waveform": "sine", "sine_amplitude": (2.0, 0.3), "sine_omega": 3.0},
    "beta_0.7": {"beta_scale": 0.7},
    "sampled_tustin_1ms": {"sample_time": 1e-3},
    "sampled_zoh_0.5ms": {"sample_time": 5e-4, "discretization": "zoh"},
    "sampled_euler_2ms": {"sample_time": 2e-3, "discretization": "euler"},
    "sampled_direct_5ms": {"sample_time": 5e-3, "discretization": "direct"},
    "sampled_limits": {"sample_time": 1e-3, "voltage_limit": (640.0, 8.0)},
    "sampled_limits_rate": {
        "sample_time": 1e-3,
        "voltage_limit": (640.0, 8.0),
        "rate_limit": (2000.0, 200.0),
    },
    "sampled_limits_command": {
        "sample_time": 1e-3,
        "voltage_limit": (640.0, 8.0),
        "observer_input": "command",
    },
    "sampled_delay_0.5ms": {"sample_time": 5e-4, "delay": True},
    "sampled_delay_5ms": {"sample_time": 5e-3, "delay": True},
    "sampled_force_1ms": {"sample_time": 1e-3, "disturbance": "force"},
}
out = {
    "source": "pre-redesign engine, commit abb18ef (simulation/kernel.py), rtol = atol = 1e-8",
    "runs": {},
}
for name, kw in cases.items():
    for s in SCHEMES:
        out["runs"][f"{name}/{s}"] = {
            "scenario": {k: list(v) if isinstance(v, tuple) else v for k, v in kw.items()},
            "scheme": s,
            **rec(simulate(Scenario(**kw), s, record=False)),
        }
# crane parameter changes (plant only)
for pname, val in (("L1", 2.2), ("m2", 60.0), ("k", 700.0)):
    sc = Scenario()
    for s in SCHEMES:
        r = simulate(sc, s, record=False, crane=sc.crane.replace(**{pname: val}))
        out["runs"][f"crane_{pname}={val}/{s}"] = {
            "scenario": {},
            "crane": {pname: val},
            "scheme": s,
            **rec(r),
        }
# sweeps
for mode in ("voltage", "force"):
    rows = run_sweep(
        Scenario(disturbance=mode), grid_points(SCHEMES, np.linspace(0.5, 1.5, 21)), progress=False
    )
    out[f"sweep_{mode}"] = [
        {
            k: r[k]
            for k in (
                "scheme",
                "beta_scale",
                "ISE_y1",
                "ISE_y2",
                "stable",
                "spectral_abscissa",
                "status",
            )
        }
        for r in rows
    ]
pts = monte_carlo_points(SCHEMES, [1.0], 8, 3, 0.1)
rows = run_sweep(Scenario(), pts, progress=False)
out["monte_carlo_seed3_n8"] = [
    {
        **{
            k: r[k]
            for k in (
                "scheme",
                "beta_scale",
                "sample",
                "ISE_y1",
                "ISE_y2",
                "stable",
                "spectral_abscissa",
                "status",
            )
        },
        "crane": p.crane,
    }
    for p, r in zip(pts, rows)
]
out["instability_onset"] = {
    m: {s: instability_onset(Scenario(), s, m) for s in SCHEMES}
    for m in ("zoh", "tustin", "euler", "direct")
}
json.dump(out, open(sys.argv[1], "w"), indent=1)
print("done", len(out["runs"]))


def spec_xi(t):
    w = np.exp(-(np.sin(0.2 * t) ** 2)) * np.sin(4 * t) * np.cos(t)
    st = (t >= 5.0).astype(float)
    return np.vstack([10 * w + 5 * st, w + 0.5 * st])


for s in SCHEMES:
    r = simulate(
        Scenario(waveform="function", disturbance_function=spec_xi, table_dt=2e-4), s, record=False
    )
    out["runs"][f"function_table/{s}"] = {
        "scenario": {"waveform": "function", "table_dt": 2e-4},
        "scheme": s,
        **rec(r),
    }
from dobadrc.experiments.sampled_study import sampled_study

st = sampled_study(Scenario())
out["sampled_study"] = st
json.dump(out, open(sys.argv[1], "w"), indent=1)
print("done2")
