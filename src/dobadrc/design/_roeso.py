"""Reduced-order extended state observer (ROESO) and ROESO-ADRC (paper section II-A).

Plant in tracking-error form (eq 2)::

    e^(n) = beta * u + xi(t)          e = y - y*, u = input error, xi = total disturbance

The observer estimates the unmeasured ``w = (e_2, ..., e_n, xi)`` (``e_k = e^(k-1)``) with
innovation ``de/dt - e_2^`` (eq 3; for n = 1 the innovation is ``de/dt - beta u - z``).  The
change of variables ``eta = w^ - l e``, ``l = (lambda_{n-1}, ..., lambda_0)``, removes ``de/dt``::

    eta' = (A_w - l e_1') eta + (A_w l - lambda_{n-1} l) e + (b - l [n == 1]) beta u_applied
    w^   = eta + l e

with ``A_w`` the shift matrix and ``b`` the unit vector of the ``e_n`` row.  Its error
polynomial is ``p_o(s)`` (eq 5) and its disturbance estimate is exactly
``z = L(s) (s^n e - beta u)``, ``L = lambda_0 / p_o`` (eq 11-12).

ROESO-ADRC adds the control law of eq 7::

    beta u = -(gamma_{n-1} e_n^ + ... + gamma_1 e_2^ + gamma_0 e + z)

Block diagram (the observer reads the *applied* input, so an input limit keeps it consistent)::

            +---------------------- u_applied ----------------------+
            |                                                        |
    e ----->+--> [ ROESO: eta' = ..., w^ = eta + l e ] -- w^ --> [ law eq 7 ] --> u (command)
"""

from __future__ import annotations

import numpy as np

from .._validation import check_nonzero, check_order
from ._linear import LinearSystem, Polynomial
from ._polynomials import Tuning, tuning_from_paper

__all__ = ["ReducedOrderESO", "ROESOADRC", "roeso_matrices"]


def roeso_matrices(n: int, lambdas: np.ndarray):
    """Matrices of the e-driven reduced-order ESO in ``eta`` coordinates.

    Parameters
    ----------
    n : int
        Plant order.
    lambdas : numpy.ndarray
        ``[lambda_0, ..., lambda_{n-1}]``.

    Returns
    -------
    F, g_e, g_bu, ell : numpy.ndarray
        ``eta' = F eta + g_e e + g_bu (beta u)``, ``w^ = eta + ell e``.
    """
    ell = np.asarray(lambdas, dtype=float)[::-1].copy()  # (lambda_{n-1}, ..., lambda_0)
    A_w = np.eye(n, k=1)
    F = A_w - np.outer(ell, np.eye(n)[0])
    g_e = A_w @ ell - ell * ell[0]
    b = np.zeros(n)
    if n >= 2:
        b[n - 2] = 1.0
    else:
        b = b - ell  # n = 1: the innovation de/dt - beta u - z carries u
    return F, g_e, b, ell


def check_tuning(tuning, n: int) -> None:
    """Raise ``ValueError`` unless ``tuning`` is a :class:`Tuning` of order ``n``."""
    if not isinstance(tuning, Tuning):
        raise ValueError(f"tuning must be a dobadrc.design.Tuning (got {type(tuning).__name__})")
    if tuning.n != n:
        raise ValueError(f"tuning has order {tuning.n}, but n = {n}")


class _ChannelDesign:
    """Shared parts of the SISO designs: order, input gain, tuning and the paper's formulas."""

    def __init__(self, beta: float, tuning: Tuning):
        self.n = tuning.n
        self.beta = check_nonzero(beta, "beta")
        self.tuning = tuning

    def with_beta(self, beta: float):
        """The same design for another input gain ``beta`` (eq 35's scaled controllers)."""
        return type(self)(self.n, beta, self.tuning)

    @classmethod
    def from_paper(cls, n, beta, wn, zeta, eps, eps_on="observer"):
        """Built from the paper's ``(wn, zeta, eps)`` (eq 16-17, :func:`tuning_from_paper`)."""
        return cls(n, beta, tuning_from_paper(n, wn, zeta, eps=eps, eps_on=eps_on))

    def __repr__(self) -> str:
        return (
            f"{type(self).__name__}(n={self.n}, beta={self.beta:g}, "
            f"p_o={np.round(self.tuning.p_o, 6)}, p_c={np.round(self.tuning.p_c, 6)})"
        )

    def e_to_u(self) -> Polynomial:
        """``u = H(s) e`` with ``u_applied = u`` (the loop's sign): ``H = -C / beta``, monic
        denominator (schemes with a classical form ``C``, eq 10)."""
        c = self.C()
        lead = c.den[0]
        return Polynomial(-c.num / (self.beta * lead), c.den / lead)

    # --- polynomials -------------------------------------------------------------------------
    @property
    def lambdas(self) -> np.ndarray:
        """Observer gains ``[lambda_0, ..., lambda_{n-1}]`` (eq 3, 5)."""
        return self.tuning.lambdas

    @property
    def gammas(self) -> np.ndarray:
        """Controller gains ``[gamma_0, ..., gamma_{n-1}]`` (eq 7)."""
        return self.tuning.gammas

    @property
    def kappas(self) -> np.ndarray:
        """Coefficients ``[kappa_0, ..., kappa_{2n-1}]`` of ``p_o p_c`` (eq 9)."""
        return np.polymul(self.tuning.p_o, self.tuning.p_c)[:0:-1].copy()

    def L(self) -> Polynomial:
        """Disturbance-estimate sensitivity ``L(s) = lambda_0 / p_o(s)`` (eq 12): ``z / xi``."""
        return Polynomial(np.array([self.lambdas[0]]), self.tuning.p_o.copy())

    def one_minus_L(self) -> Polynomial:
        """Disturbance-estimation-error sensitivity ``1 - L`` (eq 6, last line)."""
        num = self.tuning.p_o.copy()
        num[-1] = 0.0
        return Polynomial(num, self.tuning.p_o.copy())

    def roeso_e_xi(self) -> Polynomial:
        """ROESO-ADRC ``e/xi`` of eq 8: ``(s^2n + ... + kappa_{n+1} s) / (p_o p_c)``."""
        cl = np.polymul(self.tuning.p_o, self.tuning.p_c)
        return Polynomial(np.append(cl[: self.n], 0.0), cl)  # s (s^(n-1) + ... + kappa_{n+1})

    def classical_roeso_C(self) -> Polynomial:
        """Eq 10: ``C(s) = (kappa_n s^n + ... + kappa_0) / (s^n + ... + kappa_{n+1} s)``.

        Convention: ``beta u = -C(s) e`` when ``u_applied = u``.
        """
        cl = np.polymul(self.tuning.p_o, self.tuning.p_c)
        return Polynomial(cl[self.n :].copy(), np.append(cl[: self.n], 0.0))


