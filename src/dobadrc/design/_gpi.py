"""Generalised proportional-integral (GPI) observers of any extension degree, and the ADRC
built on them (Sira-Ramirez's GPI observer-based control).

The total disturbance of eq 2 is modelled as a polynomial in time of degree ``m - 1``
(``xi^(m) = 0``), so the full-order observer has ``n + m`` states
``x = (e, ..., e^(n-1), xi, xi', ..., xi^(m-1))``::

    x^' = A x^ + b beta u_applied + l (e - x^_1)       A: shift matrix of size n + m

with error polynomial ``p_o(s)`` of degree ``n + m``; the control law is eq 7 on the
estimates, ``beta u = -(k_0 e^_1 + ... + k_(n-1) e^_n) - xi^``.  ``m = 1`` is the LESO
(:class:`~dobadrc.LESOADRC`, the same matrices built the same way, so the same numbers to
the bit); ``m = 2`` rejects a ramp disturbance (a robot on a slope, a tank filling) without
steady error, ``m = 3`` a parabola.  On the nominal chain the closed loop is ``p_o p_c``
(separation), and the steady error to a disturbance ``xi = t^j`` is zero for ``j < m``.

References
----------
H. Sira-Ramirez, A. Luviano-Juarez, M. Ramirez-Neria, E. W. Zurita-Bustamante, Active
Disturbance Rejection Control of Dynamic Systems: A Flatness Based Approach,
Butterworth-Heinemann, 2017, ch. 2 (GPI observers).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validation import check_nonzero, check_open_unit, check_order, check_positive
from ._linear import LinearSystem, Polynomial
from ._polynomials import PolynomialPair, bandwidth_polynomial, hurwitz_polynomial

__all__ = ["GPIADRC", "GPITuning"]


@dataclass(frozen=True, eq=False)
class GPITuning(PolynomialPair):
    """Controller polynomial ``p_c`` (degree n) and GPI observer polynomial ``p_o`` (degree
    ``n + m``: the extension degree ``m`` is ``deg p_o - n``).

    Examples
    --------
    >>> t = GPITuning.from_bandwidths(1, 2, wc=2.0, wo=10.0)   # ramp-rejecting, order 1
    >>> t.m, t.p_o
    (2, array([   1.,   30.,  300., 1000.]))
    """

    p_c: np.ndarray
    p_o: np.ndarray

    def __post_init__(self):
        p_c = hurwitz_polynomial(self.p_c, "p_c")
        p_o = hurwitz_polynomial(self.p_o, "p_o (GPI observer)")
        if p_o.size < p_c.size + 1:
            raise ValueError(f"p_o must have degree n + m >= n + 1 = {p_c.size} (got degree "
                             f"{p_o.size - 1})")  # fmt: skip
        self._store(p_o, p_c)

    @property
    def n(self) -> int:
        """Plant order (degree of ``p_c``)."""
        return self.p_c.size - 1

    @property
    def m(self) -> int:
        """Extension degree: the disturbance is modelled with ``xi^(m) = 0``."""
        return self.p_o.size - 1 - self.n

    @classmethod
    def from_bandwidths(cls, n: int, m: int, wc: float, wo: float) -> GPITuning:
        """All controller poles at ``-wc``, all ``n + m`` observer poles at ``-wo``."""
        n, m = check_order(n, "order"), check_order(m, "extension m")
        wc, wo = check_positive(wc, "wc"), check_positive(wo, "wo")
        return cls(np.poly(np.full(n, -wc)), np.poly(np.full(n + m, -wo)))

    @classmethod
    def from_paper(cls, n, m, wn, zeta, eps, eps_on="observer") -> GPITuning:
        """The paper's ``q(s; wn)`` (degree n) and ``q(s; wn/eps)`` (degree ``n + m``), eq
        16-17; ``eps_on = "controller"`` speeds up ``p_c`` instead."""
        n, m = check_order(n, "order"), check_order(m, "extension m")
        eps = check_open_unit(eps, "eps")
        if eps_on not in ("observer", "controller"):
            raise ValueError(f"eps_on must be observer or controller (got {eps_on!r})")
        wc, wo = (wn, wn / eps) if eps_on == "observer" else (wn / eps, wn)
        return cls(bandwidth_polynomial(n, wc, zeta), bandwidth_polynomial(n + m, wo, zeta))


class GPIADRC:
    """ADRC with a full-order GPI observer of extension degree ``m`` (module docstring).

    Parameters
    ----------
    n : int
        Plant order (>= 1).
    beta : float
        Input gain of eq 2 (nonzero).
    tuning : GPITuning
        ``p_c`` (degree n) and ``p_o`` (degree ``n + m``).

    Notes
    -----
    State-space inputs ``(e, u_applied)``; outputs ``u``, ``e1_hat .. en_hat``, ``z`` (the
    estimate of ``xi``) and ``z_d1 .. z_d(m-1)`` (of its derivatives).

    Examples
    --------
    >>> c = GPIADRC(1, 2.0, GPITuning.from_bandwidths(1, 2, 1.0, 4.0))
    >>> c.m, c.closed_loop_polynomial()
    (2, array([ 1., 13., 60., 112., 64.]))
    """

    scheme = "gpi_adrc"

    def __init__(self, n: int, beta: float, tuning: GPITuning):
        self.n = check_order(n, "n")
        if not isinstance(tuning, GPITuning):
            raise ValueError(f"GPI-ADRC tuning must be a GPITuning (got {type(tuning).__name__})")
        if tuning.n != self.n:
            raise ValueError(f"tuning has order {tuning.n}, but n = {self.n}")
        self.beta = check_nonzero(beta, "beta")
        self.tuning = tuning
        self.m = tuning.m

    def __repr__(self) -> str:
        return f"GPIADRC(n={self.n}, m={self.m}, beta={self.beta:g})"

    @classmethod
    def from_paper(cls, n, beta, wn, zeta, eps, eps_on="observer", *, m=2) -> GPIADRC:
        """Built from the paper's ``(wn, zeta, eps)`` (:meth:`GPITuning.from_paper`)."""
        return cls(n, beta, GPITuning.from_paper(n, m, wn, zeta, eps, eps_on))

    def with_beta(self, beta: float) -> GPIADRC:
        """The same design for another input gain ``beta`` (eq 35's scaled controllers)."""
        return GPIADRC(self.n, beta, self.tuning)

    def estimate_names(self) -> tuple[str, ...]:
        """``("e1_hat", ..., "en_hat", "z", "z_d1", ..., "z_d(m-1)")``."""
        return (tuple(f"e{k}_hat" for k in range(1, self.n + 1)) + ("z",)
                + tuple(f"z_d{k}" for k in range(1, self.m)))  # fmt: skip

    def observer_matrices(self):
        """``(F, l, b)``: ``x^' = F x^ + l e + b beta u_applied`` with ``F = A - l c_1``
        (built as :meth:`LESOADRC.observer_matrices`, which ``m = 1`` reproduces)."""
        n, k = self.n, self.n + self.m
        ell = self.tuning.p_o[1:].copy()
        F = np.eye(k, k=1)
        F[:, 0] -= ell
        b = np.zeros(k)
        b[n - 1] = 1.0
        return F, ell, b

    def law_gains(self) -> np.ndarray:
        """``K`` with ``beta u = -K . x^``: ``[k_0, ..., k_(n-1), 1, 0, ..., 0]``."""
        K = np.zeros(self.n + self.m)
        K[: self.n] = self.tuning.p_c[:0:-1]
        K[self.n] = 1.0
        return K

    def system(self, prefix: str = "") -> LinearSystem:
        """Realisation with inputs ``(e, u_applied)``, outputs ``(u, e1_hat, ..., z, ...)``."""
        F, ell, b = self.observer_matrices()
        k = self.n + self.m
        cu = -self.law_gains() / self.beta
        return LinearSystem(
            F,
            np.column_stack([ell, b * self.beta]),
            np.vstack([cu, np.eye(k)]),
            np.zeros((k + 1, 2)),
            ("e", "u_applied"),
            ("u",) + tuple(prefix + s for s in self.estimate_names()),
            tuple(f"{prefix}x{j}_hat" for j in range(1, k + 1)),
            name=f"{prefix}gpi_adrc",
        )

    def e_to_u(self) -> Polynomial:
        """``u = H(s) e`` with ``u_applied = u`` (from the realisation)."""
        return self.system().close_loop("u", "u_applied").transfer("u", "e")

    def C(self) -> Polynomial:
        """Classical controller in the paper's sign, ``beta u = -C(s) e``."""
        H = self.e_to_u()
        return Polynomial(-self.beta * H.num, H.den)

    def closed_loop_polynomial(self) -> np.ndarray:
        """Characteristic polynomial on the nominal chain, ``p_o p_c`` (separation)."""
        return np.polymul(self.tuning.p_o, self.tuning.p_c)

    def z_xi(self) -> Polynomial:
        """Disturbance-estimate sensitivity ``z/xi`` on the nominal chain (the closed loop of
        the chain and the realisation, ``xi`` into ``e^(n)``)."""
        from ._linear import LinearSystem as _LS

        n, beta = self.n, self.beta
        sys = self.system().close_loop("u", "u_applied")
        k = sys.nstates
        iu, iz = sys.index("u", "output"), sys.index("z", "output")
        A = np.zeros((n + k, n + k))
        A[:n, :n] = np.eye(n, k=1)
        A[n - 1, n:] += beta * sys.C[iu]
        A[n - 1, 0] += beta * sys.D[iu, 0]
        A[n:, n:] = sys.A
        A[n:, 0] += sys.B[:, 0]
        B = np.zeros((n + k, 1))
        B[n - 1, 0] = 1.0
        C = np.zeros((1, n + k))
        C[0, n:] = sys.C[iz]
        C[0, 0] += sys.D[iz, 0]
        return _LS(A, B, C, np.zeros((1, 1)), ("xi",), ("z",), tuple(
            f"s{j}" for j in range(n + k))).transfer("z", "xi")  # fmt: skip

    def e_xi(self) -> Polynomial:
        """Tracking-error sensitivity on the nominal chain: ``e/xi = D / p_cl`` with ``D`` the
        controller's denominator (``e^(n) = beta H e + xi``)."""
        return Polynomial(self.e_to_u().den, self.closed_loop_polynomial())
