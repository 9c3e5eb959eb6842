"""A named, real state-space realisation: the common currency of the design objects.

Every controller in :mod:`dobadrc.design` is realised as ``x' = A x + B w``, ``y = C x + D w``
with named inputs ``w`` (``e``, ``u_applied``) and named outputs (``u`` first, then estimates).
The object converts to python-control and to transfer functions, and closes the
``u_applied = u`` loop.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["LinearSystem", "Polynomial"]


@dataclass(frozen=True)
class Polynomial:
    """Numerator/denominator pair of a SISO rational function, highest power first."""

    num: np.ndarray
    den: np.ndarray

    def __call__(self, s):
        """Evaluate at the complex points ``s``."""
        s = np.asarray(s, dtype=complex)
        return np.polyval(self.num, s) / np.polyval(self.den, s)

    def error_bound(self, s) -> np.ndarray:
        """A-posteriori relative error bound of :meth:`__call__` at ``s`` (Horner's rounding,
        ``gamma_(2d) sum |c_k| |s|^k / |p(s)|`` for numerator and denominator added); inf where
        a value is 0 or not finite.  Large values mean the coefficients cancel at ``s``."""
        s = np.asarray(s, dtype=complex)
        u = np.finfo(float).eps / 2

        def rel(c):
            c = np.asarray(c, dtype=float)
            with np.errstate(all="ignore"):
                mag = np.polyval(np.abs(c), np.abs(s))
                val = np.abs(np.polyval(c, s))
                g = 2 * c.size * u / (1 - 2 * c.size * u)
                out = g * mag / val
            return np.where(np.isfinite(out), out, np.inf)

        return rel(self.num) + rel(self.den)

    def to_control(self, inputs="u[0]", outputs="y[0]", name=None):
        """As a :class:`control.TransferFunction`."""
        import control

        return control.tf(self.num, self.den, inputs=inputs, outputs=outputs, name=name)

    def __mul__(self, other: Polynomial) -> Polynomial:
        return Polynomial(np.polymul(self.num, other.num), np.polymul(self.den, other.den))


@dataclass(frozen=True)
class LinearSystem:
    """A continuous-time state-space system with named signals.

    Attributes
    ----------
    A, B, C, D : numpy.ndarray
        Realisation matrices, shapes (nx, nx), (nx, nw), (ny, nx), (ny, nw).
    inputs, outputs, states : tuple of str
        Signal names.
    name : str
        System name (used by python-control).
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    states: tuple[str, ...] = field(default=())
    name: str = "sys"

    def __post_init__(self):
        nx = self.A.shape[0]
        if self.A.shape != (nx, nx) or self.B.shape != (nx, len(self.inputs)):
            raise ValueError("inconsistent A/B shapes for the named inputs")
        if self.C.shape != (len(self.outputs), nx) or self.D.shape != (
            len(self.outputs),
            len(self.inputs),
        ):
            raise ValueError("inconsistent C/D shapes for the named outputs")
        if not self.states:
            object.__setattr__(self, "states", tuple(f"x{i}" for i in range(nx)))

    @property
    def nstates(self) -> int:
        """Number of states."""
        return self.A.shape[0]

    def index(self, name: str, kind: str = "output") -> int:
        """Position of a named output (``kind="output"``) or input (``kind="input"``)."""
        names = self.outputs if kind == "output" else self.inputs
        try:
            return names.index(name)
        except ValueError:
            raise ValueError(f"unknown {kind} {name!r}; known: {', '.join(names)}") from None

    def to_control(self):
        """As a :class:`control.StateSpace` with the same signal names."""
        import control

        return control.ss(
            self.A,
            self.B,
            self.C,
            self.D,
            inputs=list(self.inputs),
            outputs=list(self.outputs),
            states=list(self.states),
            name=self.name,
        )

    def transfer(self, output: str, input: str) -> Polynomial:
        """SISO transfer function from a named input to a named output."""
        i = self.index(input, "input")
        o = self.index(output, "output")
        if self.nstates == 0:
            return Polynomial(np.array([self.D[o, i]]), np.array([1.0]))
        from scipy import signal  # lazily: importing scipy.signal costs 1.4 s

        num, den = signal.ss2tf(self.A, self.B[:, [i]], self.C[[o], :], self.D[[o]][:, [i]])
        return Polynomial(_trim(num[0]), den)

    def frequency_response(self, omega) -> np.ndarray:
        """Complex response ``C (j w I - A)^-1 B + D``, shape (len(omega), ny, nw)."""
        omega = np.atleast_1d(np.asarray(omega, dtype=float))
        eye = np.eye(self.nstates)
        out = np.empty((omega.size, len(self.outputs), len(self.inputs)), dtype=complex)
        for k, w in enumerate(omega):
            out[k] = self.C @ np.linalg.solve(1j * w * eye - self.A, self.B) + self.D
        return out

    def close_loop(self, output: str, input: str) -> LinearSystem:
        """Feed a named output back into a named input (``input := output``), removing the input.

        The algebraic loop through ``D`` is solved exactly; raises if it is singular.
        """
        i = self.index(input, "input")
        o = self.index(output, "output")
        d = self.D[o, i]
        if abs(1.0 - d) < 1e-14:
            raise ValueError(f"algebraic loop {output} -> {input} is singular")
        keep = [k for k in range(len(self.inputs)) if k != i]
        # y_o = C_o x + D_o,keep w + d y_o  =>  y_o = (C_o x + D_o,keep w) / (1 - d)
        co = self.C[o] / (1.0 - d)
        do = self.D[o, keep] / (1.0 - d)
        bi = self.B[:, [i]]
        di = self.D[:, [i]]
        A = self.A + bi @ co[None, :]
        B = self.B[:, keep] + bi @ do[None, :]
        C = self.C + di @ co[None, :]
        D = self.D[:, keep] + di @ do[None, :]
        return LinearSystem(
            A, B, C, D, tuple(self.inputs[k] for k in keep), self.outputs, self.states, self.name
        )


def _trim(num: np.ndarray) -> np.ndarray:
    """Drop leading (numerically) zero numerator coefficients."""
    num = np.asarray(num, dtype=float)
    scale = max(np.max(np.abs(num)), 1e-300)
    k = 0
    while k < num.size - 1 and abs(num[k]) <= 1e-12 * scale:
        k += 1
    return num[k:]
