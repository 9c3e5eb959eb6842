"""
Fig. 5: the beta robustness sweep
=================================

Demonstrates :func:`dobadrc.run_sweep` with :func:`dobadrc.grid_points` on the crane
(``dobadrc reproduce`` runs the same 42 runs; ``dobadrc sweep --beta-scales 0.5:1.5:21``
too).

The controllers are designed with ``s * beta`` (both channels, everywhere beta appears:
feedforward, observers, control laws, DO; eq 35) while the crane keeps its own gains, for
21 scales ``s`` in [0.5, 1.5] and both schemes.  As in the paper's Fig. 5 (with the repaired
specification's force injection), every run is stable, ``ISE_y1`` is smallest at an interior scale
(1.05 for ROESO-ADRC, 0.95 for DOB+ADRC) and ``ISE_y2`` grows with beta.
"""

import numpy as np

from dobadrc import grid_points
from dobadrc.experiments.crane import SCHEMES, CraneScenario, crane_sweep, plot_robustness

scales = np.linspace(0.5, 1.5, 21)
rows = crane_sweep(CraneScenario(), grid_points(SCHEMES, scales), progress=False)
for scheme in SCHEMES:
    mine = [r for r in rows if r["scheme"] == scheme]
    best = min(mine, key=lambda r: r["ISE_y1"])
    print(
        f"{scheme:11s} stable {sum(r['stable'] for r in mine)}/{len(mine)}, "
        f"ISE_y1 smallest at s = {best['beta_scale']:.2f} ({best['ISE_y1']:.4g})"
    )

fig = plot_robustness(rows)
