"""The crane at rest: linearisation (eq 21-23), flat outputs (eq 24), input gains (eq 25, 28),
rest poses and holding inputs (SPEC section 2)."""

from __future__ import annotations

import math

import numpy as np

from ._equations import (
    P_BM1,
    P_BM2,
    P_G,
    P_JM1,
    P_JM2,
    P_K,
    P_KM1,
    P_KM2,
    P_L1,
    P_L2,
    P_LC2,
    P_M2,
    P_RM1,
    P_RM2,
    P_RT,
    CraneParams,
    mass_matrix,
    potential_gradient,
    potential_hessian,
)

__all__ = ["flat_output_rows", "holding_inputs", "input_gains", "linearize", "rest_pose"]


# ------------------------------------------------------------------ linear model, flat outputs
def _mass_matrix_full(p, q):
    m11, m12, m13, m22, m23, m33 = mass_matrix(p, float(q[1]), float(q[2]))
    return np.array([[m11, m12, m13], [m12, m22, m23], [m13, m23, m33]], dtype=float)


def linearize(params: CraneParams, q0=(0.0, 0.0, 0.0), inputs: str = "forces"):
    """First-order model ``dx' = A dx + B du`` at a rest pose (state ``(q, q')``).

    At rest the holding input balances ``dV/dq``, so the terms with ``dM/dq`` and the
    velocity-quadratic ``h`` vanish: ``A = [[0, I], [-M^-1 H_V, -M^-1 D]]``.

    Parameters
    ----------
    params : CraneParams
    q0 : sequence of 3 floats
        Rest pose (must satisfy the link-2 balance for the result to be an equilibrium).
    inputs : {"forces", "voltages"}
        ``(F, tau)`` without motors (eq 21), or ``(E1, E2)`` with the reduced motor model.

    Returns
    -------
    dict
        ``A`` (6x6), ``B`` (6x2), ``M`` (3x3 mass matrix used), ``K`` (Hessian of V),
        ``input_names``.
    """
    p = params.to_array()
    M = _mass_matrix_full(p, q0)
    K = potential_hessian(p, q0)
    Dmp = np.zeros((3, 3))
    if inputs == "forces":
        Bq = np.array([[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]])
        names = ("F", "tau")
    elif inputs == "voltages":
        rt = p[P_RT]
        M = M + np.diag([p[P_JM2] / rt**2, p[P_JM1], 0.0])
        Dmp[0, 0] = (p[P_BM2] + p[P_KM2] ** 2 / p[P_RM2]) / rt**2
        Dmp[1, 1] = p[P_BM1] + p[P_KM1] ** 2 / p[P_RM1]
        Bq = np.array(
            [
                [0.0, (p[P_KM2] / p[P_RM2]) / rt],
                [(p[P_KM1] / p[P_RM1]), 0.0],
                [0.0, 0.0],
            ]
        )
        names = ("E1", "E2")
    else:
        raise ValueError(f"inputs must be 'forces' or 'voltages' (got {inputs!r})")
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((3, 3)), np.eye(3)], [-Minv @ K, -Minv @ Dmp]])
    B = np.vstack([np.zeros((3, 2)), Minv @ Bq])
    return {"A": A, "B": B, "M": M, "K": K, "input_names": names}


def flat_output_rows(params: CraneParams):
    """Rows of ``M(0)`` defining the flat outputs of eq 24: ``y1 = r1 @ q``, ``y2 = r3 @ q``."""
    M0 = _mass_matrix_full(params.to_array(), (0.0, 0.0, 0.0))
    return M0[0].copy(), M0[2].copy()


def _exact(values) -> list:
    from fractions import Fraction  # here: the crane's import stays light

    return [Fraction(float(v)) for v in values]


def _solve3_exact(M, j: int) -> list:
    """``M^-1 e_j`` for a 3x3 ``M``, exactly in rationals (Cramer's rule on the floats' exact
    values).  The gains built on it are then the correctly rounded values of the exact
    formula, the same on every CPU: LAPACK's solve differs in the last bits between machines
    (``beta22*`` came out 80.21230113541391 with AVX2 and ...390 with AVX-512; exact: ...388),
    and the crane preset stores the betas."""
    m = [_exact(row) for row in M]

    def det(a):
        return (
            a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
            - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
            + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
        )

    d = det(m)
    if d == 0:
        raise ValueError("crane mass matrix M(0) is singular")
    cols = [[[int(i == j) if c == k else m[i][c] for c in range(3)] for i in range(3)]
            for k in range(3)]  # fmt: skip
    return [det(a) / d for a in cols]


