"""The gains at which ``1 + k L`` changes stability: the one computation behind the gain
margins (:func:`~dobadrc.analysis.loop_margins`) and the beta-scale intervals
(:func:`~dobadrc.analysis.gain_interval`), so that the two agree by construction.

A closed-loop pole is on the stability boundary (``s = j w``, or ``|z| = 1``) only where
``1 + k L = 0`` there, i.e. ``k = -1 / L`` at a frequency where ``L`` is real and negative.
Candidates come from two independent sources, so that a crossing missed or misplaced by one
is still found by the other:

1. the frequency domain: the roots of ``Im L`` on a log grid (refined by Brent's method),
   plus the frequencies where ``L`` is real by symmetry, evaluated directly: ``w = 0`` where
   ``L`` is finite there and, for a sampled loop, the Nyquist frequency ``w = pi / Ts``
   (``z = -1``);
2. the eigenvalues: a continuous loop's ``A(g) = A - g B C`` (``g = k / (1 + k D)``) has an
   eigenvalue on the imaginary axis only where two of its eigenvalues add up to zero, i.e.
   where the Kronecker sum ``A(g) (+) A(g)`` is singular (a generalised eigenvalue problem
   affine in ``g``); a sampled loop, only where two multiply to one, i.e. where
   ``A(g) (x) A(g) - I`` is singular (quadratic in ``g``, solved linearised; for loops of
   more than 16 states, whose pencil would be too large, a log scan of ``k`` over
   1e-6..1e6, 400 points per decade, where the spectral radius crosses 1).

Candidates are never trusted as crossings.  The stability of the closed loop is evaluated
at ``k = 1`` and between every two neighbouring candidates; walking outward from ``k = 1``,
the first test point that is unstable beyond rounding (:data:`DECIDE`) is bracketed with
the last stable one and the boundary between them bisected to 1e-12 relative.  The end is
reported from the stable side, with a margin: the loop's excess (largest real part, or
``|z| - 1``) is below ``-DECIDE`` (times the eigenvalue scale for a continuous loop) at the
value reported, which lies within about 1e-12 relative of the true boundary (times the
ratio of the eigenvalue scale to the crossing frequency).  It is confirmed a second way:
the loop is unstable a relative :data:`CONFIRM` beyond it, and a frequency-domain candidate
``-1 / L(jw)`` lies within :data:`CONFIRM` of it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["CONFIRM", "DECIDE", "Crossing", "stability_limits"]

#: a test point counts as stable / unstable only where ``|excess|`` exceeds this, relative
#: to the scale of the closed loop's eigenvalues (continuous) or absolute (``|z| - 1``)
DECIDE = 1e-12
#: relative distance at which an end is confirmed (unstable beyond it; a frequency-domain
#: crossing within it)
CONFIRM = 1e-6
_BISECT_RTOL = 1e-12


@dataclass(frozen=True)
class Crossing:
    """One end of the stable gain interval around ``k = 1``: ``k`` (stable side),
    ``omega_rad_s`` (the frequency where ``L(j w) = -1 / k``)."""

    k: float
    omega_rad_s: float


def _grid(L, points=20000) -> np.ndarray:
    if L.Ts is not None:
        top = math.pi / L.Ts
        return np.logspace(math.log10(top) - 9, math.log10(top * (1 - 1e-9)), points)
    lam = np.abs(np.linalg.eigvals(L.A)) if L.A.size else np.array([])
    lam = lam[lam > 1e-9]
    lo, hi = (lam.min(), lam.max()) if lam.size else (1.0, 1.0)
    return np.logspace(math.log10(lo) - 5, math.log10(hi) + 5, points)


def roots_on_grid(f, w):
    """Roots of ``f`` on the grid ``w``: sign changes refined by Brent's method."""
    from .._roots import brentq

    v = f(w)
    out = []
    for i in np.nonzero(np.sign(v[:-1]) * np.sign(v[1:]) < 0)[0]:
        out.append(brentq(lambda x: float(f(np.array([x]))[0]), w[i], w[i + 1],
                          xtol=1e-15, rtol=1e-15))  # fmt: skip
    return np.array(out)


def real_frequencies(L, w=None) -> np.ndarray:
    """Frequencies [rad/s] where ``L`` is real (phase 0 or -180 deg), sorted: the roots of
    ``Im L`` on the grid ``w``, with ``0`` where ``L`` is finite there and ``pi / Ts`` for
    a sampled loop (where ``L`` is real by symmetry, and ``Im L`` has no sign change)."""
    w = _grid(L) if w is None else w
    out = list(roots_on_grid(lambda x: np.imag(L(x)), w))
    ends = [0.0] + ([math.pi / L.Ts] if L.Ts is not None else [])
    for x in ends:
        v = complex(L(x))
        if np.isfinite(v) and x not in out:
            out.append(x)
    return np.array(sorted(out))


def _frequency_gains(L, w) -> tuple[np.ndarray, np.ndarray]:
    ws = real_frequencies(L, w)
    if not ws.size:
        return np.array([]), np.array([])
    v = np.atleast_1d(L(ws))
    ok = np.isfinite(v) & (v.real < 0)
    return -1.0 / v.real[ok], ws[ok]


