"""Sampled-data loops on the nominal chain: a discrete controller and the exactly (ZOH)
discretised plant ``e^(n) = beta u + xi``.

::

    xi (held) --(+)--> [ ZOH chain Phi, gamma ] --> e_k
    beta u_k ---^                                  |
       u_k <-- [ discrete controller (e_k, u_app,k = u_k) ] <--+

:func:`sampled_loop` gives the closed-loop matrices, :func:`max_stable_sample_time` the
largest Ts below which the loop is stable for every smaller Ts.
"""

from __future__ import annotations

import math

import numpy as np

from .._bisect import boundary
from ..design.discrete._controller import DiscreteSystem, chain_zoh
from ..design.discrete._direct import discretize_controller

__all__ = [
    "stability_excess",
    "max_stable_sample_time",
    "sampled_e_xi",
    "sampled_loop",
    "spectral_radius",
]


def sampled_loop(disc: DiscreteSystem, n: int, beta: float):
    """Closed loop of ``disc`` with the ZOH chain; returns ``(Acl, b_xi, c_e)``.

    State ``(e, e', ..., e^(n-1), x_c)``; ``xi`` enters like ``beta u`` (held over the
    sample); the algebraic loop ``u = C x + D_e e + D_u u`` is solved exactly.
    """
    Phi, gam = chain_zoh(n, disc.Ts)
    c_e = np.zeros(n)
    c_e[0] = 1.0
    d_e, d_u = disc.D[0, 0], disc.D[0, 1]
    if abs(1.0 - d_u) < 1e-14:
        raise ValueError("singular algebraic loop (D_u = 1)")
    # u = (C x_c + d_e e) / (1 - d_u)
    ku_x = disc.C[0] / (1.0 - d_u)
    ku_e = d_e / (1.0 - d_u) * c_e
    m = disc.nstates
    Acl = np.block(
        [
            [Phi + beta * np.outer(gam, ku_e), beta * np.outer(gam, ku_x)],
            [
                np.outer(disc.Gamma[:, 0], c_e) + np.outer(disc.Gamma[:, 1], ku_e),
                disc.Phi + np.outer(disc.Gamma[:, 1], ku_x),
            ],
        ]
    )
    b_xi = np.concatenate([gam, np.zeros(m)])
    return Acl, b_xi, np.concatenate([c_e, np.zeros(m)])


def spectral_radius(A: np.ndarray) -> float:
    """Largest eigenvalue modulus (``inf`` if ``A`` is not finite)."""
    if not np.all(np.isfinite(A)):
        return math.inf
    return float(np.max(np.abs(np.linalg.eigvals(A))))


#: |z| - 1 within this is not decided (a double pole moves by ~sqrt(eps) under rounding)
ROUNDING_TOL = 10.0 * math.sqrt(np.finfo(float).eps)


def stability_excess(A: np.ndarray, Ts: float) -> tuple[float, float]:
    """``(excess, tol)``: ``excess = max |z| - 1`` over the eigenvalues ``z`` of ``A`` and the
    rounding tolerance within which its sign is not decided.

    ``excess`` is computed in the delta domain: with ``lambda`` the eigenvalues of
    ``(A - I)/Ts`` (``z = 1 + Ts lambda``), ``|z|^2 - 1 = Ts (2 Re lambda + Ts |lambda|^2)``,
    so ``|z| - 1`` is not formed by cancellation.  ``A`` itself carries rounding of order
    ``eps`` relative to its entries, which moves a double pole near ``|z| = 1`` by about
    ``sqrt(eps)``: at small ``Ts`` that exceeds the true ``1 - |z| ~ Ts |Re s|`` and a plain
    ``|eig(A)| < 1`` test flips at random.  ``tol`` is :data:`ROUNDING_TOL`
    (``10 sqrt(eps)``); a loop with ``|excess| <= tol`` is marginal within double precision
    (neither stable nor unstable is claimed).
    """
    if not np.all(np.isfinite(A)):
        return math.inf, 0.0
    lam = np.linalg.eigvals((A - np.eye(A.shape[0])) / Ts)
    z_abs = np.abs(1.0 + Ts * lam)
    excess = Ts * (2.0 * lam.real + Ts * np.abs(lam) ** 2) / (1.0 + z_abs)
    return float(np.max(excess)), ROUNDING_TOL


class _Unevaluable(Exception):
    """The sampled loop at this Ts cannot be formed in double precision."""


