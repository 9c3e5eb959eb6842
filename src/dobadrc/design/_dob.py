"""Disturbance observer (DO, eq 11-12) and the DOB+ADRC scheme (eq 13-15, Fig. 1).

The DO estimates the total disturbance as ``z = L(s) (s^n e - beta u)`` with
``L(s) = lambda_0 / p_o(s)``; its realisation is the reduced-order ESO (whose disturbance
estimate is exactly that filter), so ``L(s) s^n`` is never differentiated.

DOB+ADRC (Fig. 1)::

                 +--------------------------- u_applied -----------------------------+
                 |                                                                    |
    e --+------> [ DO ] -- z_DO --(/beta)--+                                           |
        |                                  |                                           |
        |        u_applied + z_DO/beta = v |                                           |
        +------> [ ROESO-ADRC for the injected plant ] -- v --(+)--(-z_DO/beta)--> u (command)

The inner ROESO-ADRC is designed for the injected plant ``e^(n) = beta v + (xi - z)`` (eq 13)
and its observer reads ``v`` (not ``u``): feeding it ``u`` makes both estimates equal
``L xi`` and loses constant-disturbance rejection (``inner_observer_input="u"`` reproduces that
mistake on purpose).  Both observers use the same ``p_o``.
"""

from __future__ import annotations

import numpy as np

from .._validation import check_order
from ._linear import LinearSystem, Polynomial
from ._polynomials import Tuning
from ._roeso import ROESOADRC, ReducedOrderESO, _ChannelDesign, check_tuning

__all__ = ["DisturbanceObserver", "DOBADRC", "compose_dob_adrc"]


class DisturbanceObserver(ReducedOrderESO):
    """The disturbance observer of eq 11: ``z = L(s) (s^n e - beta u_applied)``.

    Parameters
    ----------
    n : int
        Plant order (>= 1).
    beta : float
        Nominal input gain (nonzero).
    tuning : Tuning
        Only ``p_o`` is used: ``L(s) = lambda_0 / p_o(s)`` (eq 12).
    """

    def system(self, prefix: str = "") -> LinearSystem:
        """Realisation with inputs ``(e, u_applied)`` and the single output ``z``."""
        obs = ReducedOrderESO.system(self, prefix)
        return LinearSystem(
            obs.A,
            obs.B,
            obs.C[-1:],
            obs.D[-1:],
            obs.inputs,
            (prefix + "z",),
            obs.states,
            name=f"{prefix}do",
        )

    def z_xi(self) -> Polynomial:
        """``z/xi = L(s)`` on the nominal chain (eq 12)."""
        return self.L()


def compose_dob_adrc(
    d: LinearSystem, r: LinearSystem, beta: float, *, wiring: str = "v", prefix: str = ""
) -> LinearSystem:
    """Wire a DO and an inner ROESO-ADRC into DOB+ADRC (Fig. 1).

    ``d``: inputs ``(e, u_applied)``, output ``z``; ``r``: inputs ``(e, v_applied)``, outputs
    ``u`` first and its disturbance estimate last.  The inner observer reads
    ``u_applied + z/beta`` (``wiring="v"``) or ``u_applied`` (``"u"``, the pitfall); the
    command is ``u = v - z/beta``.  Pure matrix algebra, so it serves continuous (``A``) and
    discrete (``Phi``) realisations alike.
    """
    b = beta
    n1, n2 = d.nstates, r.nstates
    cz, dz = d.C[0], d.D[0]  # z = cz x1 + dz [e, u_app]
    if wiring == "v":
        v_x1, v_w = cz / b, dz / b + np.array([0.0, 1.0])
    else:
        v_x1, v_w = np.zeros(n1), np.array([0.0, 1.0])
    B2e, B2v = r.B[:, 0], r.B[:, 1]
    A = np.block([[d.A, np.zeros((n1, n2))], [np.outer(B2v, v_x1), r.A]])
    B = np.vstack([d.B, np.outer(B2e, [1.0, 0.0]) + np.outer(B2v, v_w)])

    def inner_out(k):
        c = np.concatenate([r.D[k, 1] * v_x1, r.C[k]])
        dd = np.array([r.D[k, 0], 0.0]) + r.D[k, 1] * v_w
        return c, dd

    cv, dv = inner_out(r.index("u"))
    czeta, dzeta = inner_out(len(r.outputs) - 1)
    cz_full = np.concatenate([cz, np.zeros(n2)])
    C = np.vstack([cv - cz_full / b, cz_full, czeta])
    D = np.vstack([dv - dz / b, dz, dzeta])
    return LinearSystem(
        A,
        B,
        C,
        D,
        ("e", "u_applied"),
        ("u", prefix + "z_do", prefix + "zeta_hat"),
        d.states + r.states,
        name=f"{prefix}dob_adrc",
    )


