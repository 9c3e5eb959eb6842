"""The one bisection of a stability boundary, shared by the exact chain intervals
(``analysis``) and the linearised plant intervals (``simulation.robust``)."""

from __future__ import annotations

__all__ = ["boundary"]


def boundary(pred, a: float, b: float, rtol: float) -> float:
    """The point between ``a`` and ``b`` where ``pred`` changes (``pred(a) != pred(b)``),
    bisected until the bracket is below ``rtol`` relative; its midpoint."""
    pa = pred(a)
    while abs(b - a) > rtol * max(abs(a), abs(b)):
        mid = 0.5 * (a + b)
        if pred(mid) == pa:
            a = mid
        else:
            b = mid
    return 0.5 * (a + b)
