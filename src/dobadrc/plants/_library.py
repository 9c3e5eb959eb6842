"""The built-in plants (besides the crane): each states its equations and units, and has an
equilibrium solver.  All are written as plain arithmetic in the in-place form
``f_into(t, x, u, p, out)`` so the compiled engine runs them.

==================  =====  =========================================================
:func:`pendulum`    n = 2  ``m l^2 th'' = u + d - b th' - m g l sin th``; y = th
:func:`dc_motor`    n = 3  ``J w' = K i - b w - tau_L``, ``L i' = V - R i - K w``; y = th
:func:`two_mass`    n = 4  motor and load inertias on a flexible shaft; y = load angle
:func:`chain`       n      ``e^(n) = beta u + xi`` (the paper's nominal plant, eq 2)
==================  =====  =========================================================
"""

from __future__ import annotations

import functools
import math

import numpy as np

from .._validation import MAX_ORDER
from ._base import Plant
from ._kernels import _cfunc
from ._lti import linear_equilibrium

__all__ = ["chain", "dc_motor", "pendulum", "two_mass", "BUILTIN"]


# ------------------------------------------------------------------------------ pendulum
def _pendulum_f(t, x, u, p, out):
    m, ell, b, g = p[0], p[1], p[2], p[3]
    out[0] = x[1]
    out[1] = (u[0] + u[1] - b * x[1] - m * g * ell * math.sin(x[0])) / (m * ell * ell)


def _angle_out(t, x, u, p, out):
    out[0] = x[0]


def pendulum(m=1.0, l=0.5, b=0.1, *, g=9.81, x0=(0.0, 0.0)) -> Plant:
    """A pendulum with viscous friction, driven by a torque (order 2).

    ::

        m l^2 th'' = u + d - b th' - m g l sin(th)        y = th

    States ``th`` [rad] (from the downward vertical), ``w`` [rad/s]; inputs ``u`` [N m]
    (actuator) and ``d`` [N m] (a disturbance torque); parameters ``m`` [kg], ``l`` [m],
    ``b`` [N m s/rad], ``g`` [m/s^2].  Input gain of the order-2 chain: ``beta = 1/(m l^2)``.
    Equilibrium at ``th*``: ``u = m g l sin(th*)``.
    """

    def equilibrium(y, p, driven):
        th = float(y[0]) if np.isfinite(y[0]) else 0.0
        u = np.zeros(2)
        u[driven[0] if driven else 0] = p[0] * p[3] * p[1] * math.sin(th)
        return np.array([th, 0.0]), u

    return Plant(
        "pendulum",
        ("th", "w"),
        ("u", "d"),
        ("th",),
        ("m", "l", "b", "g"),
        np.array([m, l, b, g], float),
        _pendulum_f,
        _angle_out,
        x0=x0,
        bounds=np.array([1e3, 1e5]),
        equilibrium=equilibrium,
        description=pendulum.__doc__,
        _factory=_kernels(_pendulum_f, _angle_out),
    )


# ------------------------------------------------------------------------------ DC motor
def _dc_motor_f(t, x, u, p, out):
    J, b, K, R, L = p[0], p[1], p[2], p[3], p[4]
    out[0] = x[1]
    out[1] = (K * x[2] - b * x[1] - u[1]) / J
    out[2] = (u[0] - R * x[2] - K * x[1]) / L


def dc_motor(J=0.01, b=0.1, K=0.01, *, R=1.0, L=0.5, x0=(0.0, 0.0, 0.0)) -> Plant:
    """A DC motor with armature inductance, position output (order 3).

    ::

        th' = w,   J w' = K i - b w - tau_L,   L i' = V - R i - K w,   y = th

    States ``th`` [rad], ``w`` [rad/s], ``i`` [A]; inputs ``V`` [V] and ``tau_L`` [N m]
    (load torque); parameters ``J`` [kg m^2], ``b`` [N m s], ``K`` [N m/A = V s], ``R``
    [Ohm], ``L`` [H].  Input gain of the order-3 chain: ``beta = K/(J L)``.
    """

    def equilibrium(y, p, driven):
        Jp, bp, Kp, Rp, Lp = p
        Ap = np.array([[0, 1, 0], [0, -bp / Jp, Kp / Jp], [0, -Kp / Lp, -Rp / Lp]])
        Bp = np.array([[0, 0], [0, -1 / Jp], [1 / Lp, 0]])
        return linear_equilibrium(Ap, Bp, np.array([[1.0, 0, 0]]), y, driven)

    return Plant(
        "dc_motor",
        ("th", "w", "i"),
        ("V", "tau_L"),
        ("th",),
        ("J", "b", "K", "R", "L"),
        np.array([J, b, K, R, L], float),
        _dc_motor_f,
        _angle_out,
        x0=x0,
        bounds=np.array([1e4, 1e6, 1e6]),
        equilibrium=equilibrium,
        description=dc_motor.__doc__,
        _factory=_kernels(_dc_motor_f, _angle_out),
    )


