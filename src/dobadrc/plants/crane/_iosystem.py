"""The crane as a python-control nonlinear I/O system (interoperation)."""

from __future__ import annotations

import numpy as np

from ._equations import CraneParams, state_derivative
from ._statics import flat_output_rows

__all__ = ["crane_iosystem"]


def crane_iosystem(params: CraneParams | None = None, motors: int = 1, name: str = "crane"):
    """The crane plant as a :class:`control.NonlinearIOSystem`.

    Parameters
    ----------
    params : CraneParams, optional
        Defaults to Table I.
    motors : {1, 2}
        Reduced motor model (eq 27, 6 states) or motors with inductance (eq 26, 8 states).
    name : str
        System name.

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``E1``, ``E2`` [V]; outputs ``y1``, ``y2`` (flat outputs of eq 24) and ``x``,
        ``th1``, ``th2``; states ``x, th1, th2, xd, th1d, th2d`` (plus ``i1, i2``).
    """
    import control

    if motors not in (1, 2):
        raise ValueError(f"motors must be 1 or 2 for the voltage-driven I/O system (got {motors})")
    params = params or CraneParams()
    p = params.to_array()
    r1, r3 = flat_output_rows(params)
    states = ["x", "th1", "th2", "xd", "th1d", "th2d"] + (["i1", "i2"] if motors == 2 else [])

    def updfcn(t, x, u, _params):
        return state_derivative(p, np.asarray(x), E1=u[0], E2=u[1], motors=motors)

    def outfcn(t, x, u, _params):
        q = np.asarray(x)[:3]
        return np.array([r1 @ q, r3 @ q, q[0], q[1], q[2]])

    return control.nlsys(
        updfcn,
        outfcn,
        inputs=["E1", "E2"],
        outputs=["y1", "y2", "x", "th1", "th2"],
        states=states,
        name=name,
    )
