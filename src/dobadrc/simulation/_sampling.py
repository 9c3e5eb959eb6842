"""The sampled-data side of the compiled engine: one sample of every channel's controller,
and the loop of a discrete-time plant, which is all samples.

:func:`sample_controllers` reads the measured error at ``t_k`` (noise and quantiser of
:mod:`dobadrc.noise`) and steps every channel's discrete controller
(:func:`~dobadrc.design.discrete.sample_step`: limits, rate, delay, the algebraic loop);
:func:`iterate` runs a plant ``x_{k+1} = f(t_k, x_k, u_k)`` (``Plant.from_difference``)
sample by sample.
"""

from __future__ import annotations

import numpy as np

from .._numba import stable_njit
from ..design.discrete._sample_step import sample_bounds, sample_step
from ..loop._rhs import loop_rhs, reference_at
from ..noise import NOISE_NONE, measured
from ..plants._base import as_pointer
from ._status import STATUS_OK, diverged_at

__all__ = ["iterate", "sample_controllers"]

_jit = stable_njit(cache=True, error_model="numpy")
_step = stable_njit(cache=True, error_model="numpy", inline="always")(sample_step)
_bounds = stable_njit(cache=True, error_model="numpy", inline="always")(sample_bounds)
_measured = stable_njit(cache=True, error_model="numpy", inline="always")(measured)


@_jit
def sample_controllers(tk, s, f, hf, sh, run, w, v, E_prev, k, holds):
    """The controllers' action at sample ``k`` (time ``tk``): read the measured ``e_k``
    (noise and quantiser of :mod:`dobadrc.noise`), step every channel (limits, rate, delay,
    algebraic loop), hold the total inputs, keep the next states in ``w``."""
    for i in range(sh.nu):
        w.u[i] = 0.0
    hf(tk, as_pointer(s), as_pointer(w.u), as_pointer(run.p), as_pointer(w.y))
    for c in range(sh.ch_out.size):
        r, rn = reference_at(tk, v, c)
        ym = w.y[sh.ch_out[c]]
        if sh.n_kind[c] != NOISE_NONE:
            ym = _measured(ym, tk, k, sh.n_kind[c], sh.n_par[c, 0], sh.n_par[c, 1], sh.tables,
                           sh.n_tab[c, 0], sh.n_tab[c, 1])  # fmt: skip
        e = ym - r
        ff = run.ff[c] * rn
        lo, hi = _bounds(sh.lim_lo[c], sh.lim_hi[c], sh.rate[c], sh.Ts, E_prev[c], ff)
        o = run.off[c]
        n = run.off[c + 1] - o
        u_cmd, u_app, w.pending[c] = _step(
            run.dPhi[c], run.dGam[c], run.dC[c], run.dD[c], s[o : o + n], w.xnext[o : o + n],
            n, e, lo, hi, w.pending[c], sh.delay[c], sh.obs_cmd[c],
        )  # fmt: skip
        w.held[c] = ff + u_app
        E_prev[c] = w.held[c]
        if k < holds.shape[0]:
            holds[k, c, 0] = w.held[c]
            holds[k, c, 1] = u_cmd


@_jit
def iterate(f, hf, sh, run, w, v, s, T, t_out, out, holds, E_prev):
    """A discrete-time plant (``sh.discrete``) over ``[0, T]``: at ``t_k = k Ts`` the
    controllers' :func:`sample_controllers`, the state recorded for ``t_out`` in
    ``[t_k, t_k+1)``, then one :func:`loop_rhs` whose plant rows are ``x_{k+1} = f(t_k, x_k,
    u_k)`` (the held inputs plus the disturbances at ``t_k``) and whose ISE rows ``e_k^2``
    are summed times ``Ts`` (the rectangle rule of the sampled error).  Returns
    ``(status, t_reached, s_final, n_rhs)`` as the continuous driver does."""
    ns = run.ns
    nx = sh.nx
    nch = sh.ch_out.size
    c_lo, c_hi = run.off[0], run.off[nch]  # controllers; the ISE rows start at c_hi
    Ts = sh.Ts
    n = int(np.floor(T / Ts + 1e-9)) if Ts > 0 else 0
    ds = np.empty(ns)
    k_out = 0
    t = 0.0
    for k in range(n):
        t = k * Ts
        for i in range(c_lo, c_hi):
            s[i] = w.xnext[i]
        sample_controllers(t, s, f, hf, sh, run, w, v, E_prev, k, holds)
        while k_out < out.shape[0] and t_out[k_out] < (k + 1) * Ts - 1e-9 * Ts:
            out[k_out, :] = s
            k_out += 1
        loop_rhs(t, s, ds, f, hf, v)
        for i in range(nx):
            s[i] = ds[i]
        for c in range(nch):
            s[c_hi + c] += Ts * ds[c_hi + c]
        status = diverged_at(s, ns, v.bounds, v.nx)
        if status != STATUS_OK:
            return status, t + Ts, s, k + 1
    t = n * Ts  # the controllers' states stay those of the last sample, as when sampled
    while k_out < out.shape[0]:
        out[k_out, :] = s
        k_out += 1
    return STATUS_OK, t, s, n
