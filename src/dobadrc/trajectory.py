"""Rest-to-rest reference trajectories: the Bezier blend of SPEC section 2 and its C^r family.

``y*(t) = y_i + (y_f - y_i) psi(tau)``, ``tau = (t - t0)/(tf - t0)`` clipped to [0, 1], with
``psi_r`` the polynomial of degree ``2r + 1`` whose derivatives 1..r vanish at both ends::

    psi_r(tau) = sum_{k=r+1}^{2r+1} C(2r+1, k) tau^k (1 - tau)^(2r+1-k)

For ``r = 4`` this is ``tau^5 (126 - 420 tau + 540 tau^2 - 315 tau^3 + 70 tau^4)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["RestToRest", "bezier_psi_coefficients"]


def bezier_psi_coefficients(r: int = 4) -> np.ndarray:
    """Monomial coefficients of ``psi_r`` (highest power first, degree ``2r + 1``).

    Examples
    --------
    >>> bezier_psi_coefficients(1)       # 3 tau^2 - 2 tau^3
    array([-2.,  3.,  0.,  0.])
    """
    if isinstance(r, bool) or int(r) != r or r < 0:
        raise ValueError(f"smoothness r must be an integer >= 0 (got {r!r})")
    r = int(r)
    deg = 2 * r + 1
    c = np.zeros(deg + 1)
    for k in range(r + 1, deg + 1):
        # tau^k (1 - tau)^(deg-k) = sum_j C(deg-k, j) (-1)^j tau^(k+j)
        for j in range(deg - k + 1):
            c[deg - (k + j)] += math.comb(deg, k) * math.comb(deg - k, j) * (-1) ** j
    return c


@dataclass(frozen=True)
class RestToRest:
    """A rest-to-rest reference from ``y_i`` to ``y_f`` over ``[t0, tf]``.

    Parameters
    ----------
    y_i, y_f : float
        Initial and final values (any unit).
    t0, tf : float
        Start and end of the transition [s], ``tf > t0``.
    r : int
        Smoothness: derivatives 1..r vanish at both ends (SPEC: 4).
    """

    y_i: float
    y_f: float
    t0: float = 1.0
    tf: float = 6.0
    r: int = 4

    def __post_init__(self):
        for name in ("y_i", "y_f", "t0", "tf"):
            v = getattr(self, name)
            if not math.isfinite(v):
                raise ValueError(f"{name} must be finite (got {v!r})")
        if not self.tf > self.t0:
            raise ValueError(f"need tf > t0 (got t0={self.t0!r}, tf={self.tf!r})")
        bezier_psi_coefficients(self.r)

    def coefficients(self) -> np.ndarray:
        """Monomial coefficients of ``psi_r`` (highest first)."""
        return bezier_psi_coefficients(self.r)

    def __call__(self, t, order: int = 0) -> np.ndarray:
        """Values and derivatives at times ``t`` [s].

        Returns
        -------
        numpy.ndarray
            Shape ``(order + 1, *t.shape)``: ``y*, y*', ..., y*^(order)`` (units of y per s^k).
        """
        t = np.asarray(t, dtype=float)
        T = self.tf - self.t0
        tau = np.clip((t - self.t0) / T, 0.0, 1.0)
        inside = (t > self.t0) & (t < self.tf)
        c = self.coefficients()
        out = np.empty((order + 1,) + t.shape)
        out[0] = self.y_i + (self.y_f - self.y_i) * np.polyval(c, tau)
        for k in range(1, order + 1):
            c = np.polyder(c)
            val = (self.y_f - self.y_i) * np.polyval(c, tau) / T**k if c.size else 0.0 * tau
            out[k] = np.where(inside, val, 0.0)
        return out
