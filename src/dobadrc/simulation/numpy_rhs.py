"""A readable numpy right-hand side of the closed loop (the "plain scipy loop" baseline).

Written from the design objects and :func:`dobadrc.plants.state_derivative` with no compiled
code, it serves as an independent check of the kernel's right-hand side and as the baseline
of ``benchmarks/bench_engine.py``.  It covers the SPEC disturbance waveform and no-motor or
reduced-motor plants.
"""

from __future__ import annotations

import numpy as np

from ..plants import state_derivative
from . import kernel as K
from .closed_loop import RunSetup

__all__ = ["make_numpy_rhs"]


def make_numpy_rhs(setup: RunSetup):
    """Return ``f(t, s) -> ds`` for ``setup`` (SPEC waveform or none; motors 0 or 1)."""
    sc = setup.scenario
    if sc.motor_model == 2 or (sc.disturbance != "none" and sc.waveform != "spec"):
        raise ValueError("the numpy baseline covers the SPEC waveform with motor models 0, 1")
    l1, l2 = setup.systems
    b1, b2 = setup.betas
    r1, r3 = setup.cv[K.CV_R1 : K.CV_R1 + 3], setup.cv[K.CV_R3 : K.CV_R3 + 3]
    (y1i, y1f), (y2i, y2f) = (0.0, setup.y_final[0]), (0.0, setup.y_final[1])
    c0, c2, c4 = setup.psi
    t0, tf = sc.t0, sc.tf
    T = tf - t0
    n1, n2 = l1.nstates, l2.nstates
    iu1, iu2 = l1.index("u"), l2.index("u")
    p = setup.p

    def xi(t):
        if sc.disturbance == "none":
            return 0.0, 0.0
        w = np.exp(-(np.sin(0.2 * t) ** 2)) * np.sin(4 * t) * np.cos(t)
        step = 1.0 if t >= 5.0 else 0.0
        return 10 * w + 5 * step, w + 0.5 * step

    def f(t, s):
        tau = min(max((t - t0) / T, 0.0), 1.0)
        inside = 1.0 if t0 < t < tf else 0.0
        y1s = y1i + (y1f - y1i) * np.polyval(c0, tau)
        y2s = y2i + (y2f - y2i) * np.polyval(c0, tau)
        y1s2 = inside * (y1f - y1i) * np.polyval(c2, tau) / T**2
        y2s4 = inside * (y2f - y2i) * np.polyval(c4, tau) / T**4
        q = s[:3]
        e1, e2 = r1 @ q - y1s, r3 @ q - y2s
        x1 = s[K.S_C1 : K.S_C1 + n1]
        x2 = s[K.S_C2 : K.S_C2 + n2]
        u1 = l1.C[iu1] @ x1 + l1.D[iu1, 0] * e1
        u2 = l2.C[iu2] @ x2 + l2.D[iu2, 0] * e2
        E2 = y1s2 / b1 + u1
        E1 = y2s4 / b2 + u2
        d1, d2 = xi(t)
        F_ext = tau_ext = 0.0
        if sc.disturbance == "force" or sc.motor_model == 0:
            F_ext, tau_ext = d1, d2
            if sc.motor_model == 0:
                F_ext, tau_ext = F_ext + E2, tau_ext + E1
        else:
            E1, E2 = E1 + d2, E2 + d1
        ds = np.zeros(K.NS)
        ds[:6] = state_derivative(p, s[:6], E1, E2, F_ext, tau_ext, motors=sc.motor_model)
        ds[K.S_C1 : K.S_C1 + n1] = l1.A @ x1 + l1.B @ np.array([e1, u1])
        ds[K.S_C2 : K.S_C2 + n2] = l2.A @ x2 + l2.B @ np.array([e2, u2])
        ds[K.S_ISE1], ds[K.S_ISE2] = e1 * e1, e2 * e2
        return ds

    return f
