"""The closed-loop right-hand side, generic over plants and channels (compiled by numba).

The plant enters as two typed function arguments ``f``, ``h`` (C callbacks
``void(t, x*, u*, p*, out*)``, see :mod:`dobadrc.plants.base`); everything else as the named
tuples of :mod:`dobadrc.simulation.arrays`.  For a plant whose functions do not compile, the
reference engine runs the very same source in Python (``loop_rhs.py_func``) with the plant's
in-place Python functions (``loop_rhs_py``: the same source, made by the same factory).

One evaluation at ``(t, s)``::

    y = h(t, x, 0, p)
    per channel c:  r, r^(n) = reference_c(t);  e_c = y[out_c] - r
                    u_c = C_c x_c + D_c e_c  (continuous)   or the held sample (sampled)
                    u[in_c] += ff_c r^(n) + u_c
    per disturbance: u[in_d] += d(t)
    dx = f(t, x, u, p);  x_c' = A_c x_c + b_e e_c + b_u u_c;  ISE_c' = e_c^2
"""

from __future__ import annotations

from collections import namedtuple

import numba
import numpy as np

from ..disturbances import disturbance_value
from ..plants.base import as_pointer
from ..references import reference_value

__all__ = [
    "Work",
    "loop_jacobian",
    "loop_jacobian_py",
    "loop_rhs",
    "loop_rhs_py",
    "make_work",
    "reference_at",
]

_jit = numba.njit(cache=True, error_model="numpy")
_inline = numba.njit(cache=True, error_model="numpy", inline="always")
_ref = _inline(reference_value)
_dist = _inline(disturbance_value)

#: per-integration scratch: inputs, outputs, errors, controller commands, held inputs, and
#: the discrete controllers' next states (sampled mode)
Work = namedtuple("Work", "u y e v held xnext pending")


@_jit
def make_work(sh, ns):
    """Scratch arrays for one integration."""
    nch = sh.ch_out.size
    return Work(
        np.zeros(sh.nu),
        np.zeros(sh.ny),
        np.zeros(nch),
        np.zeros(nch),
        np.zeros(nch),
        np.zeros(ns),
        np.zeros(nch),
    )


@_jit
def reference_at(t, sh, c):
    """``(r, r^(n))`` of channel ``c`` at ``t``."""
    return _ref(
        t,
        c,
        sh.ref_kind[c],
        sh.ref_par,
        sh.ref_c0,
        sh.ref_n0[c],
        sh.ref_cn,
        sh.ref_nn[c],
        sh.ch_order[c],
        sh.tables,
        sh.ref_tab[c, 0],
        sh.ref_tab[c, 1],
    )


def _make_loop_rhs():
    def loop_rhs(t, s, ds, f, h, sh, run, w):
        """Closed-loop right-hand side: writes ``ds = d s / dt`` and, as it goes, the loop's
        signals into ``w`` (inputs ``u``, outputs ``y``, errors ``e``, commands ``v``).

        One body on purpose: numba copies (and reference-counts) every array of a named
        tuple handed to an inlined helper, which measured 3.5x slower on the crane.
        """
        nch = sh.ch_out.size
        for i in range(sh.nu):
            w.u[i] = 0.0
        h(t, as_pointer(s), as_pointer(w.u), as_pointer(run.p), as_pointer(w.y))
        for c in range(nch):
            r, rn = _ref(
                t, c, sh.ref_kind[c], sh.ref_par, sh.ref_c0, sh.ref_n0[c], sh.ref_cn,
                sh.ref_nn[c], sh.ch_order[c], sh.tables, sh.ref_tab[c, 0], sh.ref_tab[c, 1],
            )  # fmt: skip
            e = w.y[sh.ch_out[c]] - r
            w.e[c] = e
            if sh.sampled != 0:  # zero-order hold: the total input is fixed over the sample
                w.u[sh.ch_in[c]] += w.held[c]
                w.v[c] = w.held[c] - run.ff[c] * rn
            else:
                o = run.off[c]
                v = run.cD[c] * e
                for i in range(run.off[c + 1] - o):
                    v += run.cC[c, i] * s[o + i]
                w.v[c] = v
                w.u[sh.ch_in[c]] += run.ff[c] * rn + v
        for k in range(sh.d_kind.size):
            w.u[sh.d_in[k]] += _dist(
                t, k, sh.d_kind[k], sh.d_par, sh.tables, sh.d_tab[k, 0], sh.d_tab[k, 1]
            )
        f(t, as_pointer(s), as_pointer(w.u), as_pointer(run.p), as_pointer(ds))
        for c in range(nch):
            o = run.off[c]
            n = run.off[c + 1] - o
            if sh.sampled != 0:  # discrete controllers change at samples only
                for i in range(n):
                    ds[o + i] = 0.0
            else:
                e, v = w.e[c], w.v[c]
                for i in range(n):
                    acc = run.cBe[c, i] * e + run.cBu[c, i] * v
                    for j in range(n):
                        acc += run.cA[c, i, j] * s[o + j]
                    ds[o + i] = acc
            ds[run.off[nch] + c] = w.e[c] * w.e[c]

    return loop_rhs


def _make_jacobian(rhs):
    def loop_jacobian(t, s, idx, f, h, sh, run, w):
        """Central-difference Jacobian of :func:`loop_rhs` over the states ``idx``."""
        m = idx.size
        J = np.empty((m, m))
        f1 = np.empty(s.size)
        f2 = np.empty(s.size)
        sp = s.copy()
        for col in range(m):
            i = idx[col]
            d = 1e-6 * max(1.0, abs(s[i]))
            sp[i] = s[i] + d
            rhs(t, sp, f1, f, h, sh, run, w)
            sp[i] = s[i] - d
            rhs(t, sp, f2, f, h, sh, run, w)
            sp[i] = s[i]
            for row in range(m):
                J[row, col] = (f1[idx[row]] - f2[idx[row]]) / (2.0 * d)
        return J

    return loop_jacobian


#: compiled forms (plant as C callbacks) ...
loop_rhs = _jit(_make_loop_rhs())
loop_jacobian = _jit(_make_jacobian(loop_rhs))
#: ... and the same source in Python, for plants that do not compile (reference engine)
loop_rhs_py = _make_loop_rhs()
loop_jacobian_py = _make_jacobian(loop_rhs_py)
