"""
A beta and parameter sweep into a resumable result store
========================================================

Demonstrates :func:`dobadrc.grid_points`, :func:`dobadrc.run_sweep` with a
:class:`dobadrc.store.ResultStore`, and :func:`dobadrc.results.load` (``dobadrc sweep --config F
--beta-scales 0.5:2:7 --param J=0.008:0.012:3 --store S.sqlite`` and ``dobadrc results
S.sqlite --summary``).  The plant is the DC motor of the built-in library (order 3).

Grid: the controllers' beta scale in [0.5, 2] (eq 35: the controller's model of the input
gain is off by that factor) times the motor inertia J in {0.008, 0.01, 0.012} kg m^2, for
both schemes, in parallel batches.  Every finished chunk is committed to the store; running
the same sweep again computes nothing (the runs are found by their keys), which is how a
killed sweep resumes.  DOB+ADRC has the lower median ISE but the narrower range of stable
beta scales (it loses stability first as the controllers overestimate beta).
"""

import os
import tempfile

import matplotlib.pyplot as plt
import numpy as np

from dobadrc import Channel, RestToRest, Scenario, StepDisturbance, dc_motor, grid_points, run_sweep
from dobadrc.results import load
from dobadrc.store import open_store

plant = dc_motor()  # J = 0.01, b = 0.1, K = 0.01, R = 1, L = 0.5; beta = K/(J L) = 2
ch = Channel(
    0, 0, 3, scheme="dob_adrc", beta=2.0, tuning=(5.0, 1.0, 0.3),
    reference=RestToRest(0.0, 1.0, t0=0.5, tf=3.0, r=4),
)  # fmt: skip
sc = Scenario(plant, [ch], [StepDisturbance(input=1, amplitude=1e-3, time=4.0)], t_final=6.0)
points = grid_points(
    ["roeso_adrc", "dob_adrc"], np.linspace(0.5, 2.0, 7), {"J": [0.008, 0.01, 0.012]}, plant=plant
)
path = os.path.join(tempfile.mkdtemp(), "study.sqlite")
for attempt in ("first", "second"):
    with open_store(path, {"example": "dc motor"}) as store:
        rows = run_sweep(sc, points, progress=False, store=store)
        print(f"{attempt} run: {store.computed} computed, {store.skipped} found in the store")

df = load(path)
print(df.groupby("scheme")[["ISE_th", "stable"]].agg({"ISE_th": "median", "stable": "mean"}))

fig, ax = plt.subplots(figsize=(7, 4))
for (scheme, J), g in df.groupby(["scheme", "J"]):
    g = g.sort_values("beta_scale")
    ax.semilogy(g["beta_scale"], g["ISE_th"], "o-" if scheme == "dob_adrc" else "s--",
                label=f"{scheme}, J = {J:g}")  # fmt: skip
ax.set_xlabel("beta scale s")
ax.set_ylabel("ISE")
ax.legend(fontsize=7)
