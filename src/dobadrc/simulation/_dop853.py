"""Adaptive DOP853 (Dormand-Prince 8(5,3)) with its dense output of order 7, over the generic
closed loop: the compiled engine's ``method="dop853"``.

The steps, the error norm and the step-size control are scipy's ``DOP853`` (``solve_ivp``)
line for line, so that on a continuous run the compiled engine takes the steps the reference
engine takes (``tests/simulation/test_dop853.py`` checks the step counts): error norm
``|h| e5^2 / sqrt((e5^2 + 0.01 e3^2) n)`` with ``e5``, ``e3`` the RMS of the two estimators
scaled by ``atol + rtol max(|s_i|, |s_new,i|)``; a step is accepted at a norm below 1 and the
next one grows by ``min(10, 0.9 norm^(-1/8))`` (at most 1 right after a rejection), a
rejected one shrinks by ``max(0.2, 0.9 norm^(-1/8))``; the first step is scipy's
``select_initial_step`` (one more evaluation).  The dense output's three extra stages are
evaluated only for a step that holds a recorded sample.  ``n`` is the run's state count, or
``SolverSettings.norm_size``.

Reference: E. Hairer, S. P. Norsett, G. Wanner, Solving Ordinary Differential Equations I,
2nd ed., Springer 1993, sec. II.10 (the code ``dop853.f``); the tableau is
:mod:`._dop853_tableau`.
"""

from __future__ import annotations

import math

import numpy as np

from .._numba import stable_njit
from ..loop._rhs import loop_rhs
from . import _dop853_tableau as T
from ._status import STATUS_MAXSTEPS, STATUS_OK, STATUS_STEPSIZE, diverged_at
from ._switching import limit_check, switch_modes

__all__ = ["K_ROWS", "advance_dop853", "initial_step_dop853"]

_jit = stable_njit(cache=True, error_model="numpy")
_inline = stable_njit(cache=True, error_model="numpy", inline="always")

_A, _B, _C, _E3, _E5, _D = T.A, T.B, T.C, T.E3, T.E5, T.D
#: rows of the stage array ``K``: 16 stages (12, f at the new point, 3 for the dense output)
#: and the 7 coefficients of the interpolant
K_ROWS = T.N_STAGES_EXTENDED + T.INTERPOLATOR_POWER
_F0 = T.N_STAGES_EXTENDED  # the interpolant's first row in K
# the sizes as plain numbers: a kernel's cache stamp hashes the numbers it reads, and of a
# module only its name
_NS, _NX, _NP = T.N_STAGES, T.N_STAGES_EXTENDED, T.INTERPOLATOR_POWER


@_jit
def initial_step_dop853(t, t_end, s, K, tmp, f, hf, v, tol):
    """scipy's ``select_initial_step`` for an error estimator of order 7: ``K[0]`` holds the
    RHS at ``t``; ``K[1]`` and ``tmp`` are scratch.  Returns ``(h, n_rhs)``."""
    rtol, atol, nrm = tol[0], tol[1], tol[2]
    ns = s.size
    if nrm <= 0.0:
        nrm = float(ns)
    span = t_end - t
    d0 = 0.0
    d1 = 0.0
    for i in range(ns):
        sc = atol + abs(s[i]) * rtol
        d0 += (s[i] / sc) ** 2
        d1 += (K[0, i] / sc) ** 2
    d0 = math.sqrt(d0 / nrm)
    d1 = math.sqrt(d1 / nrm)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = min(h0, span)
    for i in range(ns):
        tmp[i] = s[i] + h0 * K[0, i]
    loop_rhs(min(t + h0, np.nextafter(t_end, -np.inf)), tmp, K[1], f, hf, v)
    d2 = 0.0
    for i in range(ns):
        sc = atol + abs(s[i]) * rtol
        d2 += ((K[1, i] - K[0, i]) / sc) ** 2
    d2 = math.sqrt(d2 / nrm) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
    return min(100.0 * h0, h1, span), 1


@_inline
def _stages(first, stop, t, h, t_left, s, K, tmp, f, hf, v):
    """Stages ``first .. stop - 1`` of the step ``[t, t + h]`` into ``K`` (``tmp``: the
    stage state; a stage at ``t_end`` sees its left limit ``t_left``), summed in scipy's
    order: ``s + (sum_j a_ij K_j) h``."""
    ns = s.size
    for st in range(first, stop):
        for i in range(ns):
            acc = 0.0
            for j in range(st):
                acc += K[j, i] * _A[st, j]
            tmp[i] = s[i] + acc * h
        loop_rhs(min(t + _C[st] * h, t_left), tmp, K[st], f, hf, v)


