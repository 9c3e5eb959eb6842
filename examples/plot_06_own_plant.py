"""
Your own plant, written as two Python functions
===============================================

Demonstrates :meth:`dobadrc.Plant.from_functions`, :class:`dobadrc.Channel`,
:class:`dobadrc.Scenario` and :func:`dobadrc.simulate` (``dobadrc run CONFIG.toml`` does the
same from a config file whose ``[plant]`` names a Python file).

A motor-driven arm with gravity and Coulomb-like friction (tanh), position output::

    J th'' = u + d - b th' - m g l sin(th) - Fc tanh(th' / 0.01)        y = th

``f`` and ``h`` are plain arithmetic on arrays, so numba compiles them and the fast engine
runs the loop (compiled once, cached on disk).  The controller assumes the order-2 chain
``e'' = beta u + xi`` with ``beta = 1/J``: everything else (gravity, friction, the load
disturbance) is the total disturbance xi that the observers estimate.
DOB+ADRC's ISE is about 30x below ROESO-ADRC's at the same tuning.
"""

import numpy as np

from dobadrc import Channel, Plant, RestToRest, Scenario, StepDisturbance, simulate


def arm_rhs(t, x, u, p):
    J, b, mgl, Fc = p[0], p[1], p[2], p[3]
    friction = Fc * np.tanh(x[1] / 0.01)
    return np.array([x[1], (u[0] + u[1] - b * x[1] - mgl * np.sin(x[0]) - friction) / J])


def arm_out(t, x, u, p):
    return np.array([x[0]])


plant = Plant.from_functions(
    arm_rhs,
    arm_out,
    states=["th", "w"],
    inputs=["torque", "load"],
    outputs=["th"],
    params={"J": 0.05, "b": 0.02, "mgl": 0.8, "Fc": 0.05},
    name="arm",
)
results = {}
for scheme in ("roeso_adrc", "dob_adrc"):
    ch = Channel(
        output=0,
        input=0,
        order=2,
        scheme=scheme,
        beta=1 / 0.05,
        tuning=(6.0, 1.0, 0.2),  # wn [rad/s], zeta, eps (eq 16-17)
        reference=RestToRest(0.0, 1.0, t0=0.5, tf=2.5),
    )
    sc = Scenario(plant, [ch], [StepDisturbance(input=1, amplitude=0.2, time=3.5)], t_final=5.0)
    results[scheme] = simulate(sc)
    r = results[scheme]
    print(f"{scheme:11s} engine={r.engine} stable={r.stable} ISE={r.ISE('th'):.4g}")

# %%
# Output with reference, tracking error and applied input, both schemes.
fig = results["dob_adrc"].plot(label="DOB+ADRC")
results["roeso_adrc"].plot(fig=fig, label="ROESO-ADRC")
