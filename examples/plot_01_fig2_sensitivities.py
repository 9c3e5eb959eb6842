"""
Fig. 2: the sensitivity functions of ROESO-ADRC and DOB+ADRC
============================================================

Demonstrates :func:`dobadrc.analysis.fig2` (``dobadrc bode`` writes the same functions as CSV)
and :func:`dobadrc.analysis.disturbance_sensitivities`.

The paper's Fig. 2 for ``n = 4``, ``wn = 1``, ``zeta = 1`` and ``eps`` in (0.1, 0.2, 0.5):
the disturbance estimate ``L`` (eq 12), the DOB+ADRC's inner estimate ``L (1 - L)`` (eq 14),
the residuals ``1 - L`` and ``(1 - L)^2`` (eq 15) and the tracking-error sensitivity
``e/xi`` of both schemes.  DOB+ADRC squares the residual: at low frequency its ``e/xi`` falls
with twice the slope, which is its better disturbance rejection.
"""

import numpy as np

from dobadrc import tuning_from_paper
from dobadrc.analysis import disturbance_sensitivities, fig2, frequency_grid

fig = fig2(eps_values=(0.1, 0.2, 0.5), n=4, wn=1.0, zeta=1.0)

# %%
# The same functions as numbers: at 0.1 rad/s the DOB+ADRC's e/xi is far below ROESO-ADRC's.
t = tuning_from_paper(4, wn=1.0, zeta=1.0, eps=0.2)
fr = disturbance_sensitivities(4, t, frequency_grid(1e-2, 1e3, 400))
k = int(np.argmin(abs(fr.omega - 0.1)))
for label in fr.names:
    print(f"{label:>19s} at {fr.omega[k]:.3f} rad/s: {fr.magnitude_db(label)[k]:8.2f} dB")
