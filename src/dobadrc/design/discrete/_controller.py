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
import warnings
from dataclasses import dataclass

import numpy as np

from ..._validation import check_positive
from ..._vocabulary import DISCRETIZATIONS, EMULATIONS
from .._linear import LinearSystem
from ._sample_step import run_samples, sample_bounds, sample_step, solve_limited

__all__ = [
    "DISCRETIZATIONS",
    "DiscreteController",
    "DiscreteSystem",
    "chain_zoh",
    "discretize",
    "solve_limited",
]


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
    sys: LinearSystem, Ts: float, method: str = "zoh", *, prewarp: float | None = None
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
    if method not in EMULATIONS:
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
        from scipy.linalg import LinAlgWarning  # lazily: scipy.linalg costs 0.3 s

        try:
            with np.errstate(over="raise", invalid="raise"), warnings.catch_warnings():
                warnings.simplefilter("error", LinAlgWarning)  # tustin's solve, near singular
                from scipy.signal import cont2discrete  # lazily: scipy.signal costs 1.4 s

                Phi, Gam, Cd, Dd, _ = cont2discrete((A, B, C, D), T_eff, method=m)
        except (FloatingPointError, LinAlgWarning):
            Phi = None
    if Phi is None or not all(np.all(np.isfinite(M)) for M in (Phi, Gam, Cd, Dd)):
        # e.g. exp(A Ts) of a controller whose poles times Ts are ~1e30: scaling and squaring
        # overflows, and no sample time makes such a controller meaningful
        rho = float(np.max(np.abs(np.linalg.eigvals(A)))) if A.size else 0.0
        big = max(float(np.max(np.abs(M), initial=0.0)) for M in (A, B, C, D))
        raise ValueError(
            f"the {method} discretisation of {sys.name} cannot be evaluated in double "
            "precision (overflow or a near-singular solve; "
            f"Ts = {Ts:g} s, controller poles up to {rho:.3g} rad/s, matrix entries up to "
            f"{big:.3g}); lower the bandwidths, beta or the sample time"
        )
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
    >>> from dobadrc.design import ROESOADRC, discretize_controller, tuning_from_paper
    >>> c = ROESOADRC(2, 1.0, tuning_from_paper(2, 1.0, 1.0, eps=0.5))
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

    def operating_point(self, e0: float, u0: float) -> np.ndarray:
        """The steady state that outputs ``u0`` when reading ``e0`` (least squares; linear
        in ``(e0, u0)``)."""
        S = self.system
        n = S.nstates
        w = np.array([e0, u0], dtype=float)
        M = np.vstack([S.Phi - np.eye(n), S.C[:1]])
        rhs = np.concatenate([-S.Gamma @ w, [u0 - S.D[0] @ w]])
        return np.linalg.lstsq(M, rhs, rcond=None)[0]

    def bumpless(self, e0: float, u0: float) -> None:
        """Start at an operating point: a steady state that outputs ``u0`` when reading ``e0``."""
        self.x = self.operating_point(e0, u0)
        self.u_prev = self.pending = float(u0)

    def step(
        self, e: float, u_applied: float | None = None, u_min=-math.inf, *, u_max=math.inf
    ) -> float:
        """One sample: returns the command ``u_cmd,k`` and updates the state.

        ``u_applied`` overrides the applied input (e.g. measured at the actuator); otherwise it
        is the command limited to ``[u_min, u_max]`` (extra, per-sample limits such as
        ``limit - feedforward``), the object's limits and its rate limit.  The arithmetic is
        :func:`~dobadrc.design.discrete.sample_step`, the one the engine compiles.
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

    def run(self, e) -> np.ndarray:
        """Step through the sequence ``e`` (one entry per sample): the commands, as a loop of
        :meth:`step` would return them (same arithmetic, compiled); the state advances."""
        E = np.ascontiguousarray(e, dtype=float).ravel()
        S = self.system
        x = self.x.copy()
        U, _, u_prev, pending = run_samples(
            S.Phi, S.Gamma, np.ascontiguousarray(S.C[0]), np.ascontiguousarray(S.D[0]), x, E,
            self.u_min, self.u_max, self.rate, self.Ts, self.u_prev, self.pending,
            self.delay, self.observer_input == "command",
        )  # fmt: skip
        self.x, self.u_prev, self.pending = x, float(u_prev), float(pending)
        return U
