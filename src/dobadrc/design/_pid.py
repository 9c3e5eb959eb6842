"""PID with a first-order derivative filter (parallel form): the controller engineers run today.

Control law, in the sign convention of every dobadrc controller (``e = y - r``, ``u`` the
command added to the feedforward)::

    u = -( kp e + ki/s e + kd s / (tf s + 1) e )                  (u_applied = u)

Realisation with inputs ``(e, u_applied)`` (states ``i_term`` and, when ``kd != 0``, the
filtered error ``e_f``)::

    i_term' = ki e + k_aw (u - u_applied)        back-calculation anti-windup (k_aw >= 0)
    e_f'    = (e - e_f) / tf
    u       = -(kp e + i_term + (kd / tf) (e - e_f))

so with ``u_applied = u`` the anti-windup term vanishes and the classical form above holds.

Block diagram::

    e --+--> [ kp ] ------------------------+
        +--> [ ki/s  (+ k_aw (u - u_app)) ] -(+)--> (-1) --> u (command)
        +--> [ kd s / (tf s + 1) ] ---------+

Pole placement on the nominal chain ``e^(n) = beta u`` (:meth:`PID.from_poles`): n = 1 gives
a PI (2 poles), n = 2 a filtered PID (4 poles, ``tf`` included).  Placing the poles of
``p_o p_c`` reproduces the ROESO-ADRC loop exactly (eq 10 is a PI for n = 1 and a filtered
PID for n = 2), so the difference between them is in what the classical form hides: the
anti-windup behaviour under limits and the sampled-data realisation.
"""

from __future__ import annotations

import math

import numpy as np

from .._validation import check_nonzero, check_order
from ._linear import LinearSystem, Polynomial
from ._polynomials import Tuning, polynomial_from_poles, tuning_from_paper

__all__ = ["PID"]


def _gain(x, name: str) -> float:
    if isinstance(x, bool) or not isinstance(x, (int, float, np.floating, np.integer)):
        raise ValueError(f"{name} must be a finite number (got {x!r})")
    v = float(x)
    if not math.isfinite(v):
        raise ValueError(f"{name} must be a finite number (got {x!r})")
    return v


