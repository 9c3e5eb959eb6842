"""
A nonlinear discrete-time plant: two tanks in cascade
=====================================================

Demonstrates :meth:`dobadrc.Plant.from_difference`: a plant given by its map over one
sample, ``x_{k+1} = f(t_k, x_k, u_k, p)``, closed by the discrete controllers at its rate
(the paper's future work: nonlinear discrete-time systems).

Two tanks in cascade with square-root outflows (Torricelli), levels ``h1``, ``h2`` [m], pump
flow ``k u`` [m^3/s] into the upper tank and a leak disturbance ``d`` [m^3/s]::

    A1 h1' = k u + d - a1 sqrt(2 g h1)        A2 h2' = a1 sqrt(2 g h1) - a2 sqrt(2 g h2)

discretised at its sample time ``Ts = 0.5 s`` by integrating the flow over the sample with
the input held (20 steps of the classical Runge-Kutta method: the map is the exact one to
far below the loop's errors).  The output ``h2`` has relative degree 2 in ``u``, so the
controllers assume ``e'' = beta u + xi`` with ``beta`` the model's gain at the 0.2 m level;
the pump cannot run backwards (``limit = [0, 20]``).  At 150 s the lower tank starts to
leak.  DOB+ADRC tracks the 10 cm rise and rejects the leak with a 4x lower ISE than
ROESO-ADRC at the same tuning.
"""

import matplotlib.pyplot as plt
import numpy as np

from dobadrc import Channel, Plant, RestToRest, Scenario, StepDisturbance, simulate

TS, SUB, G = 0.5, 20, 9.81


def tank_map(t, x, u, p):
    A1, A2, a1, a2, k = p[0], p[1], p[2], p[3], p[4]
    h = TS / SUB
    x1, x2 = x[0], x[1]
    for _ in range(SUB):  # classical Runge-Kutta over the sample, the input held
        y1, y2, acc1, acc2 = x1, x2, 0.0, 0.0
        for s in range(4):
            q1 = a1 * np.sqrt(2 * G * max(y1, 0.0))
            q2 = a2 * np.sqrt(2 * G * max(y2, 0.0))
            d1 = (k * u[0] + u[1] - q1) / A1
            d2 = (q1 - q2) / A2
            w = 1.0 if s == 0 or s == 3 else 2.0
            acc1 += w * d1
            acc2 += w * d2
            c = 0.5 if s < 2 else 1.0
            y1 = x1 + c * h * d1
            y2 = x2 + c * h * d2
        x1 += h / 6 * acc1
        x2 += h / 6 * acc2
    return np.array([x1, x2])


def level(t, x, u, p):
    return np.array([x[1]])


params = {"A1": 0.02, "A2": 0.02, "a1": 1e-4, "a2": 1e-4, "k": 1e-4}
plant = Plant.from_difference(tank_map, level, sample_time=TS, states=["h1", "h2"],
                              inputs=["pump", "leak"], outputs=["h2"], params=params,
                              x0=[0.2, 0.2], name="two_tanks")  # fmt: skip
# h2'' ~ (a1 sqrt(2 g) / (2 sqrt(h1))) k u / (A1 A2) at h1 = 0.2 m
beta = 1e-4 * np.sqrt(2 * G) / (2 * np.sqrt(0.2)) * 1e-4 / (0.02 * 0.02)
results = {}
for scheme in ("roeso_adrc", "dob_adrc"):
    ch = Channel(output=0, input=0, order=2, scheme=scheme, beta=beta, tuning=(0.1, 1.0, 0.3),
                 reference=RestToRest(0.2, 0.3, t0=0.0, tf=60.0), name="h2",
                 limit=(0.0, 20.0))  # fmt: skip
    sc = Scenario(plant, [ch], [StepDisturbance(1, -2e-4, 150.0)], t_final=300.0)
    results[scheme] = simulate(sc)
    r = results[scheme]
    print(f"{scheme:11s} engine={r.engine} tracked={r.tracked} ISE={r.ISE('h2'):.4g}")

# %%
fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True, constrained_layout=True)
for scheme, r in results.items():
    sig = r.signals()
    ax1.plot(sig["t"], sig["h2"], label=scheme)
    ax2.step(sig["t"], sig["h2.input"], where="post", label=scheme)
ax1.plot(sig["t"], sig["h2.r"], "k--", lw=0.8, label="reference")
ax1.set_ylabel("lower level h2 [m]")
ax2.set_ylabel("pump command u")
ax2.set_xlabel("t [s]")
ax1.legend()
