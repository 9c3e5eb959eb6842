"""How a run ended (the status codes every engine returns) and the one divergence test."""

from __future__ import annotations

import math

from .._numba import stable_njit

__all__ = [
    "STATUS_DIVERGED",
    "STATUS_MAXSTEPS",
    "STATUS_NONFINITE",
    "STATUS_OK",
    "STATUS_STEPSIZE",
    "diverged",
    "diverged_at",
]

STATUS_OK, STATUS_NONFINITE, STATUS_DIVERGED, STATUS_STEPSIZE, STATUS_MAXSTEPS = 0, 1, 2, 3, 4


def _diverged(s, ns, bounds, nx):
    for i in range(ns):
        if not math.isfinite(s[i]):
            return STATUS_NONFINITE
    for i in range(nx):
        if abs(s[i]) > bounds[i]:
            return STATUS_DIVERGED
    return STATUS_OK


#: :func:`diverged` on the first ``ns`` states and ``nx`` bounds, inlined into the steppers
diverged_at = stable_njit(cache=True, error_model="numpy", inline="always")(_diverged)


@stable_njit(cache=True, error_model="numpy")
def diverged(s, bounds):
    """``STATUS_NONFINITE`` if any state is NaN/inf, ``STATUS_DIVERGED`` if a plant state is
    past its bound, else ``STATUS_OK``: the one divergence test of every engine (the
    integrator's steps use the same function on the pointer view)."""
    return diverged_at(s, s.size, bounds, bounds.size)
