"""Input limits on continuous channels: saturation as modes, switched at located events.

The applied total input of a limited continuous channel is ``clip(u_tot, lo, hi)``, with
``u_tot = ff r^(n) + C x_c + D e`` the controller's total command.  A clip inside the
right-hand side would put a kink in it wherever the command crosses a limit, and the step
control would find the kink by rejecting steps.  Instead each channel has a *mode*, frozen
over a step: free (``u = u_tot``), or held at ``hi`` (+1) or ``lo`` (-1); within a step the
loop is smooth.  After a step the modes are checked against the command at the step's end:

* a free channel whose command left ``[lo, hi]``, or a held one whose command came back
  inside (by more than the band ``b = 0.01 sqrt(rtol) max(1, |limit|)``, a hysteresis that
  keeps a mode from flipping on rounding), marks a switch inside the step;
* its time is located on the linear interpolant of the command between the step's ends
  (regula falsi, aimed half a band past the switch), and the step is taken again up to
  there, with the error control of every step;
* a step whose end is within the band past the limit switches the mode there: the input is
  continuous to ``b`` at the switch, and the right-hand side is evaluated afresh.

A segment starts with the modes its commands ask for (:func:`~dobadrc.loop._rhs.init_modes`,
also how recorded signals find the mode of each sample).

So the run is integrated exactly up to each switch and restarted from it (event location,
not step rejection).  With ``observer_input = "applied"`` (the default) the observers read
the applied feedback part ``clip(u_tot) - ff r^(n)``: the anti-windup the sampled channels
have.  ``u_tot`` does not depend on the modes (continuous controllers have no feedthrough
from the applied input), so one evaluation gives the command whatever the mode.
"""

from __future__ import annotations

import math

from .._numba import stable_njit
from ..loop._rhs import loop_rhs

__all__ = ["limit_check", "limit_retry", "switch_modes"]

_inline = stable_njit(cache=True, error_model="numpy", inline="always")


@_inline
def _band(v, c, rtol):
    """``b = 0.01 sqrt(rtol) max(1, |limit|)``: a switch up to ``b`` late moves the input by
    at most ``b`` for a time ``b / |du/dt|``, a state error of order ``b^2`` (1e-4 rtol):
    below the tolerance, and wide enough for the located switch to land in it at once."""
    lo, hi = v.lim_lo[c], v.lim_hi[c]
    m = 1.0
    if abs(lo) < 1e300:
        m = max(m, abs(lo))
    if abs(hi) < 1e300:
        m = max(m, abs(hi))
    return 0.01 * math.sqrt(max(rtol, 1e-14)) * m


@_inline
def _violation(md, u, lo, hi, b):
    """How far the command ``u`` is past what mode ``md`` allows (<= 0: the mode holds)."""
    if md > 0.0:
        return (hi - b) - u
    if md < 0.0:
        return u - (lo + b)
    return max(u - hi, lo - u)


@_inline
def _next_mode(md, u, lo, hi):
    """The mode a channel in mode ``md`` switches to when its command ``u`` leaves it."""
    new = 1.0 if u > hi else (-1.0 if u < lo else 0.0)
    return new if new != md else 0.0


@_inline
def limit_retry(v, h, h_min, rtol):
    """After a step of length ``h`` passed the error control (``v.utot`` holds the commands
    at its end, ``v.ut0`` at its start): the length to take the step again with, up to just
    past the earliest switch further than the band beyond its limit; ``-1.0``: take the
    step; ``-2.0``: a switch lies within ``h_min`` of the step's start, and its mode was
    switched there (evaluate again and take the step anew).  Keeps the end commands in
    ``v.ut1``."""
    theta = 2.0
    for c in range(v.nch):
        v.ut1[c] = v.utot[c]
    for c in range(v.nch):
        b = _band(v, c, rtol)
        md = v.mode[c]
        lo, hi = v.lim_lo[c], v.lim_hi[c]
        g1 = _violation(md, v.ut1[c], lo, hi, b)
        if g1 <= b:
            continue
        g0 = _violation(md, v.ut0[c], lo, hi, b)
        if md == 0.0:  # the side it leaves by
            g0 = v.ut0[c] - hi if v.ut1[c] > hi else lo - v.ut0[c]
        th = 0.0 if g0 >= 0.0 else (0.5 * b - g0) / (g1 - g0)
        if th * h < h_min:  # at the start already
            v.mode[c] = _next_mode(md, v.ut1[c], lo, hi)
            theta = -1.0
        theta = min(theta, th) if theta >= 0.0 else theta
    if theta < 0.0:
        return -2.0
    if theta >= 1.0:
        return -1.0
    return theta * h


@_inline
def switch_modes(v, rtol):
    """After a step was taken: switch every mode that the step's end commands ``v.ut1``
    left, and make them the next step's start commands; returns whether any switched."""
    changed = False
    for c in range(v.nch):
        u = v.ut1[c]
        v.ut0[c] = u
        md = v.mode[c]
        lo, hi = v.lim_lo[c], v.lim_hi[c]
        if _violation(md, u, lo, hi, _band(v, c, rtol)) > 0.0:
            v.mode[c] = _next_mode(md, u, lo, hi)
            changed = True
    return changed


@_inline
def limit_check(v, t, h, s, k0, f, hf, rtol, flips):
    """The steppers' use of :func:`limit_retry` after a step of length ``h`` from ``t``
    passed the error control: ``(retry, h, n_rhs, flips)``.  ``retry`` with a shorter ``h``:
    take the step again up to just past the switch; ``retry`` with the same ``h``: a mode
    switched at ``t`` (``k0``, the right-hand side at ``(t, s)``, evaluated again: one more
    ``n_rhs``).  At most 8 switches at ``t`` in a row (``flips``): then a chattering loop
    runs its step size down and ends with that status."""
    h_re = limit_retry(v, h, 1e-10 * max(1.0, abs(t)) if flips < 8 else 0.0, rtol)
    if h_re > 0.0:
        return True, h_re, 0, flips
    if h_re == -2.0:
        loop_rhs(t, s, k0, f, hf, v)
        return True, h, 1, flips + 1
    return False, h, 0, 0