def _kron_sum(X):
    eye = np.eye(X.shape[0])
    return np.kron(X, eye) + np.kron(eye, X)


def _eigen_gains(L) -> np.ndarray:
    from scipy import linalg

    m = L.A.shape[0]
    if m == 0:
        return np.array([])
    M = -np.outer(L.B, L.C)  # A(g) = A + g M
    if L.Ts is None:
        g = linalg.eigvals(_kron_sum(L.A), -_kron_sum(M))
    elif m <= 16:  # (A + g M) (x) (A + g M) - I = K0 + g K1 + g^2 K2, linearised
        eye = np.eye(m * m)
        K0 = np.kron(L.A, L.A) - eye
        K1 = np.kron(L.A, M) + np.kron(M, L.A)
        K2 = np.kron(M, M)
        Z = np.zeros_like(eye)
        g = linalg.eigvals(np.block([[Z, eye], [-K0, -K1]]), np.block([[eye, Z], [Z, K2]]))
    else:
        g = np.array([])
    g = g[np.isfinite(g)]
    g = g[np.abs(g.imag) <= 1e-6 * np.abs(g)].real
    with np.errstate(divide="ignore", invalid="ignore"):
        k = g / (1.0 - g * L.D)  # g = k / (1 + k D)
    k = k[np.isfinite(k) & (k > 0)]
    if L.Ts is not None and m > 16:  # no pencil: the log scan is the second source
        scan = np.logspace(-6, 6, 4801)
        st = np.array([L.excess(x) < 0 for x in scan])
        i = np.nonzero(st[:-1] != st[1:])[0]
        k = np.concatenate([k, np.sqrt(scan[i] * scan[i + 1])])
    return k


def _scale(L) -> float:
    if L.Ts is not None:
        return 1.0
    lam = np.abs(np.linalg.eigvals(L.A)) if L.A.size else np.array([1.0])
    return max(1.0, float(np.max(lam)))


def _status(L, k, tol) -> int:
    """+1 stable, -1 unstable beyond ``tol``, 0 undecided."""
    e = L.excess(k)
    if math.isnan(e):
        return -1
    return 1 if e < -tol else (-1 if e > tol else 0)


def _end(L, inside: float, outside: float, freq_k, freq_w, tol) -> Crossing:
    a, b = inside, outside  # stable beyond tol at a, not at b
    while abs(b - a) > _BISECT_RTOL * max(abs(a), abs(b)):
        mid = 0.5 * (a + b)
        if L.excess(mid) < -tol:
            a = mid
        else:
            b = mid
    direction = 1.0 if outside > inside else -1.0
    beyond = a * (1.0 + direction * CONFIRM)
    if not L.excess(beyond) > 0:
        raise ValueError(
            f"stability boundary at k = {a:.12g} not confirmed: the loop is not unstable "
            f"at {beyond:.12g} (a window of instability narrower than {CONFIRM:g} relative?)"
        )
    near = np.nonzero(np.abs(freq_k - a) <= CONFIRM * a)[0] if freq_k.size else []
    if not len(near):
        raise ValueError(
            f"stability boundary at k = {a:.12g} not confirmed in the frequency domain: no "
            f"frequency with L(jw) = -1/k within {CONFIRM:g} relative"
        )
    j = near[int(np.argmin(np.abs(freq_k[near] - a)))]
    return Crossing(float(a), float(freq_w[j]))


def stability_limits(L) -> tuple[Crossing | None, Crossing | None]:
    """The ends of the interval of gains ``k`` around 1 for which ``1 + k L`` closes a
    stable loop (module docstring): ``(lower, upper)``, each a :class:`Crossing` or
    ``None`` where the loop is stable down to ``k -> 0`` / up to ``k -> inf``.

    Raises ``ValueError`` where the loop at ``k = 1`` is not stable beyond rounding.
    """
    tol = DECIDE * _scale(L)
    if _status(L, 1.0, tol) != 1:
        raise ValueError("the nominal closed loop (k = 1) is unstable")
    freq_k, freq_w = _frequency_gains(L, _grid(L))
    cand = np.concatenate([freq_k, _eigen_gains(L)])
    cand = np.unique(cand[np.isfinite(cand) & (cand > 0) & (np.abs(np.log(cand)) > 1e-13)])
    ends = []
    for side in (cand[cand < 1.0][::-1], cand[cand > 1.0]):
        if not side.size:
            ends.append(None)
            continue
        nxt = np.append(side[1:], side[-1] * (0.5 if side[0] < 1 else 2.0))
        tests = np.sqrt(side * nxt)  # between each candidate and the next, outward
        inside, found = 1.0, None
        for t in tests:
            s = _status(L, t, tol)
            if s == 1:
                inside = t
            elif s == -1:
                found = _end(L, inside, t, freq_k, freq_w, tol)
                break
        ends.append(found)
    return ends[0], ends[1]
