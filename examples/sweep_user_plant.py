"""A beta and parameter sweep of a user plant (the DC motor of the built-in library).

Grid: the controllers' beta scale in [0.5, 2] (eq 35: the controller's model of the input
gain is off by that factor) times the motor inertia J in {0.008, 0.01, 0.012} kg m^2, for
both schemes, in parallel batches; rows are written to ``sweep.csv`` as they finish.

Run: ``python examples/sweep_user_plant.py [out.csv]``
"""

import sys

import numpy as np

from dobadrc import Channel, RestToRest, Scenario, Step, dc_motor, grid_points, run_sweep

plant = dc_motor()  # J = 0.01, b = 0.1, K = 0.01, R = 1, L = 0.5; beta = K/(J L) = 2
ch = Channel(
    0, 0, 3, scheme="dob_adrc", beta=2.0, tuning=(5.0, 1.0, 0.3),
    reference=RestToRest(0.0, 1.0, t0=0.5, tf=3.0, r=4),
)  # fmt: skip
sc = Scenario(plant, [ch], [Step(input=1, amplitude=1e-3, time=4.0)], t_final=6.0)
points = grid_points(
    ["roeso_adrc", "dob_adrc"], np.linspace(0.5, 2.0, 7), {"J": [0.008, 0.01, 0.012]}, plant
)
rows = run_sweep(sc, points, progress=False, csv_path=sys.argv[1] if len(sys.argv) > 1 else None)
print(f"{'scheme':11s} {'beta_scale':>10s} {'J':>7s} {'ISE_th':>10s} stable")
for r in rows:
    print(
        f"{r['scheme']:11s} {r['beta_scale']:10.3g} {r['J']:7.3g} {r['ISE_th']:10.4g} {r['stable']}"
    )
