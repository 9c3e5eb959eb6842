"""Adaptive Dormand-Prince 5(4) with Shampine's dense output, over the generic closed loop
(``SolverSettings.method = "dopri5"``; ``"dop853"`` steps with :mod:`._dop853` instead).

:func:`integrate` runs one continuous or sampled-data loop (controllers stepped at
``t_k = k Ts`` by :func:`~dobadrc.design.discrete.sample_step`, inputs held, plant and
disturbances integrated between samples) through :func:`segment`/:func:`advance` and
:func:`diverged`, the one divergence test; :func:`integrate_batch` runs a batch in
parallel.  Compiled by numba with ``cache=True``; the plant is the typed function pair
``(f, h)``.

Butcher tableau: Dormand & Prince (1980); dense output: Hairer, Norsett & Wanner, Solving
ODEs I, sec. II.6 (the same numbers as scipy's RK45).  The error norm is the RMS over the
run's states of ``err_i / (atol + rtol max(|s_i|, |s_new,i|))`` (the sum divided by
``SolverSettings.norm_size`` when one is set: the crane experiment keeps the 22 of the first
release, whose padded state vector had 22 slots, so that its numbers stay exactly the same).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from .._numba import stable_njit
from ..loop._arrays import Run
from ..loop._rhs import init_modes, loop_rhs, make_view, make_work
from ._dop853 import K_ROWS, advance_dop853, initial_step_dop853
from ._sampling import iterate, sample_controllers
from ._status import (
    STATUS_DIVERGED,
    STATUS_MAXSTEPS,
    STATUS_NONFINITE,
    STATUS_OK,
    STATUS_STEPSIZE,
    diverged,
    diverged_at,
)
from ._switching import limit_check, switch_modes

__all__ = [
    "STATUS_DIVERGED",
    "STATUS_MAXSTEPS",
    "STATUS_NONFINITE",
    "METHOD_DOP853",
    "METHOD_DOPRI5",
    "STATUS_OK",
    "STATUS_STEPSIZE",
    "diverged",
    "integrate",
    "integrate_batch",
    "sample_controllers",
]

_jit = stable_njit(cache=True, error_model="numpy")

#: the integration methods, as ``tol[3]`` passes them to the kernels
METHOD_DOPRI5, METHOD_DOP853 = 0.0, 1.0

_C = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0])
_A = np.array(
    [
        [0.0, 0.0, 0.0, 0.0, 0.0],
        [1 / 5, 0.0, 0.0, 0.0, 0.0],
        [3 / 40, 9 / 40, 0.0, 0.0, 0.0],
        [44 / 45, -56 / 15, 32 / 9, 0.0, 0.0],
        [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0.0],
        [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656],
    ]
)
_B = np.array([35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84])
_E = np.array([-71 / 57600, 0.0, 71 / 16695, -71 / 1920, 17253 / 339200, -22 / 525, 1 / 40])
_P = np.array(
    [
        [1.0, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
        [0.0, 0.0, 0.0, 0.0],
        [0.0, 131558114200 / 32700410799, -68118460800 / 10900136933, 87487479700 / 32700410799],
        [0.0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
        [0.0, 127303824393 / 49829197408, -318862633887 / 49829197408, 701980252875 / 199316789632],
        [0.0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
        [0.0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423],
    ]
)


@_jit
def _initial_step(s, f0, rtol, atol, span, nrm):
    n = s.size
    d0 = 0.0
    d1 = 0.0
    for i in range(n):
        sc = atol + rtol * abs(s[i])
        d0 += (s[i] / sc) ** 2
        d1 += (f0[i] / sc) ** 2
    d0 = math.sqrt(d0 / nrm)
    d1 = math.sqrt(d1 / nrm)
    h = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    return min(h, span)


@_jit
def advance(t, t_end, h, s, K, tmp, snew, t_out, out, k_out, f, hf, v, tol, steps_left):
    """Dormand-Prince 5(4) steps from ``t`` to ``t_end``; ``K[0]`` must hold the RHS at ``t``.

    The right-hand side is evaluated on ``[t, t_end)``: a stage at ``t_end`` is taken one
    ulp before it (the left limit at a break).

    ``s`` is advanced in place; dense-output samples ``t_out[k_out:] <= t_end`` go to
    ``out``; ``tol = (rtol, atol, norm_size, method)``.  Returns ``(status, t, h_next, k_out, n_rhs,
    n_steps)``.
    """
    rtol, atol, nrm = tol[0], tol[1], tol[2]
    ns = s.size
    if nrm <= 0.0:
        nrm = float(ns)
    n_rhs = 0
    n_steps = 0
    n_out = out.shape[0]
    # stages landing on t_end see the left limit: t_end is a break (a step disturbance
    # switches there) and the segment is the smooth stretch before it
    t_left = np.nextafter(t_end, -np.inf)
    flips = 0
    while t < t_end:
        if n_steps >= steps_left:
            return STATUS_MAXSTEPS, t, h, k_out, n_rhs, n_steps
        if h < 1e-12 * max(1.0, abs(t)):
            return STATUS_STEPSIZE, t, h, k_out, n_rhs, n_steps
        last = False
        h_try = h
        if t + h >= t_end:
            h = t_end - t
            last = True
        for st in range(1, 6):
            for i in range(ns):
                acc = s[i]
                for j in range(st):
                    acc += h * _A[st, j] * K[j, i]
                tmp[i] = acc
            loop_rhs(min(t + _C[st] * h, t_left), tmp, K[st], f, hf, v)
        for i in range(ns):
            acc = s[i]
            for j in range(6):
                acc += h * _B[j] * K[j, i]
            snew[i] = acc
        loop_rhs(t_left if last else t + h, snew, K[6], f, hf, v)
        n_rhs += 6
        err = 0.0
        for i in range(ns):
            e = 0.0
            for j in range(7):
                e += _E[j] * K[j, i]
            sc = atol + rtol * max(abs(s[i]), abs(snew[i]))
            err += (h * e / sc) ** 2
        err = math.sqrt(err / nrm)
        if not math.isfinite(err):
            err = 1e10
        if err <= 1.0:
            if v.nlim != 0:  # a saturation switch inside the step: take it again up to there
                retry, h, nr, flips = limit_check(v, t, h, s, K[0], f, hf, rtol, flips)
                n_rhs += nr
                if retry:
                    continue
            t_new = t_end if last else t + h
            while k_out < n_out and t_out[k_out] <= t_new:
                th = (t_out[k_out] - t) / h
                for i in range(ns):
                    acc = 0.0
                    for j in range(7):
                        q = 0.0
                        pw = 1.0
                        for m in range(4):
                            pw *= th
                            q += _P[j, m] * pw
                        acc += K[j, i] * q
                    out[k_out, i] = s[i] + h * acc
                k_out += 1
            t = t_new
            for i in range(ns):
                s[i] = snew[i]
                K[0, i] = K[6, i]
            n_steps += 1
            if v.nlim != 0 and switch_modes(v, rtol) and not last:
                loop_rhs(t, s, K[0], f, hf, v)  # the new modes' right-hand side
                n_rhs += 1
            status = diverged_at(s, ns, v.bounds, v.nx)
            if status != STATUS_OK:
                return status, t, h, k_out, n_rhs, n_steps
            fac = 5.0 if err == 0.0 else min(5.0, max(0.2, 0.9 * err ** (-0.2)))
            # a step cut short by t_end keeps the proposal of the step it would have been
            h = (h_try if last and h < h_try else h) * (fac if not last else 1.0)
        else:
            h *= max(0.2, 0.9 * err ** (-0.2))
    return STATUS_OK, t, h, k_out, n_rhs, n_steps


@_jit
def segment(t, t_end, h, s, K, tmp, snew, t_out, out, k_out, f, hf, v, tol, steps_left):
    """Integrate a smooth stretch ``[t, t_end]``: fresh RHS at ``t``, then :func:`advance`.

    ``h <= 0`` asks for a new initial step; otherwise the proposal ``h`` is carried on.
    ``tol = (rtol, atol, norm_size, method)``: ``method`` is :data:`METHOD_DOPRI5` or
    :data:`METHOD_DOP853` (:func:`~dobadrc.simulation._dop853.advance_dop853`).
    """
    loop_rhs(t, s, K[0], f, hf, v)
    n0 = 1
    if v.nlim != 0 and init_modes(v):  # saturation modes from the commands at t
        loop_rhs(t, s, K[0], f, hf, v)
        n0 += 1
    dop853 = tol[3] == METHOD_DOP853
    if h <= 0.0:
        if dop853:
            h, n1 = initial_step_dop853(t, t_end, s, K, tmp, f, hf, v, tol)
            n0 += n1
        else:
            nrm = tol[2] if tol[2] > 0 else s.size
            h = _initial_step(s, K[0], tol[0], tol[1], t_end - t, nrm)
    if dop853:
        status, t, h, k_out, nr, nst = advance_dop853(
            t, t_end, h, s, K, tmp, snew, t_out, out, k_out, f, hf, v, tol, steps_left
        )
    else:
        status, t, h, k_out, nr, nst = advance(
            t, t_end, h, s, K, tmp, snew, t_out, out, k_out, f, hf, v, tol, steps_left
        )
    return status, t, h, k_out, nr + n0, nst


@_jit
def _record_start(t, s, t_out, out, k_out):
    while k_out < out.shape[0] and t_out[k_out] <= t:
        out[k_out, :] = s
        k_out += 1
    return k_out


@_jit
def integrate(f, hf, sh, run, t_breaks, t_out, tol, max_steps, out, holds):
    """Integrate one run from ``t_breaks[0]`` to ``t_breaks[-1]``, continuous or sampled-data.

    Continuous: Dormand-Prince over each smooth stretch between breaks, restarted (fresh
    initial step) at every break.  Sampled (``sh.sampled``): at ``t_k = k Ts``
    :func:`sample_controllers`, then the plant with the inputs held, the step size carried
    across samples; the recorded state carries the controller state of the current sample
    and ``holds[k, c]`` receives the held total input and the command of channel ``c``.
    ``out`` (len(t_out), ns) receives dense-output samples ((0, ns) to skip).  Returns
    ``(status, t_reached, s_final, n_rhs)``.
    """
    ns = run.ns
    s = run.x0[:ns].copy()
    K = np.empty((K_ROWS, ns))  # DOP853's rows; Dormand-Prince 5(4) uses the first 7
    tmp = np.empty(ns)
    snew = np.empty(ns)
    w = make_work(sh, ns)
    v = make_view(sh, run, w)
    nch = sh.ch_out.size
    sampled = sh.sampled != 0
    E_prev = np.zeros(nch)
    n_rhs = 0
    n_steps = 0
    t = t_breaks[0]
    T = t_breaks[t_breaks.size - 1]
    c_lo, c_hi = run.off[0], run.off[nch]
    for i in range(c_lo, c_hi):
        w.xnext[i] = s[i]
    status = diverged(s, sh.bounds)
    if status != STATUS_OK:
        return status, t, s, n_rhs
    k_out = _record_start(t, s, t_out, out, 0)
    if sh.discrete != 0:
        return iterate(f, hf, sh, run, w, v, s, T, t_out, out, holds, E_prev)
    h = 0.0
    nb = 1
    k = 0
    while t < T:
        t_next = T
        if sampled:
            for i in range(c_lo, c_hi):
                s[i] = w.xnext[i]
            sample_controllers(t, s, f, hf, sh, run, w, v, E_prev, k, holds)
            k += 1
            t_next = min(k * sh.Ts, T)
            if t_next <= t:
                t_next = T
        while t < t_next:
            while nb < t_breaks.size - 1 and t_breaks[nb] <= t:
                nb += 1
            t_seg = min(t_next, t_breaks[nb]) if nb < t_breaks.size else t_next
            status, t, h, k_out, nr, nst = segment(
                t, t_seg, h if sampled else 0.0, s, K, tmp, snew, t_out, out, k_out,
                f, hf, v, tol, max_steps - n_steps,
            )  # fmt: skip
            n_rhs += nr
            n_steps += nst
            if status != STATUS_OK:
                return status, t, s, n_rhs
    return STATUS_OK, t, s, n_rhs


@_jit
def _member(B, b):
    return Run(B.p[b], B.x0[b], B.off[b], B.ns[b], B.cA[b], B.cBe[b], B.cBu[b], B.cC[b],
               B.cD[b], B.ff[b], B.dPhi[b], B.dGam[b], B.dC[b], B.dD[b], B.aN[b], B.aJ[b],
               B.aV[b])  # fmt: skip


@stable_njit(cache=True, parallel=True, error_model="numpy")
def integrate_batch(f, hf, sh, B, grid, tol, max_steps, OUT, HOLDS, counts, t_reached, S_final):
    """Every member of the batch ``B`` in parallel (``prange``), continuous or sampled.

    ``grid = (t_breaks, t_out)``; ``counts[b] = (status, n_rhs)``, ``t_reached[b]`` and
    ``S_final[b]`` receive the outcome per member.
    """
    t_breaks, t_out = grid
    for b in numba.prange(B.ns.size):
        run = _member(B, b)
        ns = run.ns
        st, tr, sf, nr = integrate(
            f, hf, sh, run, t_breaks, t_out, tol, max_steps, OUT[b, :, :ns], HOLDS[b]
        )
        counts[b, 0] = st
        counts[b, 1] = nr
        t_reached[b] = tr
        S_final[b, :ns] = sf
