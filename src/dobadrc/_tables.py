"""Uniformly sampled tables with cubic (Catmull-Rom) interpolation: the one implementation
shared by tabulated references and tabulated disturbances (plain arithmetic, so the compiled
engine uses the same function)."""

from __future__ import annotations

import math

import numpy as np

from ._numba import stable_njit

__all__ = ["catmull_rom", "tabulate"]


@stable_njit(cache=True, inline="always", error_model="numpy")
def catmull_rom(table, off, n, x):
    """Value at the fractional sample index ``x`` of ``table[off : off + n]``.

    Cubic Catmull-Rom interpolation between samples, constant beyond both ends.
    """
    i = int(math.floor(x))
    if i < 0:
        i, x = 0, 0.0
    if i > n - 2:
        i, x = n - 2, n - 1.0
    u = x - i
    p0 = table[off + max(i - 1, 0)]
    p1 = table[off + i]
    p2 = table[off + i + 1]
    p3 = table[off + min(i + 2, n - 1)]
    return p1 + 0.5 * u * (
        p2 - p0 + u * (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3 + u * (3.0 * (p1 - p2) + p3 - p0))
    )


def tabulate(fn, dt: float, t_final: float, what: str, rows: int = 1) -> np.ndarray:
    """Sample a vectorised user function on ``0, dt, ..., >= t_final + dt``; shape ``(rows,
    n)``.  The sample beyond the horizon gives the interval that ends it its proper cubic
    (with the table clamped there, the last interval's slope was wrong: a quadratic
    disturbance's final tracking error came out 0.5 % off at ``dt = 0.01``).

    Raises ``ValueError`` naming ``what`` when the function fails or returns the wrong shape
    or non-finite values.
    """
    n = int(np.ceil(t_final / dt)) + 2
    tt = np.arange(n) * dt
    try:
        v = np.asarray(fn(tt), dtype=float)
    except Exception as exc:  # a user function: report, do not hide
        raise ValueError(f"{what} failed on an array of times: {exc}") from exc
    want = (n,) if rows == 1 else (rows, n)
    if v.shape != want or not np.all(np.isfinite(v)):
        raise ValueError(
            f"{what}(t) must return finite values of shape {want} for t of shape ({n},); "
            f"got shape {v.shape}"
        )
    return v.reshape(rows, n)
