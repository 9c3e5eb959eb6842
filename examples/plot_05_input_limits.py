"""
Input limits and anti-windup: what the observers read
=====================================================

Demonstrates a sampled :class:`dobadrc.Channel` with ``limit`` and ``observer_input``
(``dobadrc reproduce --voltage-limit 640,8 [--observer-input command]`` does the same on the
crane; a config file's ``limit`` and ``observer_input`` keys too).

A pendulum (:func:`dobadrc.pendulum`, ``beta = 1/(m l^2) = 4``) swings up to 90 degrees in 0.5 s
under DOB+ADRC sampled at 5 ms, with the actuator limited to +-6 N m (the holding torque
is 4.9 N m), and a 0.8 N m load step at 3 s.  With the observers reading the *applied*
(limited) input the disturbance estimate absorbs the saturation: no anti-windup is needed
and the pendulum arrives late but on target (ISE 0.10 against 4e-4 unlimited).  Fed the
unlimited *command* instead, the observers wind up: their estimate of the disturbance runs
away while the actuator is saturated, and the pendulum loses its trajectory (ISE about 1e3).
"""

import matplotlib.pyplot as plt
import numpy as np

from dobadrc import Channel, RestToRest, Scenario, StepDisturbance, pendulum, simulate

plant = pendulum()  # m = 1 kg, l = 0.5 m, b = 0.1 N m s/rad
cases = {
    "no limit": {},
    "limit, observers read the applied input": {"limit": 6.0},
    "limit, observers read the command": {"limit": 6.0, "observer_input": "command"},
}
fig, (ax_y, ax_u) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
for label, options in cases.items():
    ch = Channel(
        output=0, input=0, order=2, scheme="dob_adrc", beta=4.0, tuning=(6.0, 1.0, 0.25),
        reference=RestToRest(0.0, np.pi / 2, t0=0.5, tf=1.0), sample_time=0.005, **options,
    )  # fmt: skip
    res = simulate(
        Scenario(plant, [ch], [StepDisturbance(input=1, amplitude=0.8, time=3.0)], t_final=5.0)
    )
    sig = res.signals()
    print(f"{label:40s} stable={res.stable} completed={res.completed} ISE={res.ISE(0):.4g}")
    ax_y.plot(sig["t"], np.degrees(sig["th.y"]), label=label)
    ax_u.plot(sig["t"], sig["th.input"], label=label)
ax_y.plot(sig["t"], np.degrees(sig["th.r"]), "k--", lw=0.8, label="reference")
ax_y.set_ylabel("angle [deg]")
ax_y.set_ylim(-30, 150)
ax_u.set_ylabel("applied torque [N m]")
ax_u.set_xlabel("t [s]")
ax_y.legend(fontsize=8)
fig.tight_layout()
