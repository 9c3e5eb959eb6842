"""Full-order linear extended state observer (LESO) and the standard linear ADRC built on it.

This is the baseline every ADRC tool ships (Gao 2003; the MATLAB ADRC block, pyadrc), in the
error-based form of the paper's eq 2::

    e^(n) = beta * u + xi(t)          e = y - y*, xi = total disturbance

The observer of order n + 1 estimates ``x = (e, e', ..., e^(n-1), xi)`` from the *measured*
``e`` and the applied input::

    x^' = A x^ + b beta u_applied + l (e - x^_1)       A: shift matrix, b: unit vector of e^(n)

with error polynomial ``p_o(s) = s^(n+1) + l_1 s^n + ... + l_(n+1)`` (degree n + 1, one more
than the paper's reduced-order ESO of eq 3-5), and the control law mirrors eq 7 on the
estimated states::

    beta u = -(k_0 e^_1 + k_1 e^_2 + ... + k_(n-1) e^_n) - xi^
    p_c(s) = s^n + k_(n-1) s^(n-1) + ... + k_0

Block diagram (inputs ``e`` and ``u_applied``, as every dobadrc controller)::

            +--------------------- u_applied --------------------+
            |                                                     |
    e ----->+--> [ LESO (n+1 states): x^' = ... ] -- x^ --> [ law ] --> u (command)

Classical form (derived in :meth:`LESOADRC.e_to_u`, checked against sympy in the tests): with
``P_k`` the polynomial of the first k coefficients of ``p_o`` and
``R = s sum_k k_(k-1) P_k - l_(n+1)``, ``G = p_c - s^n``::

    u / e = (R s^n - G p_o) / (beta (p_o + R))          closed loop: p_o p_c (separation)

References
----------
Z. Gao, "Scaling and bandwidth-parameterization based controller tuning", Proc. American
Control Conference, 2003.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validation import check_nonzero, check_open_unit, check_order, check_positive
from ._linear import LinearSystem, Polynomial
from ._polynomials import (
    PolynomialPair,
    bandwidth_polynomial,
    hurwitz_polynomial,
    polynomial_from_poles,
)

__all__ = ["LESOADRC", "LESOTuning"]


@dataclass(frozen=True, eq=False)
class LESOTuning(PolynomialPair):
    """Controller polynomial ``p_c`` (degree n) and LESO polynomial ``p_o`` (degree n + 1).

    Attributes
    ----------
    p_c : numpy.ndarray
        ``[1, k_(n-1), ..., k_0]``: the state-feedback gains of the control law.
    p_o : numpy.ndarray
        ``[1, l_1, ..., l_(n+1)]``: the observer error polynomial.

    Examples
    --------
    >>> t = LESOTuning.from_bandwidths(1, wc=2.0, wo=10.0)   # Gao: poles at -wc and -wo
    >>> t.p_c, t.p_o
    (array([1., 2.]), array([  1.,  20., 100.]))
    """

    p_c: np.ndarray
    p_o: np.ndarray

    def __post_init__(self):
        p_c = hurwitz_polynomial(self.p_c, "p_c")
        self._store(hurwitz_polynomial(self.p_o, "p_o (LESO)", order=p_c.size), p_c)

    @property
    def n(self) -> int:
        """Plant order (degree of ``p_c``)."""
        return self.p_c.size - 1

    @property
    def gains(self) -> np.ndarray:
        """State-feedback gains ``[k_0, ..., k_(n-1)]``."""
        return self.p_c[:0:-1].copy()

    @property
    def observer_gains(self) -> np.ndarray:
        """LESO gains ``l = [l_1, ..., l_(n+1)]`` (``l_1`` multiplies the e row)."""
        return self.p_o[1:].copy()

    @classmethod
    def from_bandwidths(cls, n: int, wc: float, wo: float) -> LESOTuning:
        """Gao's bandwidth parametrisation: ``p_c = (s + wc)^n``, ``p_o = (s + wo)^(n+1)``."""
        n = check_order(n, "order")
        wc = check_positive(wc, "wc")
        wo = check_positive(wo, "wo")
        return cls(np.poly(np.full(n, -wc)), np.poly(np.full(n + 1, -wo)))

    @classmethod
    def from_poles(cls, controller_poles, observer_poles) -> LESOTuning:
        """From the roots of ``p_c`` (n of them) and of ``p_o`` (n + 1)."""
        return cls(
            polynomial_from_poles(controller_poles, "controller poles"),
            polynomial_from_poles(observer_poles, "observer poles"),
        )

    @classmethod
    def from_paper(
        cls, n: int, wn: float, zeta: float, eps: float, eps_on: str = "observer"
    ) -> LESOTuning:
        """The paper's parametrisation (eq 16-17) at LESO degrees.

        ``p_c = q(s; wn)`` of degree n and ``p_o = q(s; wn/eps)`` of degree n + 1 (with
        ``eps_on="controller"`` the fast polynomial is ``p_c``), so a LESO-ADRC and a
        ROESO-ADRC built from the same ``(wn, zeta, eps)`` share the controller poles and the
        observer bandwidth; the LESO has one extra observer pole.
        """
        n = check_order(n, "order")
        eps = check_open_unit(eps, "eps")
        if eps_on not in ("observer", "controller"):
            raise ValueError(f"eps_on must be observer or controller (got {eps_on!r})")
        wc, wo = (wn, wn / eps) if eps_on == "observer" else (wn / eps, wn)
        return cls(bandwidth_polynomial(n, wc, zeta), bandwidth_polynomial(n + 1, wo, zeta))


