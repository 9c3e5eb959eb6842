"""The flexible moving crane of paper section III (Fig. 3), with its DC motors.

Generalised coordinates ``q = (x, th1, th2)``: cart position [m] and link angles [rad] from
the *upward* vertical (``q = 0`` is the upright, open-loop unstable pose).  Inputs: force ``F``
[N] on the cart and torque ``tau`` [N m] on joint 1, produced by two DC motors with
voltages ``E2`` (wheel of radius ``rt``, ``thm2 = x/rt``, ``F = tau_m2/rt``) and ``E1`` (joint 1,
``thm1 = th1``, ``tau = tau_m1``).  The second joint is unactuated, with a torsional spring ``k``::

              (X, Y)  end effector
               o
              /  link 2 (m2, L2, lc2, I2)
             /
            o  spring k                 X = x + L1 sin th1 + L2 sin th2
           /   link 1 (m1, L1, lc1, I1) Y = L1 cos th1 + L2 cos th2
          /  <- tau (motor 1)
    [====o====]  cart M  -> F (motor 2 on a wheel of radius rt)
    -----------------------------> x

Lagrangian (eq 18-20, with the ``L1^2`` eq 22 lost restored)::

    M(q) q'' + h(q, q') + dV/dq = B (F, tau),   B = [[1, 0], [0, 1], [0, 0]]

This module holds the parameters, the equations of motion as pure array functions
(vectorised over any leading batch shape), energies and kinematics; the linearisation, flat
outputs, gains and rest poses are in :mod:`dobadrc.plants.crane._statics`.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields, replace

import numpy as np

__all__ = [
    "CraneParams",
    "PARAM_NAMES",
    "crane_accelerations",
    "motor_forces",
    "end_effector",
    "kinetic_energy",
    "mass_matrix",
    "potential_energy",
    "potential_hessian",
    "state_derivative",
]


#: the largest magnitude a crane parameter may take (SI units); beyond it the equations of
#: motion and the flat outputs overflow or lose every digit
MAX_PARAMETER = 1e6


@dataclass(frozen=True)
class CraneParams:
    """Crane and motor parameters; defaults are the paper's Table I.

    Attributes
    ----------
    M, m1, m2 : float
        Cart, link-1 and link-2 masses [kg].
    lc1, L1, lc2, L2 : float
        Centre-of-mass distances and lengths of links 1 and 2 [m].
    I1, I2 : float
        Link inertias about their centres of mass [kg m^2].
    k : float
        Torsional spring between the links [N m/rad].
    g : float
        Gravity [m/s^2] (Table I: 9.85).
    rt : float
        Radius of the cart wheel driven by motor 2 [m].
    km1, Rm1, Bm1, Jm1, Lm1 : float
        Motor 1 (joint 1): torque constant [N m/A], resistance [Ohm], viscous friction
        [N m s], rotor inertia [kg m^2], inductance [H].
    km2, Rm2, Bm2, Jm2, Lm2 : float
        Motor 2 (cart wheel), same units.
    """

    M: float = 400.0
    m1: float = 100.0
    m2: float = 50.0
    lc1: float = 0.75
    L1: float = 2.0
    lc2: float = 0.75
    L2: float = 1.5
    k: float = 800.0
    I1: float = 0.5
    I2: float = 0.3
    g: float = 9.85
    rt: float = 0.25
    km1: float = 3.61
    Rm1: float = 1.76
    Bm1: float = 0.1
    Jm1: float = 0.01
    Lm1: float = 0.658e-3
    km2: float = 3.61
    Rm2: float = 1.76
    Bm2: float = 0.1
    Jm2: float = 0.01
    Lm2: float = 0.658e-3

    def __post_init__(self):
        for f in fields(self):
            v = getattr(self, f.name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f"crane parameter {f.name} must be a finite number (got {v!r})")
            if f.name != "g" and v <= 0:
                raise ValueError(f"crane parameter {f.name} must be > 0 (got {v!r})")
            if not 1e-9 <= abs(v) <= MAX_PARAMETER and not (f.name == "g" and v == 0.0):
                raise ValueError(
                    f"crane parameter {f.name} = {v!r} is outside [1e-9, {MAX_PARAMETER:g}] "
                    "(SI units; Table I spans 5e-4 .. 550): the equations would overflow"
                )
            object.__setattr__(self, f.name, float(v))

    def replace(self, **changes) -> CraneParams:
        """A copy with some parameters changed (unknown names raise ``ValueError``)."""
        unknown = set(changes) - set(PARAM_NAMES)
        if unknown:
            raise ValueError(
                f"unknown crane parameter(s) {', '.join(sorted(unknown))}; "
                f"known: {', '.join(PARAM_NAMES)}"
            )
        return replace(self, **changes)

    def to_array(self) -> np.ndarray:
        """Parameters as a float array in :data:`PARAM_NAMES` order (for compiled kernels)."""
        return np.array([getattr(self, n) for n in PARAM_NAMES], dtype=float)

    def as_dict(self) -> dict:
        """Parameters as a plain dict."""
        return asdict(self)


PARAM_NAMES = tuple(f.name for f in fields(CraneParams))
_I = {name: i for i, name in enumerate(PARAM_NAMES)}
# indices into the parameter array (module constants: compiled kernels freeze them)
P_M, P_M1, P_M2, P_LC1, P_L1, P_LC2, P_L2, P_K, P_I1, P_I2, P_G, P_RT = range(12)
P_KM1, P_RM1, P_BM1, P_JM1, P_LM1, P_KM2, P_RM2, P_BM2, P_JM2, P_LM2 = range(12, 22)
assert _I["Lm2"] == P_LM2 and _I["rt"] == P_RT


# ------------------------------------------------------------------ equations of motion
def mass_matrix(p, th1, th2):
    """Entries ``(m11, m12, m13, m22, m23, m33)`` of the symmetric ``M(q)`` (eq 19, fixed).

    ``p`` is :meth:`CraneParams.to_array`; angles may be arrays of any shape.
    """
    a = p[P_L1] * p[P_M2] + p[P_LC1] * p[P_M1]
    m11 = p[P_M] + p[P_M1] + p[P_M2] + 0.0 * th1
    m12 = a * np.cos(th1)
    m13 = p[P_LC2] * p[P_M2] * np.cos(th2)
    m22 = p[P_M2] * p[P_L1] ** 2 + p[P_M1] * p[P_LC1] ** 2 + p[P_I1] + 0.0 * th1
    m23 = p[P_L1] * p[P_LC2] * p[P_M2] * np.cos(th1 - th2)
    m33 = p[P_M2] * p[P_LC2] ** 2 + p[P_I2] + 0.0 * th1
    return m11, m12, m13, m22, m23, m33


def crane_accelerations(p, th1, th2, xd, th1d, th2d, Qx, Q1, Jx, J1):
    """Accelerations ``(x'', th1'', th2'')`` from the generalised forces.

    Solves ``(M(q) + diag(Jx, J1, 0)) q'' = (Qx, Q1, 0) - h(q, q') - dV/dq``.

    Parameters
    ----------
    p : numpy.ndarray
        Parameter array (:meth:`CraneParams.to_array`).
    th1, th2, xd, th1d, th2d : float or numpy.ndarray
        Angles [rad] and velocities [m/s, rad/s] (``x`` itself does not enter).
    Qx, Q1 : float or numpy.ndarray
        Generalised force on the cart [N] and torque on joint 1 [N m], damping included.
    Jx, J1 : float
        Added inertia on x [kg] and on th1 [kg m^2] (motor rotors; 0 without motors).

    Returns
    -------
    tuple of 3 arrays
        ``x''`` [m/s^2], ``th1''``, ``th2''`` [rad/s^2].
    """
    a = p[P_L1] * p[P_M2] + p[P_LC1] * p[P_M1]
    b = p[P_LC2] * p[P_M2]
    c = p[P_L1] * p[P_LC2] * p[P_M2]
    s1, c1 = np.sin(th1), np.cos(th1)
    s2, c2 = np.sin(th2), np.cos(th2)
    s12 = s1 * c2 - c1 * s2  # sin(th1 - th2)
    c12 = c1 * c2 + s1 * s2  # cos(th1 - th2)
    m11 = p[P_M] + p[P_M1] + p[P_M2] + Jx
    m12 = a * c1
    m13 = b * c2
    m22 = p[P_M2] * p[P_L1] ** 2 + p[P_M1] * p[P_LC1] ** 2 + p[P_I1] + J1
    m23 = c * c12
    m33 = p[P_M2] * p[P_LC2] ** 2 + p[P_I2]
    g, k = p[P_G], p[P_K]
    spring = k * (th2 - th1)
    # right-hand side: Q - h - dV/dq   (h: Coriolis/centrifugal, see module docstring)
    r1 = Qx + a * s1 * th1d * th1d + b * s2 * th2d * th2d
    r2 = Q1 - c * s12 * th2d * th2d + a * g * s1 + spring
    r3 = c * s12 * th1d * th1d + b * g * s2 - spring
    # symmetric 3x3 solve by cofactors
    A11 = m22 * m33 - m23 * m23
    A12 = m13 * m23 - m12 * m33
    A13 = m12 * m23 - m13 * m22
    A22 = m11 * m33 - m13 * m13
    A23 = m12 * m13 - m11 * m23
    A33 = m11 * m22 - m12 * m12
    inv_det = 1.0 / (m11 * A11 + m12 * A12 + m13 * A13)
    xdd = (A11 * r1 + A12 * r2 + A13 * r3) * inv_det
    th1dd = (A12 * r1 + A22 * r2 + A23 * r3) * inv_det
    th2dd = (A13 * r1 + A23 * r2 + A33 * r3) * inv_det
    return xdd, th1dd, th2dd


def motor_forces(p, xd, th1d, E1, E2, i1, i2, F_ext, tau_ext, motors):
    """Generalised forces from the DC motors (paper eq 26-27), plus external forces.

    Motor 1 drives joint 1 (``thm1 = th1``, ``tau = tau_m1``); motor 2 drives the cart wheel
    (``thm2 = x / rt``, ``F = tau_m2 / rt``).  With ``L_m ~ 0`` (eq 27)::

        tau_m = (k_m / R_m) E - (B_m + k_m^2 / R_m) thm' - J_m thm''

    and with the inductance (eq 26)::

        L_m i' = E - R_m i - k_m thm'        tau_m = k_m i - B_m thm' - J_m thm''

    The rotor inertia terms are returned as added inertias ``Jx = J_m2 / rt^2`` [kg] and
    ``J1 = J_m1`` [kg m^2] for :func:`crane_accelerations`.  Units: E [V], i [A], forces [N],
    torques [N m].  Pure arithmetic, so compiled kernels reuse it.

    Parameters
    ----------
    p : numpy.ndarray
        Parameter array.
    xd, th1d : float or numpy.ndarray
        Cart and joint-1 velocities [m/s, rad/s].
    E1, E2 : float or numpy.ndarray
        Motor voltages [V].
    i1, i2 : float or numpy.ndarray
        Armature currents [A] (used only for ``motors=2``).
    F_ext, tau_ext : float or numpy.ndarray
        External force on the cart [N] and torque on joint 1 [N m].
    motors : {0, 1, 2}
        0: no motors (voltages ignored, only external forces act); 1: eq 27; 2: eq 26.

    Returns
    -------
    tuple
        ``(Qx, Q1, Jx, J1, di1, di2)``: generalised forces, added inertias, current rates [A/s].
    """
    if motors == 0:
        return F_ext + 0.0 * xd, tau_ext + 0.0 * th1d, 0.0, 0.0, 0.0 * xd, 0.0 * xd
    rt = p[P_RT]
    w2 = xd / rt  # wheel speed [rad/s]
    Jx = p[P_JM2] / (rt * rt)
    J1 = p[P_JM1]
    if motors == 1:
        Qx = (p[P_KM2] / p[P_RM2] * E2 - (p[P_BM2] + p[P_KM2] ** 2 / p[P_RM2]) * w2) / rt + F_ext
        Q1 = p[P_KM1] / p[P_RM1] * E1 - (p[P_BM1] + p[P_KM1] ** 2 / p[P_RM1]) * th1d + tau_ext
        return Qx, Q1, Jx, J1, 0.0 * xd, 0.0 * xd
    Qx = (p[P_KM2] * i2 - p[P_BM2] * w2) / rt + F_ext
    Q1 = p[P_KM1] * i1 - p[P_BM1] * th1d + tau_ext
    di1 = (E1 - p[P_RM1] * i1 - p[P_KM1] * th1d) / p[P_LM1]
    di2 = (E2 - p[P_RM2] * i2 - p[P_KM2] * w2) / p[P_LM2]
    return Qx, Q1, Jx, J1, di1, di2


def state_derivative(p, state, E1=0.0, E2=0.0, F_ext=0.0, tau_ext=0.0, motors=1):
    """Right-hand side of the plant, vectorised over a leading batch shape.

    Parameters
    ----------
    p : numpy.ndarray
        Parameter array.
    state : numpy.ndarray
        ``(..., 6)`` as ``(x, th1, th2, x', th1', th2')`` for ``motors`` in {0, 1}, or
        ``(..., 8)`` with the armature currents ``(i1, i2)`` appended for ``motors=2``
        (motors with inductance, eq 26).
    E1, E2 : float or numpy.ndarray
        Motor voltages [V] (ignored for ``motors=0``).
    F_ext, tau_ext : float or numpy.ndarray
        External generalised force [N] and torque [N m] (forces for ``motors=0``).
    motors : {0, 1, 2}
        Plant model: no motors, motors with ``L_m ~ 0`` (default), motors with inductance.

    Returns
    -------
    numpy.ndarray
        Time derivative, same shape as ``state``.
    """
    state = np.asarray(state, dtype=float)
    th1, th2 = state[..., 1], state[..., 2]
    xd, th1d, th2d = state[..., 3], state[..., 4], state[..., 5]
    if motors not in (0, 1, 2):
        raise ValueError(f"motors must be 0, 1 or 2 (got {motors!r})")
    out = np.empty_like(state)
    i1 = state[..., 6] if motors == 2 else 0.0
    i2 = state[..., 7] if motors == 2 else 0.0
    Qx, Q1, Jx, J1, di1, di2 = motor_forces(p, xd, th1d, E1, E2, i1, i2, F_ext, tau_ext, motors)
    if motors == 2:
        out[..., 6], out[..., 7] = di1, di2
    xdd, th1dd, th2dd = crane_accelerations(p, th1, th2, xd, th1d, th2d, Qx, Q1, Jx, J1)
    out[..., 0], out[..., 1], out[..., 2] = xd, th1d, th2d
    out[..., 3], out[..., 4], out[..., 5] = xdd, th1dd, th2dd
    return out


# ------------------------------------------------------------------ energy and kinematics
def kinetic_energy(p, state, motors=False):
    """Kinetic energy ``1/2 q'^T M(q) q'`` [J] (plus the motor rotors' if ``motors``)."""
    state = np.asarray(state, dtype=float)
    th1, th2 = state[..., 1], state[..., 2]
    v = state[..., 3:6]
    m11, m12, m13, m22, m23, m33 = mass_matrix(p, th1, th2)
    if motors:
        m11 = m11 + p[P_JM2] / p[P_RT] ** 2
        m22 = m22 + p[P_JM1]
    x, y, z = v[..., 0], v[..., 1], v[..., 2]
    return 0.5 * (m11 * x * x + m22 * y * y + m33 * z * z) + m12 * x * y + m13 * x * z + m23 * y * z


def potential_energy(p, q):
    """Potential energy ``V(q)`` of eq 20 [J] (gravity and spring)."""
    q = np.asarray(q, dtype=float)
    th1, th2 = q[..., 1], q[..., 2]
    return (
        p[P_M1] * p[P_G] * p[P_LC1] * np.cos(th1)
        + p[P_M2] * p[P_G] * (p[P_L1] * np.cos(th1) + p[P_LC2] * np.cos(th2))
        + 0.5 * p[P_K] * (th2 - th1) ** 2
    )


def potential_gradient(p, q):
    """``dV/dq`` [N, N m, N m]."""
    q = np.asarray(q, dtype=float)
    th1, th2 = q[..., 1], q[..., 2]
    a = p[P_M1] * p[P_LC1] + p[P_M2] * p[P_L1]
    b = p[P_M2] * p[P_LC2]
    spring = p[P_K] * (th2 - th1)
    return np.stack(
        [0.0 * th1, -a * p[P_G] * np.sin(th1) - spring, -b * p[P_G] * np.sin(th2) + spring], -1
    )


def potential_hessian(p, q=(0.0, 0.0, 0.0)):
    """Hessian of ``V`` at ``q`` (3x3); at ``q = 0`` it is the ``K`` of eq 21-23."""
    th1, th2 = float(q[1]), float(q[2])
    a = p[P_M1] * p[P_LC1] + p[P_M2] * p[P_L1]
    b = p[P_M2] * p[P_LC2]
    k = p[P_K]
    return np.array(
        [
            [0.0, 0.0, 0.0],
            [0.0, k - a * p[P_G] * np.cos(th1), -k],
            [0.0, -k, k - b * p[P_G] * np.cos(th2)],
        ]
    )


def end_effector(p, q):
    """End-effector position ``(X, Y)`` [m] of the link tip."""
    q = np.asarray(q, dtype=float)
    x, th1, th2 = q[..., 0], q[..., 1], q[..., 2]
    X = x + p[P_L1] * np.sin(th1) + p[P_L2] * np.sin(th2)
    Y = p[P_L1] * np.cos(th1) + p[P_L2] * np.cos(th2)
    return X, Y
