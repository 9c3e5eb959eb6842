"""
An LTI plant from python-control
================================

Demonstrates :meth:`dobadrc.Plant.from_lti` on a ``control.StateSpace`` and the stability
verdict of :func:`dobadrc.simulate` (``SimulationResult.stable``, ``spectral_abscissa``); a
config file's ``kind = "lti"`` plant takes the matrices directly.

A lightly damped oscillator behind an actuator lag,
``G(s) = 4 / ((s^2 + 0.2 s + 4)(0.02 s + 1))`` (order 3), is controlled as the order-2 chain
``y'' = 4 u + xi`` of the oscillator alone: the 20 ms lag is unmodelled dynamics, which both
schemes tolerate at this tuning.  The result carries the spectral abscissa of the loop
linearised at its equilibrium, and its figure.
"""

import control

from dobadrc import Channel, Plant, RestToRest, Scenario, SineDisturbance, simulate

G = control.tf([4.0], [1.0, 0.2, 4.0]) * control.tf([1.0], [0.02, 1.0])
plant = Plant.from_lti(control.ss(G), name="oscillator")
for scheme in ("roeso_adrc", "dob_adrc"):
    ch = Channel(
        0, 0, 2, scheme=scheme, beta=4.0, tuning=(3.0, 1.0, 0.3),
        reference=RestToRest(0.0, 1.0, t0=0.5, tf=3.0),
    )  # fmt: skip
    res = simulate(Scenario(plant, [ch], [SineDisturbance(0, 0.1, 2.0)], t_final=8.0))
    print(
        f"{scheme:11s} stable={res.stable} spectral abscissa={res.spectral_abscissa:.3f} 1/s "
        f"ISE={res.ISE(0):.4g}"
    )

# %%
# The DOB+ADRC run (the last one): output, error and input.
fig = res.plot(label="DOB+ADRC")
