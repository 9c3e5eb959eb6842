"""Reference trajectories ``r(t)`` of a channel: one implementation, used by the Python objects
and compiled by the engine.

* :class:`RestToRest`: ``r = y_i + (y_f - y_i) psi(tau)``, ``tau = (t - t0)/(tf - t0)``
  clipped to [0, 1], with ``psi_r`` the polynomial of degree ``2r + 1`` whose derivatives
  1..r vanish at both ends (SPEC section 2 is ``r = 4``)::

      psi_r(tau) = sum_{k=r+1}^{2r+1} C(2r+1, k) tau^k (1 - tau)^(2r+1-k)

  For ``r = 4`` this is ``tau^5 (126 - 420 tau + 540 tau^2 - 315 tau^3 + 70 tau^4)``.
* :class:`ConstantReference`: ``r = value``.
* :class:`FunctionReference`: a user function ``r(t)`` (and optionally its n-th derivative,
  for the feedforward), tabulated every ``dt`` and interpolated (cubic Catmull-Rom).

The engine needs ``(r, r^(n))`` at any time: :func:`reference_value` computes both from the
rows that :meth:`~RestToRest.rows` returns.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ._numba import stable_njit
from ._tables import catmull_rom, tabulate

__all__ = [
    "ConstantReference",
    "FunctionReference",
    "REF_BEZIER",
    "REF_CONSTANT",
    "REF_TABLE",
    "RestToRest",
    "bezier_psi_coefficients",
    "reference_value",
]

REF_CONSTANT, REF_BEZIER, REF_TABLE = 0, 1, 2
MAX_COEFFS = 24  # psi of smoothness r has 2r + 2 coefficients (r <= 11)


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
class ReferenceRows:
    """A reference as the engine stores it: kind, 4 parameters, coefficient rows, table."""

    kind: int
    par: tuple
    c0: np.ndarray = field(default_factory=lambda: np.zeros(0))
    cn: np.ndarray = field(default_factory=lambda: np.zeros(0))
    table: np.ndarray = field(default_factory=lambda: np.zeros(0))


@dataclass(frozen=True)
class RestToRest:
    """A rest-to-rest reference from ``initial`` to ``final`` over ``[t0, tf]`` (SPEC section 2).

    Parameters
    ----------
    initial, final : float
        Values before ``t0`` and after ``tf`` (output units).
    t0, tf : float
        Start and end of the transition [s], ``tf > t0``.
    r : int
        Smoothness: derivatives 1..r vanish at both ends (SPEC: 4).  The feedforward of a
        channel of order n uses ``r^(n)``, so take ``r >= n``.
    """

    initial: float = 0.0
    final: float = 1.0
    t0: float = 1.0
    tf: float = 6.0
    r: int = 4

    def __post_init__(self):
        for name in ("initial", "final", "t0", "tf"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f"reference {name} must be a finite number (got {v!r})")
        if not self.tf > self.t0:
            raise ValueError(f"reference: need tf > t0 (got t0={self.t0!r}, tf={self.tf!r})")
        if 2 * int(self.r) + 2 > MAX_COEFFS:
            raise ValueError(f"reference smoothness r must be <= {MAX_COEFFS // 2 - 1}")
        bezier_psi_coefficients(self.r)

    def coefficients(self) -> np.ndarray:
        """Monomial coefficients of ``psi_r`` (highest first)."""
        return bezier_psi_coefficients(self.r)

    def breaks(self) -> tuple:
        """Times where the reference is not smooth (the integrator restarts there)."""
        return (self.t0, self.tf)

    def rows(self, order: int, t_final: float) -> ReferenceRows:
        """Engine rows for a channel of order ``order``."""
        c = self.coefficients()
        return ReferenceRows(
            REF_BEZIER, (self.t0, self.tf, self.initial, self.final), c, np.polyder(c, order)
        )

    def __call__(self, t, order: int = 0) -> np.ndarray:
        """Values and derivatives at times ``t`` [s].

        Returns
        -------
        numpy.ndarray
            Shape ``(order + 1, *t.shape)``: ``r, r', ..., r^(order)`` (units of r per s^k).
        """
        t = np.asarray(t, dtype=float)
        T = self.tf - self.t0
        tau = np.clip((t - self.t0) / T, 0.0, 1.0)
        inside = (t > self.t0) & (t < self.tf)
        c = self.coefficients()
        out = np.empty((order + 1,) + t.shape)
        out[0] = self.initial + (self.final - self.initial) * np.polyval(c, tau)
        for k in range(1, order + 1):
            c = np.polyder(c)
            val = (self.final - self.initial) * np.polyval(c, tau) / T**k if c.size else 0 * tau
            out[k] = np.where(inside, val, 0.0)
        return out


@dataclass(frozen=True)
class ConstantReference:
    """A constant reference ``r(t) = value`` (a set point)."""

    value: float = 0.0

    def __post_init__(self):
        v = self.value
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ValueError(f"reference value must be a finite number (got {v!r})")

    @property
    def final(self) -> float:
        """The value the output should settle at."""
        return float(self.value)

    def breaks(self) -> tuple:
        """No breaks."""
        return ()

    def rows(self, order: int, t_final: float) -> ReferenceRows:
        """Engine rows."""
        return ReferenceRows(REF_CONSTANT, (0.0, 0.0, float(self.value), float(self.value)))


@dataclass(frozen=True)
class FunctionReference:
    """A user reference ``function(t)`` (vectorised in ``t``), tabulated every ``dt`` [s].

    ``derivative(t)``, if given, is the n-th derivative used by the feedforward; without it
    the feedforward of this channel is zero.
    """

    function: object
    derivative: object = None
    dt: float = 1e-3

    def __post_init__(self):
        if not callable(self.function):
            raise ValueError("reference function must be callable t -> r(t)")
        if self.derivative is not None and not callable(self.derivative):
            raise ValueError("reference derivative must be callable t -> r^(n)(t)")
        if not (isinstance(self.dt, (int, float)) and self.dt > 0):
            raise ValueError(f"reference dt must be > 0 (got {self.dt!r})")

    @property
    def final(self) -> float:
        """Unknown in general: NaN (stability then uses the final state)."""
        return float("nan")

    def breaks(self) -> tuple:
        """No breaks."""
        return ()

    def rows(self, order: int, t_final: float) -> ReferenceRows:
        """Engine rows: the table holds ``r`` then ``r^(n)`` samples."""
        r = tabulate(self.function, self.dt, t_final, "reference function")[0]
        if self.derivative is None:
            d = np.zeros_like(r)
        else:
            d = tabulate(self.derivative, self.dt, t_final, "reference derivative")[0]
        return ReferenceRows(
            REF_TABLE, (float(self.dt), 0.0, 0.0, 0.0), table=np.concatenate([r, d])
        )


@stable_njit(cache=True, inline="always", error_model="numpy")
def horner(c, base, n, x):
    """Polynomial value of the ``n`` coefficients ``c[base:base + n]`` (highest first)."""
    r = 0.0
    for k in range(n):
        r = r * x + c[base + k]
    return r


def reference_value(t, row, kind, par, c0, n0, cn, nn, ncol, order, table, off, ntab):
    """``(r(t), r^(order)(t))`` of reference ``row`` of the engine's rows, stored flat:
    ``par[4 row : 4 row + 4]``, coefficients ``c0[ncol row : ...]`` (plain arithmetic on
    flat arrays or pointers)."""
    if kind == REF_CONSTANT:
        return par[4 * row + 2], 0.0
    if kind == REF_TABLE:
        x = t / par[4 * row]
        return catmull_rom(table, off, ntab, x), catmull_rom(table, off + ntab, ntab, x)
    t0, tf = par[4 * row], par[4 * row + 1]
    T = tf - t0
    tau = (t - t0) / T
    inside = 1.0
    if tau <= 0.0:
        tau, inside = 0.0, 0.0
    elif tau >= 1.0:
        tau, inside = 1.0, 0.0
    psi = horner(c0, ncol * row, n0, tau)
    Tn = 1.0
    for _ in range(order):
        Tn *= T
    psin = inside * horner(cn, ncol * row, nn, tau) / Tn
    d = par[4 * row + 3] - par[4 * row + 2]
    return par[4 * row + 2] + d * psi, d * psin
