"""The ``tracked`` verdict: did the run do its job, whatever its linearisation says?

``stable`` is a small-signal verdict: the loop linearised at the run's final state
(:mod:`~dobadrc.loop._stability`).  It says nothing of a plant that cannot hold its
reference (a quadrotor whose weight exceeds its thrust limit falls; the linearisation at
wherever it fell may still be stable) or of a limit cycle.  ``tracked`` is the large-signal
verdict: the run completed, and every channel's output stayed within its band of the
reference::

    |e(t)| = |y(t) - r(t)| <= band    at every output sample with t >= (1 - WINDOW) T

over the last :data:`WINDOW` (10 %) of the run ``[0, T]``, sampled at ``solver.output_dt``.
The band is the channel's ``tracking_band`` [output units], by default :data:`BAND` (2 %,
the band of a settling time) of the distance between the initial output and the final
reference, ``|r(T) - y(0)|``, or :data:`BAND_ABS` (0.02 output units) where they coincide.
"""

from __future__ import annotations

import numpy as np

__all__ = ["BAND", "BAND_ABS", "WINDOW", "bands", "tail_times", "tracking"]

#: the part of the run over which the output must stay in its band
WINDOW = 0.1
#: the default band, relative to ``|r(T) - y(0)|``
BAND = 0.02
#: the default band [output units] where ``r(T) = y(0)``
BAND_ABS = 0.02


def tail_times(setup) -> np.ndarray:
    """The output samples of the last :data:`WINDOW` of the run (at least the last one)."""
    t = setup.t_out
    keep = t >= (1.0 - WINDOW) * setup.scenario.t_final
    return t[keep] if np.any(keep) else t[-1:]


def bands(setup) -> np.ndarray:
    """Each channel's band [output units] (module docstring)."""
    from ..loop._rhs import sc_reference

    sc = setup.scenario
    pl = sc.plant
    y0 = pl.h(0.0, setup.run.x0[: pl.nx], np.zeros(pl.nu), setup.run.p)
    out = np.empty(setup.nch)
    for c, ch in enumerate(sc.channels):
        if ch.tracking_band is not None:
            out[c] = ch.tracking_band
            continue
        dist = abs(sc_reference(setup, sc.t_final, c)[0] - y0[ch.output])
        out[c] = BAND * dist if dist > 0 else BAND_ABS
    return out


def tracking(result, t, E) -> dict:
    """Per channel ``{"tracked", "band", "tail_max_error"}`` from the errors ``E`` (samples x
    channels) at the tail times ``t``; ``tracked`` is ``False`` for a run that did not
    complete (``tail_max_error`` ``None`` there)."""
    b = bands(result.setup)
    out = {}
    for c, name in enumerate(result.channel_names):
        if not result.completed or E is None or not len(t):
            out[name] = {"tracked": False, "band": float(b[c]), "tail_max_error": None}
            continue
        worst = float(np.max(np.abs(E[:, c])))
        ok = bool(worst <= b[c])  # NaN is never within the band
        out[name] = {"tracked": ok, "band": float(b[c]), "tail_max_error": worst}
    return out
