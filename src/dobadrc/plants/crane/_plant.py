"""The paper's crane (eq 18-28) as a :class:`~dobadrc.plants.Plant` of the generic engine.

Motor models (SPEC section 2):

===========  ====================================  ========================  =======
``motors``   inputs                                states                    eq
===========  ====================================  ========================  =======
0            ``F`` [N], ``tau`` [N m]              ``q, q'`` (6)             18-23
1            ``E1, E2`` [V], ``F_ext, tau_ext``    ``q, q'`` (6)             26-27
2            ``E1, E2`` [V], ``F_ext, tau_ext``    ``q, q', i1, i2`` (8)     26
===========  ====================================  ========================  =======

With motors, the exogenous generalised forces ``F_ext`` [N] (on the cart) and ``tau_ext``
[N m] (on joint 1) are inputs too, so that a disturbance can enter as a force (SPEC default)
or as a voltage, both as "added to a plant input".  The outputs are the flat outputs of eq 24,
``y1 = r1 . q``, ``y2 = r3 . q``, with the rows ``r1, r3`` of ``M(0)`` of the *nominal*
model (the controllers' knowledge): they are parameters ``y1_x, y1_th1, ...`` of the plant,
fixed when a sweep varies the physical parameters.
"""

from __future__ import annotations

import functools

import numpy as np

from .._base import Plant
from .._kernels import _cfunc
from ._equations import (
    P_G,
    P_K,
    P_KM1,
    P_KM2,
    P_LC2,
    P_M2,
    P_RT,
    PARAM_NAMES,
    CraneParams,
    crane_accelerations,
    motor_forces,
)
from ._statics import flat_output_rows, holding_inputs, rest_pose

__all__ = ["OUTPUT_ROW_NAMES", "PHYSICAL_PARAMS", "UNCERTAIN_PARAMS", "crane_plant"]

OUTPUT_ROW_NAMES = ("y1_x", "y1_th1", "y1_th2", "y2_x", "y2_th1", "y2_th2")
PHYSICAL_PARAMS = PARAM_NAMES
#: what a Monte Carlo or a robust set varies by default: every physical parameter but g
UNCERTAIN_PARAMS = tuple(p for p in PHYSICAL_PARAMS if p != "g")
_R = len(PARAM_NAMES)  # first output-row parameter


def _jit(fn):
    from ..._numba import stable_njit

    return stable_njit(cache=True, inline="always", error_model="numpy")(fn)


_ACC = None


def _helpers():
    global _ACC
    if _ACC is None:
        _ACC = (_jit(crane_accelerations), _jit(motor_forces))
    return _ACC


def _make_f(motors: int):
    acc, mot = _helpers()

    if motors == 0:

        def f_into(t, x, u, p, out):
            Qx, Q1, Jx, J1, di1, di2 = mot(p, x[3], x[4], 0.0, 0.0, 0.0, 0.0, u[0], u[1], 0)
            xdd, th1dd, th2dd = acc(p, x[1], x[2], x[3], x[4], x[5], Qx, Q1, Jx, J1)
            out[0], out[1], out[2] = x[3], x[4], x[5]
            out[3], out[4], out[5] = xdd, th1dd, th2dd

    elif motors == 1:

        def f_into(t, x, u, p, out):
            Qx, Q1, Jx, J1, di1, di2 = mot(p, x[3], x[4], u[0], u[1], 0.0, 0.0, u[2], u[3], 1)
            xdd, th1dd, th2dd = acc(p, x[1], x[2], x[3], x[4], x[5], Qx, Q1, Jx, J1)
            out[0], out[1], out[2] = x[3], x[4], x[5]
            out[3], out[4], out[5] = xdd, th1dd, th2dd

    else:

        def f_into(t, x, u, p, out):
            Qx, Q1, Jx, J1, di1, di2 = mot(p, x[3], x[4], u[0], u[1], x[6], x[7], u[2], u[3], 2)
            xdd, th1dd, th2dd = acc(p, x[1], x[2], x[3], x[4], x[5], Qx, Q1, Jx, J1)
            out[0], out[1], out[2] = x[3], x[4], x[5]
            out[3], out[4], out[5] = xdd, th1dd, th2dd
            out[6], out[7] = di1, di2

    return f_into


def _flat_outputs(t, x, u, p, out):
    out[0] = p[_R] * x[0] + p[_R + 1] * x[1] + p[_R + 2] * x[2]
    out[1] = p[_R + 3] * x[0] + p[_R + 4] * x[1] + p[_R + 5] * x[2]


_FUNCS: dict = {}


