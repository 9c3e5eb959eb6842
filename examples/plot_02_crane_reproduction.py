"""
The paper's crane: Fig. 4 and the ISE table
===========================================

Demonstrates :func:`dobadrc.experiments.crane.simulate_crane` (``dobadrc reproduce --out DIR``
runs this and more, and writes ``fig4_tracking.png`` and ``summary.json``).

The flexible crane with its DC motors (Table I) moves from the upright rest pose to the rest
pose with the end effector at (2.5, 2.5) m along Bezier references of its two flat outputs
(``y1``: order 2, motor voltage E2; ``y2``: order 4, E1), under the repaired specification's
disturbances added to the generalised forces.  Both schemes at its tuning.  The ISEs printed
below are the crane page's table (``ISE_y1`` 0.0260089 / 0.0031831, ``ISE_y2`` 1.78852 /
0.0413685): DOB+ADRC lowers them by about 8x and 43x.
"""

from dobadrc.experiments.crane import (
    SCHEME_LABELS,
    SCHEMES,
    CraneScenario,
    end_effector_error,
    simulate_crane,
)
from dobadrc.simulation import plot_channels

scenario = CraneScenario()  # the repaired specification: force injection, T = 12 s
runs = {s: simulate_crane(scenario, s) for s in SCHEMES}

print(f"{'scheme':11s} {'ISE_y1':>10s} {'ISE_y2':>10s} {'end effector error':>19s}")
for s, res in runs.items():
    ee = end_effector_error(res, scenario)
    print(f"{SCHEME_LABELS[s]:11s} {res.ISE('y1'):10.6g} {res.ISE('y2'):10.6g} {ee * 1e3:16.2f} mm")

# %%
# Fig. 4: the flat outputs with their references, the tracking errors and the voltages.
fig = plot_channels([runs[s] for s in SCHEMES], [SCHEME_LABELS[s] for s in SCHEMES])
