"""Response specifications of one channel from its recorded samples: the numbers a datasheet
or a design review asks for.

The move the loop is asked to make is ``delta = r(T) - y(0)`` (a set-point step from rest, or
a rest-to-rest reference); where it is zero (pure disturbance rejection) overshoot, rise and
settling times are undefined (``None``).  Definitions follow python-control's
``control.step_info`` (R. M. Murray et al., python-control 0.10, ``timeresp.step_info``) on the
normalised response ``(y - y(0)) / delta``, sample by sample as it does:

* ``overshoot``: ``max(0, max_t (y - r(T)) sign(delta)) / |delta|``, a fraction (step_info
  reports per cent);
* ``rise_time_s``: from the first sample at 10 % of the move to the first at 90 %;
* ``settling_time_s``: from the time the reference reaches its final value (0 for a set
  point) to the first sample after which ``|y - r(T)|`` stays below 2 % of ``|delta|``
  (step_info measures from 0, where its step is); 0 if the output is inside the band by
  then, ``None`` if it never settles;
* ``steady_state_error``: ``y(T) - r(T)`` (output units);
* ``peak_input``: ``max |u|`` of the channel's applied input over the recorded samples (input
  units);
* ``input_total_variation``: the sum of ``|u(t_k+1) - u(t_k)|`` of the channel's applied
  input over the recorded samples (input units; finer recording can only raise it).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["RISE_LIMITS", "SETTLING_BAND", "SPEC_NAMES", "response_specs"]

#: rise-time limits (fractions of the move), as ``control.step_info``'s default
RISE_LIMITS = (0.1, 0.9)
#: settling band (fraction of the move), as ``control.step_info``'s default
SETTLING_BAND = 0.02
#: the specifications of :func:`response_specs`, in the order sweep rows carry them (as
#: ``<spec>_<channel>`` columns)
SPEC_NAMES = (
    "overshoot",
    "rise_time_s",
    "settling_time_s",
    "steady_state_error",
    "peak_input",
    "input_total_variation",
)


def _first(mask, t):
    idx = np.flatnonzero(mask)
    return float(t[idx[0]]) if idx.size else None


def response_specs(t, y, r, *, u) -> dict:
    """``overshoot``, ``rise_time_s``, ``settling_time_s``, ``steady_state_error``,
    ``peak_input`` and ``input_total_variation`` of one channel (see the module docstring
    for the definitions).

    Parameters
    ----------
    t : numpy.ndarray
        Sample times [s], increasing.
    y, r : numpy.ndarray
        Output and reference samples (output units).
    u : numpy.ndarray
        The channel's applied input samples (input units).

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0.0, 10.0, 1001)
    >>> y = 1.0 - np.exp(-t)
    >>> s = response_specs(t, y, np.ones_like(t), u=np.exp(-t))
    >>> round(s["rise_time_s"], 2), round(s["settling_time_s"], 2), s["overshoot"]
    (2.2, 3.92, 0.0)
    """
    t, y, r, u = (np.asarray(a, dtype=float) for a in (t, y, r, u))
    out = {
        "overshoot": None,
        "rise_time_s": None,
        "settling_time_s": None,
        "steady_state_error": float(y[-1] - r[-1]),
        "peak_input": float(np.max(np.abs(u))),
        "input_total_variation": float(np.sum(np.abs(np.diff(u)))),
    }
    r_end, y0 = r[-1], y[0]
    delta = r_end - y0
    scale = max(abs(r_end), abs(y0), np.max(np.abs(r)), 1e-300)
    if not (math.isfinite(delta) and abs(delta) > 1e-9 * scale) or not np.all(np.isfinite(y)):
        return out
    z = (y - y0) / delta  # the normalised response: 0 -> 1
    out["overshoot"] = float(max(0.0, np.max(z) - 1.0))
    lo, hi = _first(z >= RISE_LIMITS[0], t), _first(z >= RISE_LIMITS[1], t)
    if lo is not None and hi is not None:
        out["rise_time_s"] = hi - lo
    moving = np.flatnonzero(np.abs(r - r_end) > 1e-12 * scale)
    t_ref_end = float(t[moving[-1] + 1]) if moving.size else float(t[0])
    outside = np.flatnonzero(np.abs(z - 1.0) >= SETTLING_BAND)
    settled = 0 if outside.size == 0 else outside[-1] + 1
    if settled < t.size:
        out["settling_time_s"] = max(0.0, float(t[settled]) - t_ref_end)
    return out