def max_stable_sample_time(
    controller,
    method: str,
    ts_min: float | None = None,
    *,
    ts_max: float | None = None,
    points_per_decade: int = 200,
    rtol: float = 1e-9,
) -> dict:
    """Largest ``Ts`` such that the sampled loop is stable for every smaller ``Ts``.

    A log-spaced scan from ``ts_min`` (default ``1e-4 / w_max``, with ``w_max`` the fastest
    design pole) to ``ts_max`` (default ``100 / w_min``) finds the first sample time where
    the loop is unstable beyond rounding (:func:`stability_excess`); bisection on the sign of
    the excess then locates the boundary to ``rtol``, and the limit is reported from the
    stable side: its ``spectral_radius_below`` is below 1, and the loop is confirmed unstable
    beyond rounding a relative ``rtol`` above it (``spectral_radius_above``).  If no scanned
    ``Ts`` is unstable the result is ``inf`` (stable over the whole scan).  Scanned sample
    times below the limit where stability cannot be decided in double precision are
    reported, not hidden.  Where the discretisation itself cannot be evaluated in double
    precision (overflow, a near-singular solve) before any instability, no limit is claimed:
    ``max_stable_sample_time`` is ``None``, ``stable_up_to`` the last sample time evaluated
    (stable) and ``evaluation_stops_at`` / ``evaluation_error`` say where and why.

    Returns
    -------
    dict
        ``max_stable_sample_time`` [s] (``inf``, or ``None`` where evaluation stops first),
        ``first_unstable_scanned``, ``spectral_radius_below`` / ``_above`` (at the limit and
        just above), scan range, ``undecided_scanned`` (count), ``undecided_range``
        ([first, last] Ts or ``None``), ``evaluation_stops_at`` and ``evaluation_error``
        (``None`` unless evaluation stopped).
    """
    radii = np.abs(np.roots(controller.closed_loop_polynomial()))  # the design poles
    lo = ts_min or 1e-4 / radii.max()
    hi = ts_max or 100.0 / radii.min()
    grid = np.logspace(np.log10(lo), np.log10(hi), int(points_per_decade * np.log10(hi / lo)) + 2)

    def test(Ts):
        try:
            disc = discretize_controller(controller, Ts, method)
            return stability_excess(sampled_loop(disc, controller.n, controller.beta)[0], Ts)
        except (np.linalg.LinAlgError, ValueError) as e:
            raise _Unevaluable(str(e)) from None

    def evaluable(Ts):
        try:
            test(Ts)
            return True
        except _Unevaluable:
            return False

    out = {
        "method": method,
        "scheme": controller.scheme,
        "scan": [float(lo), float(hi)],
        "evaluation_stops_at": None,
        "evaluation_error": None,
    }
    first_bad = stop = None
    prev = grid[0]
    undecided = []
    for Ts in grid:
        try:
            excess, tol = test(Ts)
        except _Unevaluable as e:
            if Ts == grid[0]:
                raise ValueError(f"the sampled loop cannot be evaluated at the smallest "
                                 f"scanned Ts = {Ts:.3g} s: {e}") from None  # fmt: skip
            stop = (Ts, str(e))
            break
        if not excess <= tol:
            if Ts == grid[0]:
                raise ValueError(f"loop already unstable at the smallest scanned Ts = {Ts:.3g} s")
            first_bad = Ts
            break
        if excess >= -tol:
            undecided.append(float(Ts))
        prev = Ts
    out.update(undecided_scanned=len(undecided),
               undecided_range=[undecided[0], undecided[-1]] if undecided else None)  # fmt: skip
    if stop is not None:
        edge = boundary(evaluable, float(prev), float(stop[0]), rtol)
        msg = stop[1]
        try:
            test(edge * (1 + 2 * rtol))
        except _Unevaluable as e:
            msg = str(e)
        out.update(max_stable_sample_time=None, first_unstable_scanned=None,
                   stable_up_to=float(prev), evaluation_stops_at=edge,
                   evaluation_error=msg)  # fmt: skip
        return out
    if first_bad is None:
        out.update(max_stable_sample_time=math.inf, first_unstable_scanned=None)
        return out

    def stable(Ts):  # the sign of the excess; a sample time that cannot be evaluated is not
        try:
            return test(Ts)[0] < 0.0
        except _Unevaluable:
            return False

    a = boundary(stable, float(prev), float(first_bad), rtol)
    b = a * (1.0 + rtol)
    above, tol = test(b) if evaluable(b) else (math.inf, 0.0)
    if not above > 0:  # confirm: unstable just above the limit
        b = float(first_bad)
        above = test(b)[0]
    out.update(
        max_stable_sample_time=float(a),
        first_unstable_scanned=float(first_bad),
        spectral_radius_below=1.0 + test(a)[0],
        spectral_radius_above=1.0 + above,
        upper_bracket=b,
    )
    return out


def sampled_e_xi(
    scheme: str, n: int, tuning, *, Ts: float, method: str, omega, beta: float = 1.0
) -> np.ndarray:
    """``e/xi`` of the sampled loop at ``z = exp(j w Ts)`` (xi held like the input).

    NaN above the Nyquist frequency ``pi / Ts``.  Compare with the continuous eq 8 / 15.
    """
    from ..design import make_controller

    c = make_controller(scheme, n, beta, tuning=tuning)
    A, b, cvec = sampled_loop(discretize_controller(c, Ts, method), n, beta)
    omega = np.asarray(omega, dtype=float)
    out = np.full(omega.shape, np.nan, dtype=complex)
    eye = np.eye(A.shape[0])
    for k, w in enumerate(omega):
        if w * Ts < math.pi:
            z = np.exp(1j * w * Ts)
            out[k] = cvec @ np.linalg.solve(z * eye - A, b)
    return out