def _functions(motors):
    if motors not in _FUNCS:
        _FUNCS[motors] = [_make_f(motors), _flat_outputs, None]
    return _FUNCS[motors]


def _compiled(motors):
    fs = _functions(motors)
    if fs[2] is None:
        fs[2] = (_cfunc(fs[0]), _cfunc(fs[1]))
    return fs[2]


def _kernel_factory(motors):
    """The compiled pair's factory, picklable (a partial of a module-level function)."""
    return functools.partial(_compiled, motors)


def crane_plant(
    params: CraneParams | None = None,
    motors: int = 1,
    nominal: CraneParams | None = None,
    *,
    target=(2.5, 2.5),
) -> Plant:
    """The flexible crane with its motor model, outputs the nominal flat outputs.

    Parameters
    ----------
    params : CraneParams, optional
        Simulated plant (Table I by default).
    motors : {0, 1, 2}
        No motors (inputs ``F, tau``), DC motors with ``L ~ 0`` (eq 27), with inductance
        (eq 26).
    nominal : CraneParams, optional
        The model the flat-output rows come from (default: ``params``).
    target : (float, float)
        End-effector target [m]; only its rest pose seeds the equilibrium solver.

    Returns
    -------
    Plant
        States ``x, th1, th2, xd, th1d, th2d`` [m, rad, m/s, rad/s] (+ ``i1, i2`` [A]);
        outputs ``y1, y2``; bounds ``|x| <= 100 m``, ``|th| <= pi``.
    """
    params = params or CraneParams()
    nominal = nominal or params
    if motors not in (0, 1, 2):
        raise ValueError(f"motors must be 0, 1 or 2 (got {motors!r})")
    r1, r3 = flat_output_rows(nominal)
    p = np.concatenate([params.to_array(), r1, r3])
    states = ["x", "th1", "th2", "xd", "th1d", "th2d"] + (["i1", "i2"] if motors == 2 else [])
    inputs = ("F", "tau") if motors == 0 else ("E1", "E2", "F_ext", "tau_ext")
    bounds = np.full(len(states), np.inf)
    bounds[0], bounds[1], bounds[2] = 100.0, np.pi, np.pi
    th2_hint = float(rest_pose(nominal, *target)[2])
    f_into, h_into, _ = _functions(motors)

    def equilibrium(y_target, pp, driven):
        return _equilibrium(np.asarray(pp, float), y_target, motors, th2_hint)

    return Plant(
        "crane",
        tuple(states),
        inputs,
        ("y1", "y2"),
        PARAM_NAMES + OUTPUT_ROW_NAMES,
        p,
        f_into,
        h_into,
        bounds=bounds,
        equilibrium=equilibrium,
        description=__doc__,
        _factory=_kernel_factory(motors),
    )


def _equilibrium(p, y_target, motors, th2_hint):
    """The rest state with flat outputs ``y_target``: the unactuated link balances
    (``th1 = th2 - m2 g lc2 sin(th2)/k``), ``r1 . q = y1``, ``r3 . q = y2`` (root nearest the
    nominal rest pose); inputs are the holding inputs."""
    from ..._roots import brentq  # scipy's algorithm, without importing scipy.optimize

    r1, r3 = p[_R : _R + 3], p[_R + 3 : _R + 6]
    y1f, y2f = float(y_target[0]), float(y_target[1])
    bgk = p[P_M2] * p[P_G] * p[P_LC2] / p[P_K]

    def pose(th2):
        th1 = th2 - bgk * np.sin(th2)
        x = (y1f - r1[1] * th1 - r1[2] * th2) / r1[0]
        return np.array([x, th1, th2])

    def resid(th2):
        return r3 @ pose(th2) - y2f

    grid = np.linspace(th2_hint - 0.5, th2_hint + 0.5, 201)
    r = r3 @ pose(grid) - y2f
    idx = np.nonzero(np.sign(r[:-1]) != np.sign(r[1:]))[0]
    if idx.size == 0:
        return None
    k = idx[np.argmin(np.abs(grid[idx] - th2_hint))]
    q = pose(brentq(resid, grid[k], grid[k + 1], xtol=1e-14))
    hold = holding_inputs(CraneParams(**dict(zip(PARAM_NAMES, p[:_R], strict=True))), q)
    x = np.zeros(8 if motors == 2 else 6)
    x[:3] = q
    if motors == 0:
        return x, np.array([hold["F"], hold["tau"]])
    if motors == 2:
        x[6], x[7] = hold["tau"] / p[P_KM1], hold["F"] * p[P_RT] / p[P_KM2]  # i = T/k_m
    return x, np.array([hold["E1"], hold["E2"], 0.0, 0.0])
