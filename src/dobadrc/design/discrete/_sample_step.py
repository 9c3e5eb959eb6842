"""One sample of a discrete controller: the single implementation used by
:class:`~dobadrc.design.DiscreteController` and compiled by the simulation engine.

Timing convention at ``t_k``::

    u_cmd = C x_k + D [e_k; u_app]          u_app = clip(u_cmd, lo, hi), solved exactly
    x_{k+1} = Phi x_k + Gamma [e_k; u_obs]  u_obs = u_app (default) or u_cmd

With a one-sample delay the command of ``t_k`` is applied from ``t_{k+1}``: ``u_app`` is
the (clipped) pending command of the previous sample.  Plain arithmetic: numba compiles it.
"""

from __future__ import annotations

import numpy as np

from ..._numba import stable_njit

__all__ = ["run_samples", "sample_bounds", "sample_step", "solve_limited"]


@stable_njit(cache=True, inline="always", error_model="numpy")
def solve_limited(base, d_u, lo, hi):
    """Solve ``u_cmd = base + d_u sat(u_cmd)``, ``u_app = clip(u_cmd, lo, hi)`` exactly.

    Unique for ``d_u < 1`` (the map is monotone; callers check it once per controller);
    returns ``(u_cmd, u_app)``.
    """
    u = base / (1.0 - d_u)
    if lo <= u <= hi:
        return u, u
    u_app = hi if u > hi else lo
    return base + d_u * u_app, u_app


def sample_bounds(u_lo, u_hi, rate, Ts, prev, offset):
    """Bounds on the controller output for this sample: magnitude limits ``[u_lo, u_hi]``
    and slew rate ``rate`` [units/s] around the previous applied value ``prev``, both on the
    total input, shifted by ``offset`` (the feedforward part of the total)."""
    return max(u_lo, prev - rate * Ts) - offset, min(u_hi, prev + rate * Ts) - offset


def sample_step(Phi, Gam, C, D, x, x_next, n, e, lo, hi, pending, delay, obs_cmd):
    """One sample; writes ``x_next[:n]`` and returns ``(u_cmd, u_app, pending)``.

    ``Phi`` (n x n), ``Gam`` (n x 2, columns e and u), ``C`` (n), ``D`` (2) are the first
    output row of the realisation; ``delay``/``obs_cmd`` are flags (0 or 1).
    """
    base = D[0] * e
    for i in range(n):
        base += C[i] * x[i]
    if delay:
        u_app = min(max(pending, lo), hi)
        u_cmd = base + D[1] * u_app
        pending = u_cmd
    else:
        u_cmd, u_app = solve_limited(base, D[1], lo, hi)
    u_obs = u_cmd if obs_cmd else u_app
    for i in range(n):
        acc = Gam[i, 0] * e + Gam[i, 1] * u_obs
        for j in range(n):
            acc += Phi[i, j] * x[j]
        x_next[i] = acc
    return u_cmd, u_app, pending


_bounds_jit = stable_njit(cache=True, inline="always", error_model="numpy")(sample_bounds)
_step_jit = stable_njit(cache=True, inline="always", error_model="numpy")(sample_step)


@stable_njit(cache=True, error_model="numpy")
def run_samples(Phi, Gam, C, D, x, E, u_lo, u_hi, rate, Ts, u_prev, pending, delay, obs_cmd):
    """Many samples in a row: :func:`sample_bounds` then :func:`sample_step` per entry of
    ``E`` (what a loop of ``DiscreteController.step(e)`` does, compiled).  Updates ``x`` in
    place; returns ``(u_cmd, u_app, u_prev, pending)`` (arrays, then the final scalars)."""
    n = x.size
    m = E.size
    U = np.empty(m)
    A = np.empty(m)
    x_next = np.empty(n)
    for k in range(m):
        lo, hi = _bounds_jit(u_lo, u_hi, rate, Ts, u_prev, 0.0)
        U[k], A[k], pending = _step_jit(Phi, Gam, C, D, x, x_next, n, E[k], lo, hi, pending,
                                        delay, obs_cmd)  # fmt: skip
        for i in range(n):
            x[i] = x_next[i]
        u_prev = A[k]
    return U, A, u_prev, pending
