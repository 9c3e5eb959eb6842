"""Sampled-data controllers: discretisation of the continuous designs, direct discrete design,
and a per-sample controller object with input limits.

Timing convention (every discrete controller here), at sample ``t_k = k Ts``::

    read e_k                                    (the measured error at t_k)
    u_cmd,k = C x_k + D [e_k; u_app,k]          (u_app,k = limited u_cmd,k; the algebraic
                                                 loop through D is solved exactly)
    x_{k+1} = Phi x_k + Gamma [e_k; u_app,k]    (observers read the *applied* input)

and ``u_app,k`` is held (zero-order hold) until ``t_{k+1}``.  With ``delay=True`` the command
computed at ``t_k`` is applied at ``t_{k+1}`` (one sample of computational delay); the
observers then read the input actually applied during ``[t_k, t_{k+1})``.

Methods (:func:`discretize`):

* ``"zoh"``: both inputs held over the sample (exact for held ``e`` and ``u``);
* ``"tustin"``: bilinear, optionally prewarped at ``prewarp`` rad/s;
* ``"euler"``: forward Euler ``Phi = I + Ts A``;
* ``"direct"`` (:func:`direct_design`): a z-domain ROESO-ADRC / DOB+ADRC on the exactly
  discretised chain, observer and controller poles mapped as ``z = exp(s Ts)``, in
  current-observer form (``D`` feeds ``e_k`` through).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.signal import cont2discrete

from .._validation import check_positive
from .dob import compose_dob_adrc
from .linear import LinearSystem
from .polynomials import Tuning
from .sample_step import sample_bounds, sample_step, solve_limited

__all__ = [
    "DISCRETIZATIONS",
    "DiscreteController",
    "DiscreteSystem",
    "chain_zoh",
    "direct_design",
    "discretize",
    "discretize_controller",
    "solve_limited",
]

DISCRETIZATIONS = ("zoh", "tustin", "euler", "direct")


@dataclass(frozen=True)
class DiscreteSystem:
    """``x+ = Phi x + Gamma w``, ``y = C x + D w`` with named signals; sample time Ts [s]."""

    Phi: np.ndarray
    Gamma: np.ndarray
    C: np.ndarray
    D: np.ndarray
    Ts: float
    inputs: tuple
    outputs: tuple
    name: str = "sys_d"

    @property
    def nstates(self) -> int:
        """Number of states."""
        return self.Phi.shape[0]

    def index(self, name: str) -> int:
        """Position of a named output."""
        return self.outputs.index(name)

    def to_control(self):
        """As ``control.StateSpace(..., dt=Ts)`` with the signal names."""
        import control

        return control.ss(
            self.Phi,
            self.Gamma,
            self.C,
            self.D,
            self.Ts,
            inputs=list(self.inputs),
            outputs=list(self.outputs),
            name=self.name,
        )

    def frequency_response(self, omega) -> np.ndarray:
        """``C (z I - Phi)^-1 Gamma + D`` at ``z = exp(j w Ts)``, shape (len(omega), ny, nw)."""
        omega = np.atleast_1d(np.asarray(omega, dtype=float))
        eye = np.eye(self.nstates)
        out = np.empty((omega.size, len(self.outputs), len(self.inputs)), dtype=complex)
        for k, w in enumerate(omega):
            z = np.exp(1j * w * self.Ts)
            out[k] = self.C @ np.linalg.solve(z * eye - self.Phi, self.Gamma) + self.D
        return out


def _check_ts(Ts) -> float:
    return check_positive(Ts, "Ts (sample time)")


def discretize(
    sys: LinearSystem, Ts: float, method: str = "zoh", prewarp: float | None = None
) -> DiscreteSystem:
    """Discretise a continuous :class:`LinearSystem` (all inputs treated alike).

    Parameters
    ----------
    sys : LinearSystem
    Ts : float
        Sample time [s].
    method : {"zoh", "tustin", "euler"}
    prewarp : float, optional
        Tustin only: frequency [rad/s] where the discrete response matches exactly,
        ``s = (w0 / tan(w0 Ts / 2)) (z - 1)/(z + 1)``; must satisfy ``w0 Ts < pi``.

    Returns
    -------
    DiscreteSystem
    """
    Ts = _check_ts(Ts)
    if method not in ("zoh", "tustin", "euler"):
        raise ValueError(
            f"method must be one of zoh, tustin, euler (got {method!r}); "
            "use direct_design for 'direct'"
        )
    if prewarp is not None and method != "tustin":
        raise ValueError("prewarp applies to the tustin method only")
    A, B, C, D = sys.A, sys.B, sys.C, sys.D
    if method == "euler":
        Phi, Gam, Cd, Dd = np.eye(A.shape[0]) + Ts * A, Ts * B, C, D
    else:
        T_eff = Ts
        if method == "tustin" and prewarp is not None:
            w0 = check_positive(prewarp, "prewarp")
            if w0 * Ts >= math.pi:
                raise ValueError(f"prewarp frequency must satisfy w0*Ts < pi (got {w0 * Ts:.3g})")
            T_eff = 2.0 * math.tan(w0 * Ts / 2.0) / w0
        m = "zoh" if method == "zoh" else "bilinear"
        Phi, Gam, Cd, Dd, _ = cont2discrete((A, B, C, D), T_eff, method=m)
    return DiscreteSystem(
        np.asarray(Phi),
        np.asarray(Gam),
        np.asarray(Cd),
        np.asarray(Dd),
        Ts,
        sys.inputs,
        sys.outputs,
        name=f"{sys.name}_{method}",
    )


def chain_zoh(n: int, Ts: float):
    """Exact ZOH discretisation of the chain ``e^(n) = v`` (v held): ``(Phi, gamma)``.

    ``Phi[i, j] = Ts^(j-i)/(j-i)!`` for ``j >= i``; ``gamma[i] = Ts^(n-i)/(n-i)!``.
    """
    Phi = np.zeros((n, n))
    for i in range(n):
        for j in range(i, n):
            Phi[i, j] = Ts ** (j - i) / math.factorial(j - i)
    gamma = np.array([Ts ** (n - i) / math.factorial(n - i) for i in range(n)])
    return Phi, gamma


def _mapped_roots(p: np.ndarray, Ts: float) -> np.ndarray:
    """``exp(s_i Ts)`` for the roots ``s_i`` of ``p`` (the pole map of the direct design)."""
    return np.exp(np.roots(p) * Ts)


def _ackermann(A: np.ndarray, b: np.ndarray, roots: np.ndarray) -> np.ndarray:
    """Row gain ``k`` with ``eig(A - b k) = roots`` (single input, Ackermann's formula).

    ``p(A)`` is formed as the product ``prod (A - z_i I)``, accurate when the roots cluster
    near 1 (small sample times).
    """
    n = A.shape[0]
    ctrb = np.column_stack([np.linalg.matrix_power(A, i) @ b for i in range(n)])
    pA = np.eye(n, dtype=complex)
    for z in roots:
        pA = pA @ (A - z * np.eye(n))
    en = np.zeros(n)
    en[-1] = 1.0
    return np.linalg.solve(ctrb.T, en) @ pA.real


def _discrete_roeso(n: int, beta: float, p_o: np.ndarray, p_c: np.ndarray, Ts: float):
    """Reduced-order observer and state feedback for the ZOH extended chain.

    Extended model (xi constant over a sample, entering like beta u)::

        x = (e_1, w),  w = (e_2 .. e_n, xi),  x_{k+1} = Ad x_k + bd (beta u_k)

    Partition ``x_1 = e_1`` (measured).  With ``eta = w^ - l e_1`` the current-form observer
    is ``eta_{k+1} = F eta_k + g_e e_k + g_u (beta u_k)``, ``w^_k = eta_k + l e_k``; its error
    obeys ``w~_{k+1} = (A22 - l A12) w~_k`` with poles ``exp(s_i Ts)``, ``p_o(s_i) = 0``.  The
    gains are computed in the scaled coordinates ``x_i Ts^i`` (where the chain no longer
    depends on Ts) and mapped back, which keeps small sample times well conditioned.
    """
    fact = math.factorial
    At = np.array(
        [[1.0 / fact(j - i) if j >= i else 0.0 for j in range(n + 1)] for i in range(n + 1)]
    )  # scaled extended chain
    bt = np.array([1.0 / fact(n - i) for i in range(n)] + [0.0])
    # observer in scaled coordinates, then l_i = Ts^-(i) l~_i (w_i = Ts^-i w~_i, i = 1..n)
    lt = _ackermann(At[1:, 1:].T, At[0, 1:], _mapped_roots(p_o, Ts))
    tw = Ts ** -np.arange(1.0, n + 1)
    ell = tw * lt
    # state feedback on (e_1..e_n): v~ = Ts^n beta u = -k~ x~  =>  k_i = k~_i Ts^(i - n)
    kt = _ackermann(At[:n, :n], bt[:n], _mapped_roots(p_c, Ts))
    k = kt * Ts ** (np.arange(n) - n)
    Ad, _ = chain_zoh(n + 1, Ts)
    bd = np.append(Ad[:n, n], 0.0)  # beta u enters like xi (ZOH of the same integrator)
    a11, A12 = Ad[0, 0], Ad[0, 1:]
    a21, A22 = Ad[1:, 0], Ad[1:, 1:]
    b1, B2 = bd[0], bd[1:]
    F = A22 - np.outer(ell, A12)
    g_e = F @ ell + a21 - ell * a11
    g_u = B2 - ell * b1
    return F, g_e, g_u, ell, k


def direct_design(
    scheme: str, n: int, beta: float, tuning: Tuning, Ts: float, inner_observer_input: str = "v"
) -> DiscreteSystem:
    """A discrete-time ROESO-ADRC or DOB+ADRC designed in the z-domain.

    Plant: the exactly (ZOH) discretised chain ``e^(n) = beta u + xi``.  Observer poles are
    ``exp(s Ts)`` at the roots of ``p_o``, and the state feedback on ``(e_1, ..., e_n)`` places
    ``exp(s Ts)`` at the roots of ``p_c`` (Ackermann); the disturbance estimate is cancelled
    (``beta u = -K x^ - z``, exact for a disturbance constant over the sample).  On the
    nominal discretised chain the closed-loop poles are exactly those points (ROESO-ADRC) and,
    for DOB+ADRC, those of ``p_o`` twice more.

    Parameters
    ----------
    scheme : {"roeso_adrc", "dob_adrc"}
    n : int
    beta : float
    tuning : Tuning
    Ts : float
        Sample time [s].
    inner_observer_input : {"v", "u"}
        DOB+ADRC only, as in :class:`~dobadrc.design.DOBADRC`.

    Returns
    -------
    DiscreteSystem
        Inputs ``(e, u_applied)``; outputs ``u`` and the estimates (as in continuous time).
    """
    from .roeso import check_tuning

    Ts = _check_ts(Ts)
    check_tuning(tuning, n)
    if scheme not in ("roeso_adrc", "dob_adrc"):
        raise ValueError(f"scheme must be roeso_adrc or dob_adrc (got {scheme!r})")
    F, g_e, g_u, ell, k = _discrete_roeso(n, beta, tuning.p_o, tuning.p_c, Ts)
    # observer as a system with inputs (e, u_applied): eta' = F eta + g_e e + g_u beta u
    Bo = np.column_stack([g_e, g_u * beta])
    Co = np.eye(n)  # w^ = eta + ell e
    Do = np.column_stack([ell, np.zeros(n)])
    # state feedback on x = (e_1, e_2^, ..., e_n^): beta u = -k . x - z
    kw = np.append(k[1:], 1.0)  # weights of (e2^..en^, z)
    cu = -kw @ Co / beta
    du = (np.array([-k[0], 0.0]) - kw @ Do) / beta
    est = tuple(f"e{i}_hat" for i in range(2, n + 1)) + ("z",)
    roeso = DiscreteSystem(
        F,
        Bo,
        np.vstack([cu, Co]),
        np.vstack([du, Do]),
        Ts,
        ("e", "u_applied"),
        ("u",) + est,
        name="roeso_adrc_direct",
    )
    if scheme == "roeso_adrc":
        return roeso
    lin = compose_dob_adrc(
        LinearSystem(F, Bo, Co[-1:], Do[-1:], ("e", "u_applied"), ("z",)),
        LinearSystem(roeso.Phi, roeso.Gamma, roeso.C, roeso.D, roeso.inputs, roeso.outputs),
        beta,
        inner_observer_input,
    )
    return DiscreteSystem(
        lin.A, lin.B, lin.C, lin.D, Ts, lin.inputs, lin.outputs, name="dob_adrc_direct"
    )


def discretize_controller(
    controller, Ts: float, method: str = "zoh", prewarp: float | None = None
) -> DiscreteSystem:
    """Discretise a design object as a whole (DOB+ADRC: DO and inner ADRC together).

    ``method="direct"`` redesigns it in the z-domain (:func:`direct_design`).
    """
    if method not in DISCRETIZATIONS:
        raise ValueError(
            f"discretization must be one of {', '.join(DISCRETIZATIONS)} (got {method!r})"
        )
    if method == "direct":
        return direct_design(
            controller.scheme,
            controller.n,
            controller.beta,
            controller.tuning,
            Ts,
            getattr(controller, "inner_observer_input", "v"),
        )
    return discretize(controller.system(), Ts, method, prewarp)


class DiscreteController:
    """A discrete controller stepped once per sample, with optional input limits.

    Parameters
    ----------
    system : DiscreteSystem
        Inputs ``(e, u_applied)``, first output ``u`` (the command).
    u_min, u_max : float
        Limits on the applied input ``u`` [input units]; ``-inf``/``inf`` for none.
    rate : float
        Limit on ``|u_app,k - u_app,k-1| / Ts`` [units/s]; ``inf`` for none.
    delay : bool
        One sample of computational delay (see module docstring).
    observer_input : {"applied", "command"}
        What the observers read: the applied (limited) input (default: no windup) or the
        raw command (for comparison).

    Examples
    --------
    >>> from dobadrc.design import ROESOADRC, tuning_from_bandwidth
    >>> c = ROESOADRC(2, 1.0, tuning_from_bandwidth(2, 1.0, 1.0, 0.5))
    >>> dc = DiscreteController(discretize_controller(c, 0.01, "zoh"))
    >>> bool(abs(dc.step(0.1) - dc.system.D[0, 0] * 0.1) < 1e-12)
    True
    """

    def __init__(
        self,
        system: DiscreteSystem,
        u_min=-math.inf,
        u_max=math.inf,
        rate=math.inf,
        delay=False,
        observer_input="applied",
    ):
        if system.outputs[0] != "u" or system.inputs != ("e", "u_applied"):
            raise ValueError("system must have inputs (e, u_applied) and first output u")
        if not u_min < u_max:
            raise ValueError(f"need u_min < u_max (got {u_min}, {u_max})")
        if not rate > 0:
            raise ValueError(f"rate limit must be > 0 (got {rate})")
        if observer_input not in ("applied", "command"):
            raise ValueError("observer_input must be 'applied' or 'command'")
        if system.D[0, 1] >= 1.0:
            raise ValueError(
                f"algebraic loop gain D_u = {system.D[0, 1]} >= 1 has no unique solution"
            )
        self.system = system
        self.u_min, self.u_max, self.rate = float(u_min), float(u_max), float(rate)
        self.delay = bool(delay)
        self.observer_input = observer_input
        self.reset()

    @property
    def Ts(self) -> float:
        """Sample time [s]."""
        return self.system.Ts

    def reset(self) -> None:
        """Zero state, no previous input."""
        self.x = np.zeros(self.system.nstates)
        self.u_prev = 0.0
        self.pending = 0.0

    @property
    def state(self) -> np.ndarray:
        """Controller state (a copy)."""
        return self.x.copy()

    @state.setter
    def state(self, x) -> None:
        x = np.asarray(x, dtype=float)
        if x.shape != self.x.shape:
            raise ValueError(f"state must have shape {self.x.shape}")
        self.x = x.copy()

    def bumpless(self, e0: float, u0: float) -> None:
        """Start at an operating point: a steady state that outputs ``u0`` when reading ``e0``."""
        S = self.system
        n = S.nstates
        w = np.array([e0, u0])
        M = np.vstack([S.Phi - np.eye(n), S.C[:1]])
        rhs = np.concatenate([-S.Gamma @ w, [u0 - S.D[0] @ w]])
        self.x = np.linalg.lstsq(M, rhs, rcond=None)[0]
        self.u_prev = self.pending = float(u0)

    def step(
        self, e: float, u_applied: float | None = None, u_min=-math.inf, u_max=math.inf
    ) -> float:
        """One sample: returns the command ``u_cmd,k`` and updates the state.

        ``u_applied`` overrides the applied input (e.g. measured at the actuator); otherwise it
        is the command limited to ``[u_min, u_max]`` (extra, per-sample limits such as
        ``limit - feedforward``), the object's limits and its rate limit.  The arithmetic is
        :func:`~dobadrc.design.sample_step.sample_step`, the one the engine compiles.
        """
        S = self.system
        if u_applied is not None:
            lo = hi = float(u_applied)
        else:
            lo, hi = sample_bounds(
                max(self.u_min, u_min), min(self.u_max, u_max), self.rate, self.Ts, self.u_prev, 0.0
            )
        x_next = np.empty_like(self.x)
        u_cmd, u_app, self.pending = sample_step(
            S.Phi,
            S.Gamma,
            S.C[0],
            S.D[0],
            self.x,
            x_next,
            self.x.size,
            float(e),
            lo,
            hi,
            self.pending,
            self.delay,
            self.observer_input == "command",
        )
        self.x = x_next
        self.u_prev = float(u_app)
        return float(u_cmd)
