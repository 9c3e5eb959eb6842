"""The closed-loop right-hand side, generic over plants and channels (compiled by numba).

The plant enters as two typed function arguments ``f``, ``h`` (C callbacks
``void(t, x*, u*, p*, out*)``, see :mod:`dobadrc.plants._base`); the run's data as a
:data:`View`: the named arrays of :mod:`dobadrc.loop._arrays` and the scratch
:data:`Work`, seen through raw pointers (flat, row-major).  Pointers carry no reference
counts: handing the named tuples of arrays themselves to the hot loop measured 3x slower
(numba counts references of every array of a tuple it passes or inlines).  In Python the
same source runs on flat array views (``as_pointer`` is ``np.ravel`` there), for plants
whose functions do not compile (``loop_rhs_py``).

One evaluation at ``(t, s)``::

    y = h(t, x, 0, p)
    per channel c:  r, r^(n) = reference_c(t);  e_c = y[out_c] - r
                    m_c = measured y[out_c] - r  (= e_c without noise, dobadrc.noise)
                    u_c = C_c x_c + D_c m_c  (continuous)   or the held sample (sampled)
                    u[in_c] += ff_c r^(n) + u_c
    per disturbance: u[in_d] += d(t)
    dx = f(t, x, u, p);  x_c' = A_c x_c + b_e m_c + b_u u_c;  ISE_c' = e_c^2

``A_c x_c`` runs over the nonzero entries only (:func:`~dobadrc.loop._arrays.compressed_rows`).
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np

from .._numba import stable_njit
from ..disturbances import DIST_SPEC, disturbance_value, spec_waveform
from ..noise import NOISE_NONE, measured
from ..plants._base import as_pointer
from ..references import reference_value

__all__ = [
    "View",
    "Work",
    "init_modes",
    "loop_rhs",
    "loop_rhs_arrays",
    "loop_rhs_py",
    "loop_signals",
    "plant_matrices_callable",
    "sc_reference",
    "make_view",
    "make_work",
    "plant_matrices",
    "reference_at",
]

_jit = stable_njit(cache=True, error_model="numpy")
_inline = stable_njit(cache=True, error_model="numpy", inline="always")
_ref = _inline(reference_value)
_dist = _inline(disturbance_value)
_spec = _inline(spec_waveform)
_measured = _inline(measured)

#: per-integration scratch: inputs, outputs, errors, controller commands, held inputs, the
#: discrete controllers' next states and pending commands (sampled mode), the errors of
#: the measurements the controllers read (noise, continuous mode), and for continuous input
#: limits (:mod:`dobadrc.simulation._switching`) the total commands, the feedback parts as
#: applied, the saturation modes and the total commands at a step's start and end
Work = namedtuple("Work", "u y e v held xnext pending em utot ua mode ut0 ut1")

#: what the right-hand side reads, as pointers (compiled) or flat views (Python)
View = namedtuple(
    "View",
    "nch nd nu sampled m ncol ch_out ch_in ch_order ref_kind ref_par ref_c0 ref_n0 ref_cn "
    "ref_nn ref_tab d_kind d_in d_par d_tab tables p off ff aN aJ aV cBe cBu cC cD u y e v held "
    "nx bounds spec n_kind n_par n_tab noisy em nlim lim_lo lim_hi obs_cmd utot ua mode ut0 ut1 "
    "mixed mix u_off",
)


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
        np.zeros(nch),
        np.zeros(nch),
        np.zeros(nch),
        np.zeros(nch),
        np.zeros(nch),
        np.zeros(nch),
    )


def _make_view(sh, run, w):
    return View(
        sh.ch_out.size, sh.d_kind.size, sh.nu, sh.sampled, run.cA.shape[1], sh.ref_c0.shape[1],
        as_pointer(sh.ch_out), as_pointer(sh.ch_in), as_pointer(sh.ch_order),
        as_pointer(sh.ref_kind), as_pointer(sh.ref_par), as_pointer(sh.ref_c0),
        as_pointer(sh.ref_n0), as_pointer(sh.ref_cn), as_pointer(sh.ref_nn),
        as_pointer(sh.ref_tab), as_pointer(sh.d_kind), as_pointer(sh.d_in),
        as_pointer(sh.d_par), as_pointer(sh.d_tab), as_pointer(sh.tables),
        as_pointer(run.p), as_pointer(run.off), as_pointer(run.ff), as_pointer(run.aN),
        as_pointer(run.aJ), as_pointer(run.aV),
        as_pointer(run.cBe), as_pointer(run.cBu), as_pointer(run.cC), as_pointer(run.cD),
        as_pointer(w.u), as_pointer(w.y), as_pointer(w.e), as_pointer(w.v), as_pointer(w.held),
        sh.bounds.size, as_pointer(sh.bounds), _any_of(sh.d_kind, DIST_SPEC),
        as_pointer(sh.n_kind), as_pointer(sh.n_par), as_pointer(sh.n_tab),
        _any_but(sh.n_kind, NOISE_NONE), as_pointer(w.em),
        _limited(sh), as_pointer(sh.lim_lo), as_pointer(sh.lim_hi), as_pointer(sh.obs_cmd),
        as_pointer(w.utot), as_pointer(w.ua), as_pointer(w.mode), as_pointer(w.ut0),
        as_pointer(w.ut1), sh.mixed, as_pointer(sh.mix), as_pointer(sh.u_off),
    )  # fmt: skip


def _any_of(kinds, kind):
    for k in range(kinds.size):
        if kinds[k] == kind:
            return 1
    return 0


def _limited(sh):
    """1 where a continuous run has a finite input limit (the saturation modes are on)."""
    if sh.sampled != 0:
        return 0
    for c in range(sh.lim_lo.size):
        if sh.lim_lo[c] > -np.inf or sh.lim_hi[c] < np.inf:
            return 1
    return 0


def _any_but(kinds, kind):
    for k in range(kinds.size):
        if kinds[k] != kind:
            return 1
    return 0


#: the view of ``(shared, run, work)``: pointers in compiled code (the arrays must outlive
#: it: they do, as arguments of the integrating function), flat views in Python
_any_of = _inline(_any_of)
_any_but = _inline(_any_but)
_limited = _inline(_limited)
make_view = _inline(_make_view)
make_view_py = _make_view


@_jit
def reference_at(t, v, c):
    """``(r, r^(n))`` of channel ``c`` at ``t``."""
    return _ref(
        t, c, v.ref_kind[c], v.ref_par, v.ref_c0, v.ref_n0[c], v.ref_cn, v.ref_nn[c], v.ncol,
        v.ch_order[c], v.tables, v.ref_tab[2 * c], v.ref_tab[2 * c + 1],
    )  # fmt: skip


@_inline
def init_modes(v):
    """Saturation modes of the limited continuous channels from the commands ``v.utot`` of
    a fresh evaluation (:mod:`dobadrc.simulation._switching`): +1 above ``hi``, -1 below
    ``lo``, 0 between; keeps them as the next step's start commands ``v.ut0``.  Returns
    whether any mode changed (the caller evaluates again)."""
    changed = False
    for c in range(v.nch):
        u = v.utot[c]
        md = 1.0 if u > v.lim_hi[c] else (-1.0 if u < v.lim_lo[c] else 0.0)
        if md != v.mode[c]:
            v.mode[c] = md
            changed = True
        v.ut0[c] = u
    return changed


@_inline
def _mix_into(v, c, total):
    """Channel ``c``'s total into the plant inputs through the groups' mixing
    (:mod:`dobadrc.loop._groups`: column ``c`` of ``mix``, zeros skipped)."""
    nch = v.nch
    for j in range(v.nu):
        mj = v.mix[j * nch + c]
        if mj != 0.0:
            v.u[j] += mj * total


def _make_loop_rhs(ref, dist, spec, meas, mix_into):
    def loop_rhs(t, s, ds, f, h, v):
        """Closed-loop right-hand side: writes ``ds = d s / dt`` and, as it goes, the loop's
        signals into the work arrays (inputs ``u``, outputs ``y``, errors ``e``, commands
        ``v``)."""
        nch = v.nch
        m = v.m
        for i in range(v.nu):
            v.u[i] = 0.0
        h(t, as_pointer(s), v.u, v.p, v.y)
        for c in range(nch):
            r, rn = ref(
                t, c, v.ref_kind[c], v.ref_par, v.ref_c0, v.ref_n0[c], v.ref_cn, v.ref_nn[c],
                v.ncol, v.ch_order[c], v.tables, v.ref_tab[2 * c], v.ref_tab[2 * c + 1],
            )  # fmt: skip
            yc = v.y[v.ch_out[c]]
            e = yc - r
            v.e[c] = e
            if v.sampled != 0:  # zero-order hold: the total input is fixed over the sample
                if v.mixed == 0:
                    v.u[v.ch_in[c]] += v.held[c]
                else:
                    mix_into(v, c, v.held[c])
                v.v[c] = v.held[c] - v.ff[c] * rn
            else:
                if v.noisy != 0 and v.n_kind[c] != NOISE_NONE:  # what the controller reads
                    e = meas(yc, t, 0, v.n_kind[c], v.n_par[2 * c], v.n_par[2 * c + 1],
                             v.tables, v.n_tab[2 * c], v.n_tab[2 * c + 1]) - r  # fmt: skip
                v.em[c] = e
                o = v.off[c]
                uc = v.cD[c] * e
                for i in range(v.off[c + 1] - o):
                    uc += v.cC[c * m + i] * s[o + i]
                v.v[c] = uc
                if v.nlim == 0 and v.mixed == 0:
                    v.u[v.ch_in[c]] += v.ff[c] * rn + uc
                elif v.nlim == 0:
                    mix_into(v, c, v.ff[c] * rn + uc)
                else:  # saturation (dobadrc.simulation._switching): the mode picks the input
                    ut = v.ff[c] * rn + uc
                    v.utot[c] = ut
                    md = v.mode[c]
                    ui = v.lim_hi[c] if md > 0.0 else (v.lim_lo[c] if md < 0.0 else ut)
                    v.ua[c] = uc if v.obs_cmd[c] != 0 else ui - v.ff[c] * rn
                    v.u[v.ch_in[c]] += ui
        if v.mixed != 0:  # the groups' known drift, -B_hat^-1 f_hat
            for j in range(v.nu):
                v.u[j] += v.u_off[j]
        wspec = spec(t) if v.spec != 0 else 0.0  # shared by every SPEC waveform
        for k in range(v.nd):
            v.u[v.d_in[k]] += dist(
                t, k, v.d_kind[k], v.d_par, v.tables, v.d_tab[2 * k], v.d_tab[2 * k + 1], wspec
            )
        f(t, as_pointer(s), v.u, v.p, as_pointer(ds))
        for c in range(nch):
            o = v.off[c]
            n = v.off[c + 1] - o
            if v.sampled != 0:  # discrete controllers change at samples only
                for i in range(n):
                    ds[o + i] = 0.0
            else:
                e, uc = v.em[c], (v.v[c] if v.nlim == 0 else v.ua[c])
                for i in range(n):  # the row's nonzero entries only (arrays.compressed_rows)
                    r = c * m + i
                    acc = v.cBe[r] * e + v.cBu[r] * uc
                    for k in range(v.aN[r]):
                        acc += v.aV[r * m + k] * s[o + v.aJ[r * m + k]]
                    ds[o + i] = acc
            ds[v.off[nch] + c] = v.e[c] * v.e[c]

    return loop_rhs


#: compiled form (plant as C callbacks) and the same source in Python (reference engine for
#: plants that do not compile)
loop_rhs = _jit(_make_loop_rhs(_ref, _dist, _spec, _measured, _mix_into))
loop_rhs_py = _make_loop_rhs(reference_value, disturbance_value, spec_waveform, measured,
                             _mix_into.py_func)  # fmt: skip


@_jit
def loop_rhs_arrays(t, s, ds, f, h, sh, run, w):
    """:func:`loop_rhs` from the named arrays (for callers in Python: scipy, signals)."""
    loop_rhs(t, s, ds, f, h, make_view(sh, run, w))


@_jit
def loop_signals(ts, states, holds, Ts, f, h, sh, run, w, out):
    """:func:`loop_rhs` along a recorded trajectory, in one compiled loop: at every sample
    ``k`` (with the sample held at ``t_k`` when ``Ts > 0``) the plant inputs, outputs,
    errors, feedback commands and references, into ``out = (U, Y, E, V, R, RN)``."""
    U, Y, E, V, R, RN = out
    vw = make_view(sh, run, w)
    ds = np.empty(states.shape[1])
    for k in range(ts.size):
        t = ts[k]
        if Ts > 0.0:
            j = min(int(np.floor(t / Ts + 1e-9)), holds.shape[0] - 1)
            w.held[:] = holds[j, :, 0]
        loop_rhs(t, states[k], ds, f, h, vw)
        if vw.nlim != 0 and init_modes(vw):  # the sample's saturation modes
            loop_rhs(t, states[k], ds, f, h, vw)
        U[k] = w.u
        Y[k] = w.y
        E[k] = w.e
        V[k] = w.v
        for c in range(R.shape[1]):
            R[k, c], RN[k, c] = reference_at(t, vw, c)


def _make_plant_matrices(rhs, view):
    def plant_matrices(t, s, held, f, h, sh, run, w):
        """``(A, B, C)``: central differences (step ``1e-6 max(1, |.|)``) of the plant rows of
        :func:`loop_rhs` and of the channels' outputs at ``(t, s)``, along each plant state
        (``A``, ``C``) and each channel's held input (``B``); ``sh`` in sampled mode, so that
        the inputs are ``held``."""
        vw = view(sh, run, w)
        nx = sh.nx
        nch = held.size
        A = np.empty((nx, nx))
        B = np.empty((nx, nch))
        C = np.empty((nch, nx))
        f1 = np.empty(s.size)
        f2 = np.empty(s.size)
        y1 = np.empty(nch)
        sp = s.copy()
        for c in range(nch):
            w.held[c] = held[c]
        for i in range(nx):
            d = 1e-6 * max(1.0, abs(s[i]))
            sp[i] = s[i] + d
            rhs(t, sp, f1, f, h, vw)
            for c in range(nch):
                y1[c] = w.y[sh.ch_out[c]]
            sp[i] = s[i] - d
            rhs(t, sp, f2, f, h, vw)
            sp[i] = s[i]
            for r in range(nx):
                A[r, i] = (f1[r] - f2[r]) / (2.0 * d)
            for c in range(nch):
                C[c, i] = (y1[c] - w.y[sh.ch_out[c]]) / (2.0 * d)
        for c in range(nch):
            d = 1e-6 * max(1.0, abs(held[c]))
            w.held[c] = held[c] + d
            rhs(t, s, f1, f, h, vw)
            w.held[c] = held[c] - d
            rhs(t, s, f2, f, h, vw)
            w.held[c] = held[c]
            for r in range(nx):
                B[r, c] = (f1[r] - f2[r]) / (2.0 * d)
        return A, B, C

    return plant_matrices


#: compiled (plant as C callbacks) and in Python (plants that do not compile)
plant_matrices = _jit(_make_plant_matrices(loop_rhs, make_view))
plant_matrices_py = _make_plant_matrices(loop_rhs_py, make_view_py)


def plant_matrices_callable(setup):
    """``(t, s, held, shared, run, w) -> (A, B, C)`` of the setup's plant (compiled or Python;
    :func:`~dobadrc.loop._rhs.plant_matrices`)."""
    ks = setup.scenario.plant.kernels()
    if ks is not None:
        f, h = ks
        return lambda t, s, held, sh, run, w: plant_matrices(t, s, held, f, h, sh, run, w)
    pl = setup.scenario.plant
    return lambda t, s, held, sh, run, w: plant_matrices_py(
        t, s, held, pl.f_into, pl.h_into, sh, run, w
    )


def sc_reference(setup, t, c, *, v=None):
    """``(r, r^(n))`` of channel ``c`` at ``t`` (the engine's own evaluation); ``v`` is a
    view from ``make_view_py`` (made here when not given)."""
    if v is None:
        v = make_view_py(setup.shared, setup.run, make_work(setup.shared, setup.run.ns))
    return reference_value(
        float(t), c, v.ref_kind[c], v.ref_par, v.ref_c0, v.ref_n0[c], v.ref_cn, v.ref_nn[c],
        v.ncol, v.ch_order[c], v.tables, v.ref_tab[2 * c], v.ref_tab[2 * c + 1],
    )  # fmt: skip