def _check_leso_tuning(tuning, n: int) -> None:
    if not isinstance(tuning, LESOTuning):
        raise ValueError(
            f"LESO-ADRC tuning must be a dobadrc.design.LESOTuning (got {type(tuning).__name__})"
        )
    if tuning.n != n:
        raise ValueError(f"tuning has order {tuning.n}, but n = {n}")


class LESOADRC:
    """Linear ADRC with a full-order LESO (the standard baseline).

    Parameters
    ----------
    n : int
        Plant order (>= 1).
    beta : float
        Input gain of eq 2 (nonzero), in output units per input unit per s^n.
    tuning : LESOTuning
        ``p_c`` (degree n) and ``p_o`` (degree n + 1).

    Notes
    -----
    State-space inputs ``(e, u_applied)``; outputs ``u`` (command), ``e1_hat, ..., en_hat``
    (estimates of ``e, ..., e^(n-1)``) and ``z`` (estimate of ``xi``, as the paper's schemes
    name it).  The observer reads the applied input, so an input limit keeps it consistent.
    On the nominal chain the closed loop has characteristic polynomial ``p_o p_c`` and
    ``z/xi = l_(n+1) / p_o``.

    Examples
    --------
    >>> c = LESOADRC(1, 2.0, LESOTuning.from_bandwidths(1, 1.0, 4.0))
    >>> c.closed_loop_polynomial()
    array([ 1.,  9., 24., 16.])
    """

    scheme = "leso_adrc"

    def __init__(self, n: int, beta: float, tuning: LESOTuning):
        self.n = check_order(n, "n")
        _check_leso_tuning(tuning, self.n)
        self.beta = check_nonzero(beta, "beta")
        self.tuning = tuning

    def __repr__(self) -> str:
        return (
            f"LESOADRC(n={self.n}, beta={self.beta:g}, p_c={np.round(self.tuning.p_c, 6)}, "
            f"p_o={np.round(self.tuning.p_o, 6)})"
        )

    @classmethod
    def from_paper(cls, n, beta, wn, zeta, eps, eps_on="observer") -> LESOADRC:
        """Built from the paper's ``(wn, zeta, eps)`` (:meth:`LESOTuning.from_paper`)."""
        return cls(n, beta, LESOTuning.from_paper(n, wn, zeta, eps, eps_on))

    def with_beta(self, beta: float) -> LESOADRC:
        """The same design for another input gain ``beta`` (eq 35's scaled controllers)."""
        return LESOADRC(self.n, beta, self.tuning)

    def estimate_names(self) -> tuple[str, ...]:
        """``("e1_hat", ..., "en_hat", "z")``."""
        return tuple(f"e{k}_hat" for k in range(1, self.n + 1)) + ("z",)

    def observer_matrices(self):
        """``(F, l, b)``: ``x^' = F x^ + l e + b beta u_applied`` with ``F = A - l c_1``."""
        n = self.n
        ell = self.tuning.observer_gains
        F = np.eye(n + 1, k=1)
        F[:, 0] -= ell
        b = np.zeros(n + 1)
        b[n - 1] = 1.0
        return F, ell, b

    def law_gains(self) -> np.ndarray:
        """``K`` with ``beta u = -K . x^``: ``[k_0, ..., k_(n-1), 1]``."""
        return np.append(self.tuning.gains, 1.0)

    def system(self, prefix: str = "") -> LinearSystem:
        """Realisation with inputs ``(e, u_applied)``, outputs ``(u, e1_hat, ..., z)``."""
        F, ell, b = self.observer_matrices()
        m = self.n + 1
        cu = -self.law_gains() / self.beta
        return LinearSystem(
            F,
            np.column_stack([ell, b * self.beta]),
            np.vstack([cu, np.eye(m)]),
            np.zeros((m + 1, 2)),
            ("e", "u_applied"),
            ("u",) + tuple(prefix + s for s in self.estimate_names()),
            tuple(f"{prefix}x{k}_hat" for k in range(1, m + 1)),
            name=f"{prefix}leso_adrc",
        )

    def _classical(self):
        """``(N, D)`` with ``beta u = (N / D) e`` (module docstring), exact polynomial algebra."""
        n = self.n
        p_o, p_c = self.tuning.p_o, self.tuning.p_c
        k = self.tuning.gains
        R = np.zeros(1)
        for j in range(1, n + 1):  # s * k_(j-1) P_j
            R = np.polyadd(R, k[j - 1] * np.append(p_o[:j], 0.0))
        R = np.polyadd(R, [-p_o[-1]])
        G = p_c.copy()
        G[0] = 0.0
        sn = np.zeros(n + 1)
        sn[0] = 1.0
        num = np.polysub(np.polymul(R, sn), np.polymul(G, p_o))
        # the s^(n+1) .. s^(2n) terms cancel exactly (the controller is strictly proper)
        num = np.asarray(num[-(n + 1) :], dtype=float)
        den = np.polyadd(p_o, R)
        den[-1] = 0.0  # p_o(0) + R(0) = l_(n+1) - l_(n+1): an integrator, exactly
        return num, den

    def e_to_u(self) -> Polynomial:
        """``u = H(s) e`` with ``u_applied = u``: strictly proper, order n + 1, monic den."""
        num, den = self._classical()
        return Polynomial(num / self.beta, den)

    def C(self) -> Polynomial:
        """Classical controller in the paper's sign, ``beta u = -C(s) e``."""
        num, den = self._classical()
        return Polynomial(-num, den)

    def closed_loop_polynomial(self) -> np.ndarray:
        """Characteristic polynomial on the nominal chain, ``p_o p_c`` (separation)."""
        return np.polymul(self.tuning.p_o, self.tuning.p_c)

    def e_xi(self) -> Polynomial:
        """Tracking-error sensitivity ``e/xi = (p_o + R) / (p_o p_c)`` on the nominal chain."""
        _, den = self._classical()
        return Polynomial(den, self.closed_loop_polynomial())

    def z_xi(self) -> Polynomial:
        """Disturbance-estimate sensitivity ``z/xi = l_(n+1) / p_o``."""
        return Polynomial(np.array([self.tuning.p_o[-1]]), self.tuning.p_o.copy())