def input_gains(params: CraneParams) -> dict:
    """Gains of eq 25 and 28: ``beta22``, ``beta11_star``, ``beta22_star``.

    ``y1'' = F`` and ``y2'''' = beta22 tau + ...`` on the linear model (eq 25); with the motors
    ``y1'' = beta11* E2 + xi1``, ``y2'''' = beta22* E1 + xi2`` (eq 28), where
    ``beta11* = k_m2 / (R_m2 r_t)`` and ``beta22* = beta22 k_m1 / R_m1``.

    ``beta22 = -K[2] M0^-1 e_tau``: from ``M0 q'' + K q = B u``, ``y2'' = -K[2] q`` (row 3 of
    ``B`` is zero) and so ``y2'''' = -K[2] q''``.
    """
    p = params.to_array()
    M0 = _mass_matrix_full(p, (0.0, 0.0, 0.0))
    K = potential_hessian(p)
    beta22 = float(-sum(k * x for k, x in zip(_exact(K[2]), _solve3_exact(M0, 1), strict=True)))
    return {
        "beta22": beta22,
        "beta11_star": float((p[P_KM2] / p[P_RM2]) / p[P_RT]),
        "beta22_star": float(beta22 * (p[P_KM1] / p[P_RM1])),
    }


# ------------------------------------------------------------------ rest poses
def rest_pose(params: CraneParams, X: float, Y: float, *, x_ref: float = 0.0) -> np.ndarray:
    """The rest pose ``(x, th1, th2)`` with end effector at ``(X, Y)``.

    Three conditions (SPEC section 2): ``X``, ``Y`` and the static balance of the unactuated
    link, ``dV/dth2 = -m2 g lc2 sin th2 + k (th2 - th1) = 0``, which gives
    ``th1 = th2 - m2 g lc2 sin(th2) / k``; ``Y(th2)`` is then solved on ``th2 in [0, pi]`` (first
    root from the upright pose) and ``x`` follows from ``X``.  Of the mirror solutions
    ``+-th``, the one with the cart closest to ``x_ref`` is returned.

    Raises
    ------
    ValueError
        If no balanced pose reaches ``Y`` (out of reach), or inputs are not finite.
    """
    from ..._roots import brentq  # scipy's algorithm, without importing scipy.optimize

    if not (math.isfinite(X) and math.isfinite(Y)):
        raise ValueError(f"target (X, Y) must be finite (got {X!r}, {Y!r})")
    p = params.to_array()
    bgk = p[P_M2] * p[P_G] * p[P_LC2] / p[P_K]

    def th1_of(th2):
        return th2 - bgk * np.sin(th2)

    def resid(th2):
        return p[P_L1] * np.cos(th1_of(th2)) + p[P_L2] * np.cos(th2) - Y

    grid = np.linspace(0.0, np.pi, 4001)
    r = resid(grid)
    if abs(r[0]) < 1e-13:
        th2 = 0.0
    else:
        idx = np.nonzero(np.sign(r[:-1]) != np.sign(r[1:]))[0]
        if idx.size == 0:
            ymin = float(np.min(r + Y))
            raise ValueError(
                f"target (X, Y) = ({X:g}, {Y:g}) is out of reach: Y must be in "
                f"[{ymin:.4g}, {p[P_L1] + p[P_L2]:.4g}] m for a balanced rest pose"
            )
        i = idx[0]
        th2 = brentq(resid, grid[i], grid[i + 1], xtol=1e-15, rtol=4 * np.finfo(float).eps)
    best = None
    for sgn in (1.0, -1.0):
        t2 = sgn * th2
        t1 = th1_of(t2)
        x = X - p[P_L1] * np.sin(t1) - p[P_L2] * np.sin(t2)
        cand = np.array([x, t1, t2])
        if best is None or abs(x - x_ref) < abs(best[0] - x_ref):
            best = cand
    return best


def holding_inputs(params: CraneParams, q) -> dict:
    """Inputs holding the crane at rest at ``q``: ``F`` [N], ``tau`` [N m], ``E1``, ``E2`` [V].

    At rest ``B (F, tau) = dV/dq``; the motors then carry no back-EMF, so
    ``E1 = tau R_m1 / k_m1`` and ``E2 = F r_t R_m2 / k_m2``.
    """
    p = params.to_array()
    grad = potential_gradient(p, np.asarray(q, dtype=float))
    F, tau = float(grad[0]), float(grad[1])
    return {
        "F": F,
        "tau": tau,
        "E1": tau / (p[P_KM1] / p[P_RM1]),
        "E2": F * p[P_RT] / (p[P_KM2] / p[P_RM2]),
        "link2_balance_residual": float(grad[2]),
    }
