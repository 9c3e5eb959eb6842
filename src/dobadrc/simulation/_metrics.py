"""Tracking metrics (paper eq 34 and the usual companions).

``ISE`` is integrated with the loop itself (an extra state, as accurate as the integrator);
the others are trapezoidal integrals over the recorded samples.
"""

from __future__ import annotations

import numpy as np

__all__ = ["tracking_metrics", "trapezoid"]


def trapezoid(y, t):
    """Trapezoidal integral of samples ``y`` over ``t`` along the last axis."""
    y = np.asarray(y, dtype=float)
    t = np.asarray(t, dtype=float)
    return np.sum(0.5 * (y[..., 1:] + y[..., :-1]) * np.diff(t), axis=-1)


def tracking_metrics(t, e, voltage) -> dict:
    """IAE, ITAE, peak ``|e|``, peak ``|E|`` and RMS ``E`` of one channel from samples.

    Parameters
    ----------
    t : numpy.ndarray
        Sample times [s].
    e : numpy.ndarray
        Tracking error samples (output units).
    voltage : numpy.ndarray
        Applied input samples (V, or N / N m without motors).
    """
    e = np.asarray(e, dtype=float)
    v = np.asarray(voltage, dtype=float)
    T = t[-1] - t[0]
    return {
        "IAE": float(trapezoid(np.abs(e), t)),
        "ITAE": float(trapezoid(t * np.abs(e), t)),
        "peak_error": float(np.max(np.abs(e))),
        "peak_input": float(np.max(np.abs(v))),
        "rms_input": float(np.sqrt(trapezoid(v * v, t) / T)) if T > 0 else float("nan"),
    }