@_jit
def _dense_coefficients(t, h, t_left, s, snew, K, tmp, f, hf, v):
    """The three extra stages of the step ``[t, t + h]`` and the interpolant's rows
    ``K[16:23]`` (scipy's ``Dop853DenseOutput.F``)."""
    ns = s.size
    _stages(_NS + 1, _NX, t, h, t_left, s, K, tmp, f, hf, v)
    for i in range(ns):
        dy = snew[i] - s[i]
        K[_F0, i] = dy
        K[_F0 + 1, i] = h * K[0, i] - dy
        K[_F0 + 2, i] = 2.0 * dy - h * (K[_NS, i] + K[0, i])
        for m in range(4):
            acc = 0.0
            for j in range(_NX):
                acc += _D[m, j] * K[j, i]
            K[_F0 + 3 + m, i] = h * acc


@_jit
def advance_dop853(t, t_end, h, s, K, tmp, snew, t_out, out, k_out, f, hf, v, tol, steps_left):
    """DOP853 steps from ``t`` to ``t_end``; ``K[0]`` must hold the RHS at ``t``; ``K`` has
    :data:`K_ROWS` rows.  The interface of the Dormand-Prince 5(4) ``advance``: stages at
    ``t_end`` see its left limit, ``s`` is advanced in place, dense-output samples
    ``t_out[k_out:] <= t_end`` go to ``out``.  Returns ``(status, t, h_next, k_out, n_rhs,
    n_steps)``."""
    rtol, atol, nrm = tol[0], tol[1], tol[2]
    ns = s.size
    if nrm <= 0.0:
        nrm = float(ns)
    n_rhs = 0
    n_steps = 0
    n_out = out.shape[0]
    t_left = np.nextafter(t_end, -np.inf)
    rejected = False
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
        else:
            h = (t + h) - t  # the step as taken: t_new - t (scipy's), not the proposal
        _stages(1, _NS, t, h, t_left, s, K, tmp, f, hf, v)
        for i in range(ns):
            acc = 0.0
            for j in range(_NS):
                acc += K[j, i] * _B[j]
            snew[i] = s[i] + h * acc
        loop_rhs(t_left if last else t + h, snew, K[_NS], f, hf, v)
        n_rhs += _NS
        e5 = 0.0
        e3 = 0.0
        for i in range(ns):
            a5 = 0.0
            a3 = 0.0
            for j in range(_NS + 1):
                a5 += K[j, i] * _E5[j]
                a3 += K[j, i] * _E3[j]
            sc = atol + max(abs(s[i]), abs(snew[i])) * rtol
            e5 += (a5 / sc) ** 2
            e3 += (a3 / sc) ** 2
        if e5 == 0.0 and e3 == 0.0:
            err = 0.0
        else:
            err = abs(h) * e5 / math.sqrt((e5 + 0.01 * e3) * nrm)
        if not math.isfinite(err):
            err = 1e10
        if err < 1.0:
            if v.nlim != 0:  # a saturation switch inside the step: take it again up to there
                retry, h, nr, flips = limit_check(v, t, h, s, K[0], f, hf, rtol, flips)
                n_rhs += nr
                if retry:
                    continue
            fac = 10.0 if err == 0.0 else min(10.0, 0.9 * err ** (-1.0 / 8.0))
            if rejected:
                fac = min(1.0, fac)
            t_new = t_end if last else t + h
            if k_out < n_out and t_out[k_out] <= t_new:
                _dense_coefficients(t, h, t_left, s, snew, K, tmp, f, hf, v)
                n_rhs += _NX - _NS - 1
            while k_out < n_out and t_out[k_out] <= t_new:
                x = (t_out[k_out] - t) / h
                for i in range(ns):
                    y = 0.0
                    for r in range(_NP):  # scipy's reversed(F) recurrence
                        y += K[_F0 + _NP - 1 - r, i]
                        y *= x if r % 2 == 0 else 1.0 - x
                    out[k_out, i] = y + s[i]
                k_out += 1
            t = t_new
            for i in range(ns):
                s[i] = snew[i]
                K[0, i] = K[_NS, i]
            n_steps += 1
            if v.nlim != 0 and switch_modes(v, rtol) and not last:
                loop_rhs(t, s, K[0], f, hf, v)  # the new modes' right-hand side
                n_rhs += 1
            rejected = False
            status = diverged_at(s, ns, v.bounds, v.nx)
            if status != STATUS_OK:
                return status, t, h, k_out, n_rhs, n_steps
            # a step cut short by t_end keeps the proposal of the step it would have been
            h = (h_try if last and h < h_try else h) * (fac if not last else 1.0)
        else:
            h *= max(0.2, 0.9 * err ** (-1.0 / 8.0))
            rejected = True
    return STATUS_OK, t, h, k_out, n_rhs, n_steps