class ReducedOrderESO(_ChannelDesign):
    """The reduced-order extended state observer of eq 3, driven by ``e`` and ``u_applied``.

    Parameters
    ----------
    n : int
        Plant order (>= 1); must equal the degree of ``tuning.p_o``.
    beta : float
        Known input gain ``beta`` of eq 2 (nonzero).
    tuning : Tuning
        Only ``p_o`` is used.

    Notes
    -----
    Outputs are ``e2_hat, ..., en_hat, z`` (estimates of ``e^(1), ..., e^(n-1)`` and ``xi``).
    """

    def __init__(self, n: int, beta: float, tuning: Tuning):
        check_tuning(tuning, check_order(n, "n"))
        super().__init__(beta, tuning)

    def estimate_names(self) -> tuple[str, ...]:
        """``("e2_hat", ..., "en_hat", "z")``."""
        return tuple(f"e{k}_hat" for k in range(2, self.n + 1)) + ("z",)

    def system(self, prefix: str = "") -> LinearSystem:
        """Realisation with inputs ``(e, u_applied)`` and the estimates as outputs."""
        F, g_e, g_bu, ell = roeso_matrices(self.n, self.lambdas)
        B = np.column_stack([g_e, g_bu * self.beta])
        D = np.column_stack([ell, np.zeros(self.n)])
        names = tuple(prefix + s for s in self.estimate_names())
        return LinearSystem(
            F,
            B,
            np.eye(self.n),
            D,
            ("e", "u_applied"),
            names,
            tuple(f"{prefix}eta{k}" for k in range(1, self.n + 1)),
            name=f"{prefix}roeso",
        )


class ROESOADRC(ReducedOrderESO):
    """ROESO-ADRC: reduced-order ESO plus the estimated-state feedback of eq 7.

    Parameters
    ----------
    n : int
        Plant order (>= 1).
    beta : float
        Input gain of eq 2 (nonzero), in output units per input unit per s^n.
    tuning : Tuning
        Observer polynomial ``p_o`` and controller polynomial ``p_c``.

    Notes
    -----
    State-space outputs: ``u`` (command), ``e2_hat .. en_hat``, ``z``.  With ``u_applied = u``
    the controller is the single transfer function of eq 10, ``beta u = -C(s) e``; on the
    nominal chain the closed loop has characteristic polynomial ``p_o p_c`` (eq 9) and
    ``e/xi`` of eq 8.  It depends on ``p_o`` and ``p_c`` only through their product.

    Examples
    --------
    >>> from dobadrc.design import tuning_from_paper
    >>> c = ROESOADRC(1, 2.0, tuning_from_paper(1, 1.0, 1.0, eps=0.5))
    >>> c.C().num, c.C().den     # a PI controller: (3 s + 2) / s
    (array([3., 2.]), array([1., 0.]))
    """

    scheme = "roeso_adrc"

    def law_gains(self):
        """``(k_e, k_w)`` with ``beta u = k_e e + k_w . w^`` (eq 7)."""
        g = np.append(self.gammas[1:], 1.0)  # weights of (e2^, ..., en^, z)
        return -self.gammas[0], -g

    def system(self, prefix: str = "") -> LinearSystem:
        """Realisation with inputs ``(e, u_applied)``, outputs ``(u, e2_hat, ..., z)``."""
        obs = ReducedOrderESO.system(self, prefix)
        k_e, k_w = self.law_gains()
        cu = (k_w @ obs.C) / self.beta
        du = (np.array([k_e, 0.0]) + k_w @ obs.D) / self.beta
        return LinearSystem(
            obs.A,
            obs.B,
            np.vstack([cu, obs.C]),
            np.vstack([du, obs.D]),
            obs.inputs,
            ("u",) + obs.outputs,
            obs.states,
            name=f"{prefix}roeso_adrc",
        )

    def C(self) -> Polynomial:
        """Classical controller of eq 10, ``beta u = -C(s) e``, from the paper's kappas."""
        return self.classical_roeso_C()

    def closed_loop_polynomial(self) -> np.ndarray:
        """Characteristic polynomial of the loop on the nominal chain, ``p_o p_c`` (eq 9)."""
        return np.polymul(self.tuning.p_o, self.tuning.p_c)

    def e_xi(self) -> Polynomial:
        """Tracking-error sensitivity ``e/xi`` on the nominal chain (eq 8)."""
        return self.roeso_e_xi()

    def z_xi(self) -> Polynomial:
        """Disturbance-estimate sensitivity ``z/xi = L`` (eq 12)."""
        return self.L()
