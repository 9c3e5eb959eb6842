"""Brent's root finder, the iteration of ``scipy.optimize.brentq`` in plain Python.

Why not scipy's: importing ``scipy.optimize`` costs ~0.3 s (and pulls in ``scipy.linalg``,
~0.3 s more), paid by every command and every sweep worker only because the crane's rest
pose and equilibrium solve one scalar equation each.  This is the same algorithm step for
step (Brent 1973 with the inverse quadratic extrapolation of scipy's ``brentq.c``, by
Charles Harris; BSD licence), so that it returns the same root to the last bit:
``tests/test_roots.py`` compares it with ``scipy.optimize.brentq`` (root, iterations and
function calls) on generated functions.

References
----------
R. P. Brent, *Algorithms for Minimization Without Derivatives*, Prentice-Hall, 1973, ch. 4.
"""

from __future__ import annotations

import math
import sys

__all__ = ["brentq"]

_EPS_RTOL = 4 * sys.float_info.epsilon  # scipy's smallest rtol


def brentq(f, a, b, xtol=2e-12, rtol=_EPS_RTOL, maxiter=100, full_output=False):
    """A root of ``f`` in the bracket ``[a, b]`` (``f(a)``, ``f(b)`` of opposite signs).

    Same arguments, defaults and result as ``scipy.optimize.brentq`` (``full_output``
    returns ``(root, iterations, function_calls)``).

    Raises
    ------
    ValueError
        Bad tolerances, a bracket without a sign change, or ``f`` returning NaN.
    RuntimeError
        No convergence in ``maxiter`` iterations.
    """
    if xtol <= 0:
        raise ValueError(f"xtol too small ({xtol:g} <= 0)")
    if rtol < _EPS_RTOL:
        raise ValueError(f"rtol too small ({rtol:g} < {_EPS_RTOL:g})")
    calls = [0]

    def value(x):
        fx = float(f(x))
        calls[0] += 1
        if math.isnan(fx):
            raise ValueError(f"The function value at x={x} is NaN; solver cannot continue.")
        return fx

    x_pre, x_cur = float(a), float(b)
    f_pre, f_cur = value(x_pre), value(x_cur)
    if f_pre * f_cur > 0:
        raise ValueError("f(a) and f(b) must have different signs")
    if f_pre == 0 or f_cur == 0:
        root = x_pre if f_pre == 0 else x_cur
        return (root, 0, calls[0]) if full_output else root
    x_blk = f_blk = s_pre = s_cur = 0.0
    for it in range(1, int(maxiter) + 1):
        if f_pre != 0 and f_cur != 0 and math.copysign(1, f_pre) != math.copysign(1, f_cur):
            x_blk, f_blk = x_pre, f_pre  # the root lies between x_cur and x_blk
            s_pre = s_cur = x_cur - x_pre
        if abs(f_blk) < abs(f_cur):  # x_cur: the better end
            x_pre, x_cur, x_blk = x_cur, x_blk, x_cur
            f_pre, f_cur, f_blk = f_cur, f_blk, f_cur
        delta = (xtol + rtol * abs(x_cur)) / 2
        s_bis = (x_blk - x_cur) / 2
        if f_cur == 0 or abs(s_bis) < delta:
            return (x_cur, it, calls[0]) if full_output else x_cur
        step = s_bis  # bisection unless interpolation promises a short step
        if abs(s_pre) > delta and abs(f_cur) < abs(f_pre):
            if x_pre == x_blk:  # secant
                s_try = -f_cur * (x_cur - x_pre) / (f_cur - f_pre)
            else:  # inverse quadratic
                d_pre = (f_pre - f_cur) / (x_pre - x_cur)
                d_blk = (f_blk - f_cur) / (x_blk - x_cur)
                s_try = -f_cur * (f_blk * d_blk - f_pre * d_pre) / (d_blk * d_pre * (f_blk - f_pre))
            if 2 * abs(s_try) < min(abs(s_pre), 3 * abs(s_bis) - delta):
                s_pre, s_cur = s_cur, s_try
            else:
                s_pre = s_cur = s_bis
            step = s_cur
        else:
            s_pre = s_cur = s_bis
        x_pre, f_pre = x_cur, f_cur
        x_cur += step if abs(step) > delta else (delta if s_bis > 0 else -delta)
        f_cur = value(x_cur)
    raise RuntimeError(f"brentq: no convergence in {maxiter} iterations (last x = {x_cur!r})")
