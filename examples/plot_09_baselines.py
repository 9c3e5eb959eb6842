"""
Baselines: LESO-ADRC and PID next to ROESO-ADRC and DOB+ADRC
============================================================

Demonstrates :func:`dobadrc.design_from_paper` and the ``scheme`` of a
:class:`dobadrc.Channel` (``dobadrc compare --out DIR`` runs this study on the crane and every
built-in plant, continuous and sampled, with and without limits).

Matching rule: every scheme is built from the same ``(wn, zeta, eps)``, so all share the
controller poles ``q(s; wn)`` and the observer bandwidth ``wn/eps``; the PID places
ROESO-ADRC's closed-loop poles (for n = 2 eq 10 is a filtered PID).  On the pendulum with a
load step: the full-order LESO-ADRC tracks worst (its extra observer pole at the same
bandwidth makes its disturbance estimate slower), DOB+ADRC best (20x below ROESO-ADRC), the
PID equals ROESO-ADRC in continuous time (it is the same controller), and DOB+ADRC has the
narrowest beta interval (:func:`dobadrc.analysis.beta_interval`, exact on the nominal chain).
"""

import matplotlib.pyplot as plt

from dobadrc import (
    Channel,
    RestToRest,
    Scenario,
    StepDisturbance,
    design_from_paper,
    pendulum,
    simulate,
)
from dobadrc.analysis import beta_interval

plant = pendulum()
beta, tuning = 4.0, (5.0, 1.0, 0.25)
labels = {"roeso_adrc": "ROESO-ADRC", "dob_adrc": "DOB+ADRC", "leso_adrc": "LESO-ADRC",
          "pid": "PID"}  # fmt: skip
fig, ax = plt.subplots(figsize=(8, 4))
for scheme, label in labels.items():
    ch = Channel(0, 0, 2, scheme=scheme, beta=beta, tuning=tuning,
                 reference=RestToRest(0.0, 1.0, t0=0.5, tf=2.0))  # fmt: skip
    res = simulate(
        Scenario(plant, [ch], [StepDisturbance(input=1, amplitude=0.5, time=3.0)], t_final=5.0)
    )
    wn, zeta, eps = tuning
    iv = beta_interval(design_from_paper(scheme, 2, beta, wn=wn, zeta=zeta, eps=eps))
    hi = iv["beta_scale_max"]
    print(
        f"{label:10s} ISE = {res.ISE(0):.4g}   beta interval ({iv['beta_scale_min'] or 0:.3g}, "
        f"{'inf' if hi is None else f'{hi:.3g}'})"
    )
    sig = res.signals()
    ax.plot(sig["t"], sig["th.e"], label=label)
ax.set_xlabel("t [s]")
ax.set_ylabel("tracking error [rad]")
ax.set_title("pendulum, matched bandwidth, 0.5 N m load step at 3 s")
ax.set_ylim(-0.02, 0.02)
ax.legend()
