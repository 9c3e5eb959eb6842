"""
Margins, beta intervals, robust sets and the tuner
==================================================

Demonstrates :func:`dobadrc.analysis.loop_margins` and :func:`dobadrc.analysis.beta_interval`
(``dobadrc robust --scheme S --order N ... --margins --beta-interval``),
:func:`dobadrc.studies.robust_set` (``dobadrc robust --config F --spread P
--samples N --region X,Y``) and :func:`dobadrc.studies.tune` (``dobadrc tune``).

A pendulum (``beta = 4``) under DOB+ADRC sampled at 20 ms (Tustin).  First the loop broken at
the plant input on the nominal chain: gain margins (these loops are conditionally stable),
phase, delay and disk margins, and the exact interval of the controllers' beta scale.  Then
the real, nonlinear pendulum linearised at its operating point over a box of +-90 % in its
mass and length: which plants the design keeps stable.  Finally the tuner searches
``(wn, zeta, eps)`` for the lowest nominal ISE that keeps 80 % of that box stable.
"""

import matplotlib.pyplot as plt

from dobadrc import DOBADRC, Channel, ConstantReference, Scenario, pendulum, tuning_from_paper
from dobadrc.analysis import beta_interval, loop_gain, loop_margins
from dobadrc.design import discretize_controller
from dobadrc.studies import TuneSettings, robust_set, tune

c = DOBADRC(2, beta=4.0, tuning=tuning_from_paper(2, 4.0, 1.0, eps=0.25))
dc = discretize_controller(c, 0.02, "tustin")
m = loop_margins(loop_gain(c, dc))
print(f"gain margins {m.gain_margin_lower:.3g} .. {m.gain_margin_upper:.3g}, "
      f"phase margin {m.phase_margin_deg:.1f} deg at {m.crossover_rad_s:.2f} rad/s, "
      f"delay margin {m.delay_margin_s * 1e3:.0f} ms, disk margin {m.disk_margin:.3f}")  # fmt: skip
iv = beta_interval(c, dc)
print(f"beta scale interval ({iv['beta_scale_min']:.3g}, {iv['beta_scale_max']:.3g})")

# %%
# The stable region of the pendulum's mass and length (linearised at the operating point).
ch = Channel(0, 0, 2, scheme="dob_adrc", beta=4.0, tuning=(4.0, 1.0, 0.25),
             reference=ConstantReference(0.2), sample_time=0.02)  # fmt: skip
scenario = Scenario(pendulum(), [ch], t_final=2.0)
rs = robust_set(scenario, spread=0.9, names=["m", "l"], samples=256)
w = rs.worst()
print(f"stable on {rs.stable_fraction:.1%} of the box; worst: m = {w['m']:.3g} kg, "
      f"l = {w['l']:.3g} m")  # fmt: skip
fig = rs.plot("m", "l").figure

# %%
# The tuner: differential evolution over (wn, zeta, eps), the stable fraction re-measured on
# fresh plants.  A small search, for the gallery; ``dobadrc tune`` takes the same settings.
result = tune(scenario, TuneSettings(spread=0.9, samples=32, final_samples=256, min_stable=0.8,
                                     params=("m", "l"), maxiter=2, popsize=3))  # fmt: skip
((wn, zeta, eps),) = result.tunings
print(f"tuned wn = {wn:.3g}, zeta = {zeta:.3g}, eps = {eps:.3g}: stable on "
      f"{result.stable_fraction:.1%} (start {result.stable_fraction_start:.1%}), ISE "
      f"{result.ise['th']:.4g}")  # fmt: skip
fig2 = plt.figure()
result.plot(fig2.add_subplot())
