"""The one bisection of a stability boundary used by the linearised plant intervals
(``simulation.robust``)."""

from __future__ import annotations

__all__ = ["boundary"]


def boundary(pred, a: float, b: float, rtol: float) -> float:
    """The point between ``a`` and ``b`` where ``pred`` changes (``pred(a) != pred(b)``),
    bisected until the bracket is below ``rtol`` relative; the end of the final bracket on
    ``a``'s side (where ``pred`` was evaluated equal to ``pred(a)``: the stable side when
    ``a`` is stable)."""
    pa = pred(a)
    while abs(b - a) > rtol * max(abs(a), abs(b)):
        mid = 0.5 * (a + b)
        if pred(mid) == pa:
            a = mid
        else:
            b = mid
    return a