class PID:
    """Parallel PID with a first-order derivative filter and back-calculation anti-windup.

    Parameters
    ----------
    n : int
        Order of the chain ``e^(n) = beta u + xi`` the loop assumes (it sets the reference
        feedforward ``r^(n) / beta`` and the nominal loop of the analysis).
    beta : float
        Input gain of that chain (nonzero); :meth:`with_beta` rescales the gains by it.
    kp, ki, kd : float
        Proportional [input/output], integral [input/(output s)] and derivative
        [input s/output] gains.
    tf : float
        Derivative filter time constant [s], > 0 when ``kd != 0`` (ignored otherwise).
    anti_windup : float or "auto"
        Back-calculation gain ``k_aw`` [1/s] >= 0 (0: none); ``"auto"``: Astrom's tracking
        time ``T_t = sqrt(T_i T_d)`` (``T_i`` for a PI), ``k_aw = 1 / T_t``.  The
        pole-placement constructors (:meth:`from_poles`, :meth:`from_tuning`,
        :meth:`from_paper`, so every PID a :class:`~dobadrc.loop.Channel` builds)
        default to ``"auto"``; direct gains default to 0 (none).

    Examples
    --------
    >>> c = PID.from_poles(1, 2.0, [-1.0, -2.0])     # s^2 + 2 kp s + 2 ki = (s + 1)(s + 2)
    >>> c.kp, c.ki
    (1.5, 1.0)
    """

    scheme = "pid"

    def __init__(self, n, beta, kp, ki=0.0, kd=0.0, tf=0.0, anti_windup=0.0):
        self.n = check_order(n, "n")
        self.beta = check_nonzero(beta, "beta")
        self.kp = _gain(kp, "kp")
        self.ki = _gain(ki, "ki")
        self.kd = _gain(kd, "kd")
        self.tf = _gain(tf, "tf")
        if self.kd != 0.0 and not self.tf > 0.0:
            raise ValueError(f"tf must be > 0 when kd != 0 (got tf={tf!r}); s kd is improper")
        if self.tf < 0.0:
            raise ValueError(f"tf must be >= 0 (got {tf!r})")
        if anti_windup == "auto":
            self.anti_windup = self._auto_tracking_gain()
        else:
            self.anti_windup = _gain(anti_windup, "anti_windup")
            if self.anti_windup < 0.0:
                raise ValueError(f"anti_windup must be >= 0 (got {anti_windup!r})")

    def _auto_tracking_gain(self) -> float:
        if self.ki == 0.0 or self.kp == 0.0:
            return 0.0
        ti = self.kp / self.ki
        td = self.kd / self.kp
        tt = math.sqrt(ti * td) if ti * td > 0.0 else abs(ti)
        return 1.0 / tt

    def __repr__(self) -> str:
        return (
            f"PID(n={self.n}, beta={self.beta:g}, kp={self.kp:.6g}, ki={self.ki:.6g}, "
            f"kd={self.kd:.6g}, tf={self.tf:.6g}, anti_windup={self.anti_windup:.6g})"
        )

    # --- construction ------------------------------------------------------------------------
    @classmethod
    def from_poles(cls, n: int, beta: float, poles, anti_windup="auto") -> PID:
        """Place the closed-loop poles on the nominal chain ``e^(n) = beta u``.

        n = 1: PI, two poles: ``s^2 + beta kp s + beta ki``.  n = 2: filtered PID, four poles:
        ``s^4 + s^3/tf + beta (kp + kd/tf) s^2 + beta (kp/tf + ki) s + beta ki/tf``.
        """
        n = check_order(n, "n")
        beta = check_nonzero(beta, "beta")
        a = polynomial_from_poles(poles, "PID poles")
        return cls._from_polynomial(n, beta, a, anti_windup)

    @classmethod
    def _from_polynomial(cls, n, beta, a, anti_windup) -> PID:
        if n == 1:
            if a.size != 3:
                raise ValueError(f"a PI on a first-order chain places 2 poles (got {a.size - 1})")
            return cls(1, beta, a[1] / beta, a[2] / beta, anti_windup=anti_windup)
        if n == 2:
            if a.size != 5:
                raise ValueError(f"a PID on a second-order chain places 4 poles (got {a.size - 1})")
            _, a3, a2, a1, a0 = a
            tf = 1.0 / a3
            ki = a0 * tf / beta
            kp = a1 * tf / beta - ki * tf
            kd = a2 * tf / beta - kp * tf
            return cls(2, beta, kp, ki, kd, tf, anti_windup)
        raise ValueError(f"PID pole placement exists for n = 1 or 2 only (got n = {n})")

    @classmethod
    def from_tuning(cls, n: int, beta: float, tuning: Tuning, anti_windup="auto") -> PID:
        """Place the poles of ``p_o p_c``: the loop of ROESO-ADRC with the same tuning."""
        if not isinstance(tuning, Tuning) or tuning.n != check_order(n, "n"):
            raise ValueError(f"PID.from_tuning needs a Tuning of order {n}")
        a = np.polymul(tuning.p_o, tuning.p_c)
        return cls._from_polynomial(n, check_nonzero(beta, "beta"), a, anti_windup)

    @classmethod
    def from_paper(cls, n, beta, wn, zeta, eps, eps_on="observer", anti_windup="auto") -> PID:
        """Poles of the paper's ``p_o p_c`` from ``(wn, zeta, eps)`` (eq 16-17)."""
        return cls.from_tuning(
            n, beta, tuning_from_paper(n, wn, zeta, eps=eps, eps_on=eps_on), anti_windup
        )

    def with_beta(self, beta: float) -> PID:
        """The gains rescaled so that ``beta * gains`` is unchanged (eq 35's scaling)."""
        s = self.beta / check_nonzero(beta, "beta")
        return PID(self.n, beta, self.kp * s, self.ki * s, self.kd * s, self.tf, self.anti_windup)

    # --- realisation and classical form ------------------------------------------------------
    def estimate_names(self) -> tuple[str, ...]:
        """``("i_term",)``: the integral term, in input units."""
        return ("i_term",)

    def system(self, prefix: str = "") -> LinearSystem:
        """Realisation with inputs ``(e, u_applied)``, outputs ``(u, i_term)``."""
        has_d = self.kd != 0.0
        cu = np.array([-1.0, self.kd / self.tf]) if has_d else np.array([-1.0])
        du = -(self.kp + (self.kd / self.tf if has_d else 0.0))
        kaw = self.anti_windup
        m = cu.size
        A = np.zeros((m, m))
        B = np.zeros((m, 2))
        A[0] = kaw * cu  # i_term' = ki e + k_aw (u - u_applied)
        B[0] = [self.ki + kaw * du, -kaw]
        if has_d:
            A[1, 1] = -1.0 / self.tf
            B[1, 0] = 1.0 / self.tf
        C = np.vstack([cu, np.eye(m)[0]])
        D = np.array([[du, 0.0], [0.0, 0.0]])
        states = (f"{prefix}i_term",) + ((f"{prefix}e_f",) if has_d else ())
        return LinearSystem(
            A, B, C, D, ("e", "u_applied"), ("u", prefix + "i_term"), states, name=f"{prefix}pid"
        )

    def C(self) -> Polynomial:
        """``kp + ki/s + kd s/(tf s + 1)`` (so ``u = -C(s) e``), monic denominator."""
        if self.kd == 0.0:
            return Polynomial(np.array([self.kp, self.ki]), np.array([1.0, 0.0]))
        t = self.tf
        num = np.array([self.kp * t + self.kd, self.kp + self.ki * t, self.ki]) / t
        return Polynomial(num, np.array([1.0, 1.0 / t, 0.0]))

    def e_to_u(self) -> Polynomial:
        """``u = H(s) e`` with ``u_applied = u``: ``H = -C``."""
        c = self.C()
        return Polynomial(-c.num, c.den)

    def closed_loop_polynomial(self) -> np.ndarray:
        """``s^n den(C) + beta num(C)`` on the nominal chain (monic)."""
        c = self.C()
        sn = np.zeros(self.n + 1)
        sn[0] = 1.0
        return np.polyadd(np.polymul(sn, c.den), self.beta * c.num)

    def e_xi(self) -> Polynomial:
        """``e/xi = den(C) / closed_loop_polynomial`` on the nominal chain."""
        return Polynomial(self.C().den.copy(), self.closed_loop_polynomial())
