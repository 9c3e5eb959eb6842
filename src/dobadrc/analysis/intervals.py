"""Controller-beta stability intervals (issue 12): the largest interval of beta scales s
around 1 (controller designed with ``s * beta``, plant unchanged; the paper's eq 35 sweep)
for which the loop on the nominal chain stays stable.

Every scheme's classical controller is ``beta_c u = -C(s) e`` with ``C`` independent of
``beta_c`` (eq 10; the DO and LESO alike), so designing with ``s * beta`` multiplies the loop
gain by ``k = 1/s``: the closed loop is ``A(k) = A_L - k B_L C_L``, affine in ``k``.

Continuous loops, exactly: ``A(k)`` has an eigenvalue on the imaginary axis only where two
of its eigenvalues add up to zero, i.e. where the Kronecker sum ``A(k) (+) A(k) =
(A_L (+) A_L) + k (M (+) M)`` is singular; its real positive generalised eigenvalues are the
candidate gains, kept where the loop's stability really changes, and polished by bisection
on the spectral abscissa to 1e-12 relative.  Sampled loops: a log scan of ``k`` (400 points
per decade over 1e-6..1e6) on the spectral radius, and the same bisection.
"""

from __future__ import annotations

import numpy as np
from scipy import linalg

from .._bisect import boundary
from .margins import loop_gain

__all__ = ["beta_interval", "gain_interval"]


def _bisect(L, lo: float, hi: float, rtol: float = 1e-12) -> float:
    """The stability boundary between ``lo`` and ``hi`` (one side stable, one not)."""
    return boundary(L.stable, lo, hi, rtol)


def _candidates_continuous(L) -> np.ndarray:
    m = L.A.shape[0]
    M = -np.outer(L.B, L.C)  # A(k) = A + k M   (D = 0: a strictly proper plant)
    eye = np.eye(m)
    ks = lambda X: np.kron(X, eye) + np.kron(eye, X)  # noqa: E731 - the Kronecker sum
    w = linalg.eigvals(ks(L.A), -ks(M))
    w = w[np.isfinite(w)]
    w = w[(np.abs(w.imag) <= 1e-8 * np.abs(w)) & (w.real > 0)].real
    return np.unique(w)


def _candidates_sampled(L) -> np.ndarray:
    k = np.logspace(-6, 6, 4801)
    st = np.array([L.stable(x) for x in k])
    i = np.nonzero(st[:-1] != st[1:])[0]
    return np.array([_bisect(L, k[j], k[j + 1]) for j in i])


def gain_interval(L) -> tuple:
    """``(k_lower, k_upper)``: the stability boundaries of ``1 + k L`` nearest to ``k = 1``
    on each side (``None`` where the loop is stable to 0 or to infinity)."""
    if L.D != 0.0:
        raise ValueError("gain_interval needs a strictly proper loop gain (D = 0)")
    if not L.stable(1.0):
        raise ValueError("the nominal closed loop (beta scale 1) is unstable")
    cand = _candidates_continuous(L) if L.Ts is None else _candidates_sampled(L)
    real = []
    for k in cand:
        lo, hi = k * (1 - 1e-6), k * (1 + 1e-6)
        if L.stable(lo) != L.stable(hi):  # a true crossing (not a pair +-a off the axis)
            real.append(_bisect(L, lo, hi))
    lower = max((k for k in real if k < 1.0), default=None)
    upper = min((k for k in real if k > 1.0), default=None)
    return lower, upper


def beta_interval(controller, discrete=None, delay: bool = False) -> dict:
    """The beta-scale interval of ``controller`` on its nominal chain.

    Parameters
    ----------
    controller : ROESOADRC, DOBADRC, LESOADRC or PID
        Designed with the true ``beta`` (scale 1).
    discrete : DiscreteSystem, optional
        Its sampled form (``discretize_controller``) for the sampled-data loop.
    delay : bool
        One sample of computational delay.

    Returns
    -------
    dict
        ``beta_scale_min``, ``beta_scale_max`` (``None`` where unbounded: the loop is stable
        for every smaller / larger scale), and the loop-gain factors ``k_upper``, ``k_lower``
        they come from (``s = 1 / k``).

    Examples
    --------
    >>> from dobadrc.design import DOBADRC, tuning_from_bandwidth
    >>> r = beta_interval(DOBADRC(4, 1.0, tuning_from_bandwidth(4, 1.0, 1.0, 0.2)))
    >>> bool(r["beta_scale_min"] < 1.0 < r["beta_scale_max"])
    True
    """
    lower, upper = gain_interval(loop_gain(controller, discrete, delay))
    return {
        "beta_scale_min": None if upper is None else 1.0 / float(upper),
        "beta_scale_max": None if lower is None else 1.0 / float(lower),
        "k_lower": None if lower is None else float(lower),
        "k_upper": None if upper is None else float(upper),
    }