class DOBADRC(_ChannelDesign):
    """DOB+ADRC: a DO whose feedback controller is a ROESO-ADRC (eq 13-15, Fig. 1).

    Parameters
    ----------
    n : int
        Plant order (>= 1).
    beta : float
        Input gain of eq 2 (nonzero).
    tuning : Tuning
        ``p_o`` for both observers (DO and inner ROESO), ``p_c`` for the inner control law.
    inner_observer_input : {"v", "u"}
        What the inner observer reads: ``"v"`` (correct, SPEC section 1) or ``"u"`` (the wiring
        pitfall, kept for demonstration and tests).

    Notes
    -----
    State-space inputs ``(e, u_applied)``; outputs ``u`` (command), ``z_do`` (DO estimate,
    ``L xi``), ``zeta_hat`` (inner estimate, ``L (1 - L) xi``, eq 14).  On the nominal chain
    ``e/xi = (1 - L) * (eq 8)`` and the characteristic polynomial is ``p_o^2 p_c``.
    The inner observer reads ``u_applied + z_do/beta``, which equals ``v`` without limits
    and keeps it consistent when an actuator limit acts.
    """

    scheme = "dob_adrc"

    def __init__(self, n: int, beta: float, tuning: Tuning, inner_observer_input: str = "v"):
        check_tuning(tuning, check_order(n, "n"))
        if inner_observer_input not in ("v", "u"):
            raise ValueError(
                f"inner_observer_input must be 'v' or 'u' (got {inner_observer_input!r})"
            )
        super().__init__(beta, tuning)
        self.inner_observer_input = inner_observer_input
        self.do = DisturbanceObserver(n, beta, tuning)
        self.inner = ROESOADRC(n, beta, tuning)

    def __repr__(self) -> str:
        base = super().__repr__()[:-1]
        return f"{base}, inner_observer_input={self.inner_observer_input!r})"

    def with_beta(self, beta: float) -> DOBADRC:
        """The same design (wiring included) for another input gain ``beta``."""
        return DOBADRC(self.n, beta, self.tuning, self.inner_observer_input)

    def system(self, prefix: str = "") -> LinearSystem:
        """Realisation with inputs ``(e, u_applied)``, outputs ``(u, z_do, zeta_hat)``."""
        return compose_dob_adrc(
            self.do.system(prefix + "do_"),
            self.inner.system(prefix + "in_"),
            self.beta,
            wiring=self.inner_observer_input,
            prefix=prefix,
        )

    def estimate_names(self) -> tuple[str, ...]:
        """``("z_do", "zeta_hat")``."""
        return ("z_do", "zeta_hat")

    def C(self) -> Polynomial:
        """Whole controller as one transfer function, ``beta u = -C(s) e``.

        With ``p_o p_c = s^n D(s) + N(s)`` the eq 10 split (so ``C_ROESO = N/D``), the scheme is
        ``C(s) = (p_o N + lambda_0 s^n D) / ((p_o - lambda_0) D)``: biproper, order 2n, with a
        double integrator (``D(0) = 0`` and ``p_o(0) - lambda_0 = 0``).  Valid for
        ``inner_observer_input="v"``.
        """
        c = self.classical_roeso_C()
        p_o = self.tuning.p_o
        sn = np.zeros(self.n + 1)
        sn[0] = 1.0
        num = np.polyadd(np.polymul(p_o, c.num), self.lambdas[0] * np.polymul(sn, c.den))
        den = np.polymul(self.one_minus_L().num, c.den)
        return Polynomial(num, den)

    def closed_loop_polynomial(self) -> np.ndarray:
        """Characteristic polynomial on the nominal chain, ``p_o^2 p_c``."""
        return np.polymul(self.tuning.p_o, np.polymul(self.tuning.p_o, self.tuning.p_c))

    def e_xi(self) -> Polynomial:
        """``e/xi = (1 - L) * (eq 8)`` on the nominal chain."""
        return self.one_minus_L() * self.roeso_e_xi()

    def z_xi(self) -> Polynomial:
        """DO estimate ``z_do / xi = L`` (eq 12)."""
        return self.L()

    def zeta_hat_xi(self) -> Polynomial:
        """Inner estimate ``zeta^/xi = L (1 - L)`` (eq 14)."""
        return self.L() * self.one_minus_L()

    def residual_xi(self) -> Polynomial:
        """Residual disturbance ``(xi - z_do - zeta^)/xi = (1 - L)^2`` (eq 15)."""
        return self.one_minus_L() * self.one_minus_L()
