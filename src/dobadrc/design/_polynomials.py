"""Monic Hurwitz tuning polynomials for the observer and the controller (paper eq 16-17, 32-33).

Coefficient arrays follow the numpy convention: highest power first, so a monic polynomial of
degree n is ``[1, c_{n-1}, ..., c_0]``.  For the observer ``p_o(s) = s^n + lambda_{n-1} s^{n-1}
+ ... + lambda_0`` and for the controller ``p_c(s) = s^n + gamma_{n-1} s^{n-1} + ... + gamma_0``.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from .._validation import check_finite, check_open_unit, check_order, check_positive

__all__ = [
    "Tuning",
    "bandwidth_polynomial",
    "hurwitz_polynomial",
    "polynomial_from_poles",
    "tuning_from_paper",
]

_EPS_ON = ("observer", "controller")


def hurwitz_polynomial(coeffs, name: str = "polynomial", order: int | None = None) -> np.ndarray:
    """Validate a monic Hurwitz polynomial and return its coefficients as a float array.

    Parameters
    ----------
    coeffs : array_like
        Coefficients, highest power first; the leading one must be 1.
    name : str
        Name used in error messages (e.g. ``"p_o"``).
    order : int, optional
        Required degree.

    Returns
    -------
    numpy.ndarray
        The coefficients, ``[1, c_{n-1}, ..., c_0]``.

    Raises
    ------
    ValueError
        If the array is empty, not finite, not monic, of the wrong degree, or has a root with
        real part >= 0.
    """
    c = check_finite(coeffs, name).copy()
    if c.ndim != 1 or c.size < 2:
        raise ValueError(f"{name} must be a 1-D coefficient array of degree >= 1 (got {coeffs!r})")
    if c[0] != 1.0:
        raise ValueError(f"{name} must be monic (leading coefficient 1, got {c[0]!r})")
    if order is not None and c.size - 1 != order:
        raise ValueError(f"{name} must have degree {order} (got degree {c.size - 1})")
    roots = np.roots(c)
    if np.any(roots.real >= 0):
        worst = roots[np.argmax(roots.real)]
        raise ValueError(
            f"{name} must be Hurwitz (all roots with real part < 0); root {worst:.6g} is not"
        )
    return c


def polynomial_from_poles(poles, name: str = "poles") -> np.ndarray:
    """Monic real polynomial with the given roots (complex roots must come in conjugate pairs).

    Parameters
    ----------
    poles : array_like of complex
        The roots, all with negative real part.
    name : str
        Name used in error messages.

    Returns
    -------
    numpy.ndarray
        Monic Hurwitz coefficients, highest power first.
    """
    p = np.atleast_1d(np.asarray(poles, dtype=complex))
    if p.size < 1 or not np.all(np.isfinite(p)):
        raise ValueError(f"{name} must be a non-empty list of finite poles (got {poles!r})")
    c = np.poly(p)
    scale = max(1.0, float(np.max(np.abs(c))))
    if np.max(np.abs(c.imag)) > 1e-9 * scale:
        raise ValueError(f"{name}: complex poles must come in conjugate pairs (got {poles!r})")
    return hurwitz_polynomial(c.real, name)


def bandwidth_polynomial(n: int, w: float, zeta: float) -> np.ndarray:
    """The paper's tuning polynomial ``q(s; w) = (s^2 + 2 zeta w s + w^2)^(n//2) (s + w)^(n%2)``.

    Paper eq 16-17 (n = 4) and eq 32-33 (n = 2); odd orders add one real pole at ``-w``.

    Parameters
    ----------
    n : int
        Degree, >= 1.
    w : float
        Natural frequency in rad/s, > 0.
    zeta : float
        Damping ratio, > 0.

    Returns
    -------
    numpy.ndarray
        Monic coefficients, highest power first.

    Examples
    --------
    >>> bandwidth_polynomial(2, 1.0, 1.0)
    array([1., 2., 1.])
    """
    n = check_order(n, "n")
    w = check_positive(w, "wn")
    zeta = check_positive(zeta, "zeta")
    c = np.array([1.0])
    quad = np.array([1.0, 2.0 * zeta * w, w * w])
    for _ in range(n // 2):
        c = np.polymul(c, quad)
    if n % 2:
        c = np.polymul(c, [1.0, w])
    return c


class PolynomialPair:
    """Value semantics of a frozen pair ``(p_o, p_c)``: read-only arrays, equality and hash by
    coefficients (so a tuning is shared safely and serves as a cache key)."""

    def _store(self, p_o: np.ndarray, p_c: np.ndarray) -> None:
        for name, arr in (("p_o", p_o), ("p_c", p_c)):
            arr.flags.writeable = False
            object.__setattr__(self, name, arr)

    def __eq__(self, other) -> bool:
        return (
            type(other) is type(self)
            and np.array_equal(self.p_o, other.p_o)
            and np.array_equal(self.p_c, other.p_c)
        )

    def __hash__(self) -> int:
        return hash((type(self).__name__, tuple(self.p_o), tuple(self.p_c)))


@dataclass(frozen=True, eq=False)
class Tuning(PolynomialPair):
    """Observer and controller polynomials of one channel.

    Attributes
    ----------
    p_o : numpy.ndarray
        Observer (and DO) error polynomial, coefficients ``[1, lambda_{n-1}, ..., lambda_0]``
        (paper eq 5, 12).
    p_c : numpy.ndarray
        Controller polynomial, coefficients ``[1, gamma_{n-1}, ..., gamma_0]`` (paper eq 7, 9).
    """

    p_o: np.ndarray
    p_c: np.ndarray

    def __post_init__(self):
        p_o = hurwitz_polynomial(self.p_o, "p_o")
        self._store(p_o, hurwitz_polynomial(self.p_c, "p_c", order=p_o.size - 1))

    @property
    def n(self) -> int:
        """Plant order (degree of both polynomials)."""
        return self.p_o.size - 1

    @property
    def lambdas(self) -> np.ndarray:
        """Observer gains ``[lambda_0, ..., lambda_{n-1}]`` (paper eq 3)."""
        return self.p_o[:0:-1].copy()

    @property
    def gammas(self) -> np.ndarray:
        """Controller gains ``[gamma_0, ..., gamma_{n-1}]`` (paper eq 7)."""
        return self.p_c[:0:-1].copy()


def tuning_from_paper(
    n: int, wn: float, zeta: float, *, eps: float, eps_on: str = "observer"
) -> Tuning:
    """Tuning of paper eq 16-17 / 32-33 from ``(wn, zeta, eps)``.

    With ``eps_on="observer"`` (default, SPEC section 1) ``p_o = q(s; wn/eps)`` and
    ``p_c = q(s; wn)``; with ``eps_on="controller"`` the roles swap (the reading of the
    extracted eq 32-33).

    Parameters
    ----------
    n : int
        Plant order, >= 1.
    wn : float
        Natural frequency of the slow polynomial in rad/s, > 0.
    zeta : float
        Damping ratio, > 0.
    eps : float
        Separation factor, in (0, 1); the fast polynomial has natural frequency ``wn/eps``.
    eps_on : {"observer", "controller"}
        Which polynomial gets the fast roots.

    Returns
    -------
    Tuning

    Examples
    --------
    >>> t = tuning_from_paper(2, 1.0, 1.0, eps=0.5)
    >>> t.p_o, t.p_c
    (array([1., 4., 4.]), array([1., 2., 1.]))
    """
    n = check_order(n, "n")
    wn = check_positive(wn, "wn")
    zeta = check_positive(zeta, "zeta")
    eps = check_open_unit(eps, "eps")
    if eps_on not in _EPS_ON:
        raise ValueError(f"eps_on must be one of {_EPS_ON} (got {eps_on!r})")
    return _tuning(n, float(wn), float(zeta), float(eps), eps_on)


@functools.lru_cache(maxsize=1024)
def _tuning(n, wn, zeta, eps, eps_on):
    """:func:`tuning_from_paper` of validated arguments, remembered: a beta sweep designs
    the same tuning at every point (0.80 ms each uncached, 9 us cached, timeit; two per crane
    run of ~11 ms); a :class:`Tuning` is immutable (read-only arrays), so sharing is safe."""
    fast = bandwidth_polynomial(n, wn / eps, zeta)
    slow = bandwidth_polynomial(n, wn, zeta)
    if eps_on == "observer":
        return Tuning(p_o=fast, p_c=slow)
    return Tuning(p_o=slow, p_c=fast)