# ------------------------------------------------------------------------------ two-mass
def _two_mass_f(t, x, u, p, out):
    J1, J2, k, c, b1, b2 = p[0], p[1], p[2], p[3], p[4], p[5]
    shaft = k * (x[0] - x[2]) + c * (x[1] - x[3])
    out[0] = x[1]
    out[1] = (u[0] - shaft - b1 * x[1]) / J1
    out[2] = x[3]
    out[3] = (shaft - b2 * x[3] + u[1]) / J2


def _load_out(t, x, u, p, out):
    out[0] = x[2]


def two_mass(J1=0.01, J2=0.02, k=5.0, *, c=0.0, b1=0.01, b2=0.01, x0=(0.0,) * 4) -> Plant:
    """A two-mass drive with a flexible shaft, load-position output (order 4).

    ::

        J1 th1'' = u - k (th1 - th2) - c (th1' - th2') - b1 th1'
        J2 th2'' = k (th1 - th2) + c (th1' - th2') - b2 th2' + tau_L        y = th2

    States ``th1, w1`` (motor), ``th2, w2`` (load) [rad, rad/s]; inputs ``u`` [N m] (motor
    torque) and ``tau_L`` [N m] (load torque); parameters ``J1, J2`` [kg m^2], ``k``
    [N m/rad], ``c`` [N m s/rad] (shaft damping), ``b1, b2`` [N m s/rad].  With ``c = 0``
    (default) ``y'''' = beta u + ...`` with ``beta = k/(J1 J2)``; with ``c > 0`` the relative
    degree drops to 3.
    """

    def equilibrium(y, p, driven):
        J1p, J2p, kp, cp, b1p, b2p = p
        A = np.array(
            [
                [0, 1, 0, 0],
                [-kp / J1p, -(cp + b1p) / J1p, kp / J1p, cp / J1p],
                [0, 0, 0, 1],
                [kp / J2p, cp / J2p, -kp / J2p, -(cp + b2p) / J2p],
            ]
        )
        B = np.array([[0, 0], [1 / J1p, 0], [0, 0], [0, 1 / J2p]])
        return linear_equilibrium(A, B, np.array([[0, 0, 1.0, 0]]), y, driven)

    return Plant(
        "two_mass",
        ("th1", "w1", "th2", "w2"),
        ("u", "tau_L"),
        ("th2",),
        ("J1", "J2", "k", "c", "b1", "b2"),
        np.array([J1, J2, k, c, b1, b2], float),
        _two_mass_f,
        _load_out,
        x0=x0,
        bounds=np.full(4, 1e6),
        equilibrium=equilibrium,
        description=two_mass.__doc__,
        _factory=_kernels(_two_mass_f, _load_out),
    )


# ------------------------------------------------------------------------------ chain
@functools.cache
def _chain_functions(n: int):
    def f_into(t, x, u, p, out):
        for i in range(n - 1):
            out[i] = x[i + 1]
        out[n - 1] = p[0] * u[0] + u[1]

    return f_into


#: highest order of :func:`chain`: at n = 25 the DOB+ADRC sensitivities (degree 75) already
#: exceed the rounding bound of :func:`dobadrc.analysis._frequency.evaluate_checked`
MAX_CHAIN_ORDER = MAX_ORDER


def chain(n: int = 2, beta: float = 1.0, x0=None) -> Plant:
    """The integrator chain of eq 2, ``y^(n) = beta u + xi`` (order ``n``).

    States ``y, y', ..., y^(n-1)``; inputs ``u`` and ``xi`` (the total disturbance, added
    directly); parameter ``beta``.  The nominal plant of every dobadrc design: on it the
    closed loops are exactly those of eq 8-15.
    """
    from .._validation import check_order

    n = check_order(n, "chain order n")
    if n > MAX_CHAIN_ORDER:
        raise ValueError(
            f"chain order n must be <= {MAX_CHAIN_ORDER} (got {n}): the design polynomials "
            "of higher orders cannot be evaluated in double precision"
        )
    f_into = _chain_functions(n)

    def equilibrium(y, p, driven):
        x = np.zeros(n)
        x[0] = float(y[0]) if np.isfinite(y[0]) else 0.0
        return x, np.zeros(2)

    return Plant(
        f"chain{n}",
        tuple(f"y_d{k}" for k in range(n)),
        ("u", "xi"),
        ("y",),
        ("beta",),
        np.array([beta], float),
        f_into,
        _angle_out,
        x0=x0,
        equilibrium=equilibrium,
        description=chain.__doc__,
        _factory=_kernels(f_into, _angle_out),
    )


_COMPILED: dict = {}


def _compiled_pair(f, h):
    if (f, h) not in _COMPILED:
        _COMPILED[(f, h)] = (_cfunc(f), _cfunc(h))
    return _COMPILED[(f, h)]


def _kernels(f, h):
    """A factory of the compiled ``(f, h)`` pair, compiled once per process (disk-cached);
    a ``functools.partial`` of module-level names, so that a plant pickles (Dask workers)."""
    return functools.partial(_compiled_pair, f, h)


BUILTIN = {"pendulum": pendulum, "dc_motor": dc_motor, "two_mass": two_mass, "chain": chain}
