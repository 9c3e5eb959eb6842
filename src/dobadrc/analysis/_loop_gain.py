"""The SISO loop gain ``L`` every margin and interval is computed from, and its conversion
from what python-control users hold (a ``StateSpace``, a ``TransferFunction``, or the
matrices in any of the usual shapes)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["LoopGain", "as_loop_gain"]


def _vector(x, name: str, n: int) -> np.ndarray:
    v = np.asarray(x, dtype=float)
    if v.ndim == 2 and 1 not in v.shape and v.size:
        raise ValueError(f"LoopGain is SISO: {name} has shape {v.shape}")
    v = v.reshape(-1)
    if v.size != n:
        raise ValueError(f"LoopGain: {name} has {v.size} entries for {n} states")
    return v


@dataclass(frozen=True, init=False)
class LoopGain:
    """``L`` as a SISO state space ``(A, B, C, D)``, continuous (``Ts = None``) or sampled
    (sample time ``Ts`` [s]); evaluated and closed through its matrices (accurate where the
    polynomial coefficients are not: n poles at s = 0, or at z = 1).  ``B`` and ``C`` may be
    given as vectors or as python-control's ``(n, 1)`` / ``(1, n)`` arrays, ``D`` as a
    number or a ``(1, 1)`` array; a static gain has ``A`` of shape ``(0, 0)``.  The noise
    transfers of :mod:`dobadrc.analysis._noise` are SISO systems of this type too.

    Examples
    --------
    >>> import control
    >>> L = LoopGain.from_control(control.tf([2.0], [1.0, 1.0]))
    >>> round(float(abs(L(1.0))), 6)
    1.414214
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: float
    Ts: float | None

    def __init__(self, A, B, C, D=0.0, Ts=None):
        A = np.asarray(A, dtype=float)
        if A.size == 0:
            A = np.zeros((0, 0))
        if A.ndim != 2 or A.shape[0] != A.shape[1]:
            raise ValueError(f"LoopGain: A must be square (got shape {A.shape})")
        n = A.shape[0]
        d = np.asarray(D, dtype=float)
        if d.size != 1:
            raise ValueError(f"LoopGain is SISO: D has shape {d.shape}")
        if Ts is not None and not (math.isfinite(Ts) and Ts > 0):
            raise ValueError(f"LoopGain: the sample time must be > 0 (got {Ts})")
        for name, v in (("A", A), ("D", d)):
            if not np.all(np.isfinite(v)):
                raise ValueError(f"LoopGain: {name} is not finite")
        object.__setattr__(self, "A", A)
        object.__setattr__(self, "B", _vector(B, "B", n))
        object.__setattr__(self, "C", _vector(C, "C", n))
        object.__setattr__(self, "D", float(d.item()))
        object.__setattr__(self, "Ts", None if Ts is None else float(Ts))

    @classmethod
    def from_control(cls, sys) -> LoopGain:
        """From a python-control ``StateSpace`` or ``TransferFunction`` (SISO; sample time
        kept: ``dt = 0`` continuous, ``dt > 0`` sampled; ``dt = True`` is refused)."""
        import control

        if not isinstance(sys, control.LTI):
            raise TypeError(f"expected a python-control system, got {type(sys).__name__}")
        if sys.ninputs != 1 or sys.noutputs != 1:
            raise ValueError(f"LoopGain is SISO: the system has {sys.ninputs} inputs and "
                             f"{sys.noutputs} outputs")  # fmt: skip
        dt = sys.dt
        if dt is True:
            raise ValueError("the system's sample time is unspecified (dt=True): give it")
        ss = control.ss(sys)
        return cls(ss.A, ss.B, ss.C, ss.D, None if not dt else float(dt))

    def __call__(self, omega):
        """``L(j w)`` or ``L(exp(j w Ts))`` for ``w`` [rad/s] (``inf`` at a pole)."""
        w = np.atleast_1d(np.asarray(omega, dtype=float))
        x = 1j * w if self.Ts is None else np.exp(1j * w * self.Ts)
        out = np.full(x.size, self.D, dtype=complex)
        if self.A.shape[0]:
            eye = np.eye(self.A.shape[0])
            for k in range(0, x.size, 1024):  # batched solves of (x I - A) v = B
                xs = x[k : k + 1024]
                M = xs[:, None, None] * eye - self.A
                rhs = np.broadcast_to(self.B, (xs.size, self.B.size))[..., None]
                try:
                    v = np.linalg.solve(M, rhs)[..., 0] @ self.C
                except np.linalg.LinAlgError:  # a pole on the grid: inf there, one by one
                    v = np.array([self._at(Mi) for Mi in M])
                out[k : k + xs.size] = v + self.D
        return out if np.ndim(omega) else out[0]

    def _at(self, M) -> complex:
        try:
            return complex(np.linalg.solve(M, self.B) @ self.C)
        except np.linalg.LinAlgError:
            return complex(math.inf, 0.0)

    def to_control(self):
        """As a ``control.StateSpace``."""
        import control

        n = self.A.shape[0]
        args = (self.A, self.B.reshape(n, 1), self.C.reshape(1, n), [[self.D]])
        return control.ss(*args) if self.Ts is None else control.ss(*args, self.Ts)

    def closed(self, k: float) -> np.ndarray:
        """The state matrix of ``1 + k L`` closed (``u = -k y``)."""
        return self.A - k * np.outer(self.B, self.C) / (1.0 + k * self.D)

    def excess(self, k: float) -> float:
        """Largest real part (continuous) or spectral radius - 1 (sampled) of the loop
        closed with gain ``k``: negative when stable (``-inf`` for a static gain, ``inf``
        where ``1 + k D = 0``)."""
        if 1.0 + k * self.D == 0.0:
            return math.inf
        if not self.A.shape[0]:
            return -math.inf
        lam = np.linalg.eigvals(self.closed(k))
        return float(np.max(lam.real)) if self.Ts is None else float(np.max(np.abs(lam))) - 1

    def stable(self, k: float) -> bool:
        """Whether ``1 + k L`` closes a stable loop."""
        return self.excess(k) < 0.0


def as_loop_gain(L) -> LoopGain:
    """``L`` as a :class:`LoopGain`: itself, a python-control system, or ``(A, B, C, D)``
    / ``(A, B, C, D, Ts)``."""
    if isinstance(L, LoopGain):
        return L
    if isinstance(L, tuple | list):
        return LoopGain(*L)
    return LoopGain.from_control(L)
