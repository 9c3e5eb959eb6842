"""Measurement noise on the nominal chain: what it costs in control effort (issue 12).

::

                 n (sensor noise)
                 |
    u --> [ P = beta / s^n ] --e--(+)--> y --> [ -C ] --> u        (u = -C (e + n))

    u / n = -C S      (S = 1 / (1 + P C): the noise-to-input transfer)
    e / n = -T        (T = P C / (1 + P C): the noise-to-error transfer)

The high-frequency gain of ``C S`` is that of the controller (``S -> 1``): its direct term,
``|C(j inf)|``, in input units per unit of ``e`` (ROESO-ADRC and DOB+ADRC are biproper, so it
is finite and nonzero: white noise of any density would need infinite effort in continuous
time).  For the sampled loop, sensor noise is a sequence of independent samples of standard
deviation ``sigma`` [units of e]; the RMS control input it causes is ``sigma * ||C S||_2``
with the discrete H2 norm ``||G||_2^2 = sum_k g_k^2 = C_G P C_G' + D_G^2``, ``P`` the
controllability Gramian (``P = A P A' + B B'``, by Smith's doubling).  A continuous-time
density ``S_n`` [units^2/Hz, two-sided] sampled without anti-alias filter gives
``sigma^2 = S_n / Ts``.
"""

from __future__ import annotations

import math

import numpy as np

from .._vocabulary import PAPER_SCHEMES
from ._margins import LoopGain, chain_and_controller

__all__ = ["NoiseTransfers", "noise_figure", "noise_transfers", "rms_input"]


class NoiseTransfers:
    """``u/n = -C S`` (``to_input``) and ``e/n = -T`` (``to_error``) of one loop, each a SISO
    :class:`~dobadrc.analysis.LoopGain` (``Ts = None``: continuous)."""

    def __init__(self, to_input: LoopGain, to_error: LoopGain):
        self.to_input, self.to_error, self.Ts = to_input, to_error, to_input.Ts

    def response(self, which: str, omega) -> np.ndarray:
        """Frequency response of ``"to_input"`` or ``"to_error"`` at ``omega`` [rad/s]."""
        return getattr(self, which)(np.atleast_1d(np.asarray(omega, dtype=float)))

    def high_frequency_gain(self) -> float:
        """``|C S|`` at infinite frequency (continuous) or at the Nyquist frequency."""
        if self.Ts is None:
            return abs(self.to_input.D)
        return float(abs(self.response("to_input", [math.pi / self.Ts])[0]))

    def h2_input(self) -> float:
        """Discrete H2 norm of ``C S`` (``inf`` for a continuous loop with a direct term)."""
        G = self.to_input
        if self.Ts is None:
            if G.D != 0.0:
                return math.inf
            from scipy import linalg  # here: importing dobadrc.analysis stays light

            P = linalg.solve_continuous_lyapunov(G.A, -np.outer(G.B, G.B))
            return float(math.sqrt(G.C @ P @ G.C))
        return float(math.sqrt(G.C @ _gramian(G.A, G.B) @ G.C + G.D * G.D))


def _gramian(A, B, tol=1e-15, steps=64):
    """``P = sum_k A^k B B' A'^k`` by Smith's doubling (``P <- P + A P A'``, ``A <- A^2``):
    accurate where the Lyapunov solver's linear system is ill-conditioned (poles near z = 1,
    small Ts); raises for an unstable ``A``."""
    if np.max(np.abs(np.linalg.eigvals(A))) >= 1.0:
        raise ValueError("the sampled loop is unstable: its noise gain is infinite")
    P = np.outer(B, B)
    Ak = A.copy()
    for _ in range(steps):
        P = P + Ak @ P @ Ak.T
        Ak = Ak @ Ak
        if np.max(np.abs(Ak)) < tol:
            return P
    raise ValueError("noise gramian did not converge (a pole too close to the unit circle)")


def noise_transfers(controller, discrete=None, delay: bool = False) -> NoiseTransfers:
    """The noise transfers of ``controller`` on its chain (module docstring); ``discrete``
    (a ``DiscreteSystem``) and ``delay`` select the sampled loop with the ZOH chain."""
    (Ap, bp, c_e, _), (Ah, Bh, Ch, Dh), Ts = chain_and_controller(controller, discrete, delay)
    # u = H (c_e x + n), x' = Ap x + bp u: u = Ch xc + Dh c_e x + Dh n
    m = Ah.shape[0]
    A = np.block([[Ap + Dh * np.outer(bp, c_e), np.outer(bp, Ch)],
                  [np.outer(Bh, c_e), Ah]])  # fmt: skip
    B = np.concatenate([bp * Dh, Bh])
    Cu = np.concatenate([Dh * c_e, Ch])
    Ce = np.concatenate([c_e, np.zeros(m)])
    return NoiseTransfers(LoopGain(A, B, Cu, Dh, Ts), LoopGain(A, B, Ce, 0.0, Ts))


def rms_input(controller, sigma: float, discrete, *, delay: bool = False) -> float:
    """RMS control input [input units] of the sampled loop for sensor noise of standard
    deviation ``sigma`` per sample [units of e] (``sigma * ||C S||_2``)."""
    if not sigma >= 0:
        raise ValueError(f"sigma must be >= 0 (got {sigma})")
    return sigma * noise_transfers(controller, discrete, delay).h2_input()


def noise_figure(n: int, beta: float, tuning, *, schemes=PAPER_SCHEMES,
                 omega=None, Ts=None):  # fmt: skip
    """Bode magnitudes of ``C S`` (noise to input) and ``T`` (noise to error) of each scheme
    at matched tuning, the companion of Fig. 2; returns the matplotlib figure."""
    import matplotlib.pyplot as plt

    from ..design import discretize_controller, make_controller
    from ._frequency import frequency_grid

    w = frequency_grid(1e-2, 1e3 if Ts is None else math.pi / Ts) if omega is None else omega
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    for scheme in schemes:
        c = make_controller(scheme, n, beta, tuning=tuning)
        d = None if Ts is None else discretize_controller(c, Ts, "tustin")
        nt = noise_transfers(c, d)
        for ax, which in zip(axes, ("to_input", "to_error"), strict=True):
            ax.semilogx(w, 20 * np.log10(np.abs(nt.response(which, w))), label=scheme)
    axes[0].set_title("|u / n| = |C S|  [dB, input units per unit of e]")
    axes[1].set_title("|e / n| = |T|  [dB]")
    axes[1].set_ylim(bottom=max(axes[1].get_ylim()[0], -160.0))  # a Tustin zero at Nyquist
    for ax in axes:
        ax.set_xlabel("frequency [rad/s]")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    return fig
