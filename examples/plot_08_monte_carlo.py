"""
Monte Carlo over the crane's parameters
=======================================

Demonstrates :func:`dobadrc.monte_carlo_points` and :func:`dobadrc.run_sweep` (``dobadrc sweep
--monte-carlo N --spread P --seed S``; with ``--store`` the runs go to a resumable result
store, with ``--dask`` to a cluster).

300 cranes, each of Table I's link parameters (masses, lengths, centres of mass, inertias)
drawn within +-2 % of nominal, the same plants for both schemes (a paired comparison),
the controllers designed for the nominal crane.  Even at +-2 % about a fifth of the loops of
either scheme are unstable (the link geometry enters the flat outputs: see the guide's
known limits; at +-10 % of all 21 parameters only about 40 % of the linearised DOB+ADRC
loops are stable).  Where both schemes are stable, DOB+ADRC's ISE_y2 is lower on every
plant, about 43x at the median, as on the nominal crane.
"""

import matplotlib.pyplot as plt
import numpy as np

from dobadrc import monte_carlo_points, run_sweep
from dobadrc.experiments.crane import SCHEMES, CraneScenario

scenario = CraneScenario().to_scenario()
plant = scenario.plant
names = ["m1", "m2", "L1", "lc1", "lc2", "I1", "I2"]
nominal = dict(zip(plant.param_names, plant.params, strict=True))
points = monte_carlo_points(SCHEMES, [1.0], 300, seed=7, spread=0.02, names=names, nominal=nominal)
rows = run_sweep(scenario, points, progress=False)

ise = {s: np.array([r["ISE_y2"] if r["stable"] else np.nan for r in rows if r["scheme"] == s])
       for s in SCHEMES}  # fmt: skip
for s in SCHEMES:
    ok = np.isfinite(ise[s])
    print(f"{s:11s} stable {ok.sum()}/{ok.size}, median ISE_y2 {np.nanmedian(ise[s]):.4g}")
both = np.isfinite(ise["roeso_adrc"]) & np.isfinite(ise["dob_adrc"])
ratio = ise["roeso_adrc"][both] / ise["dob_adrc"][both]
print(f"DOB+ADRC lower on {np.mean(ratio > 1):.1%} of the plants both keep stable")

fig, ax = plt.subplots(figsize=(7, 4))
bins = np.geomspace(np.nanmin(ise["dob_adrc"]) / 2, np.nanmax(ise["roeso_adrc"]) * 2, 40)
for s, label in zip(SCHEMES, ("ROESO-ADRC", "DOB+ADRC"), strict=True):
    ax.hist(ise[s][np.isfinite(ise[s])], bins=bins, alpha=0.6, label=label)
ax.set_xscale("log")
ax.set_xlabel("ISE_y2")
ax.set_ylabel("plants")
ax.set_title("300 cranes, link parameters +-2 %")
ax.legend()
