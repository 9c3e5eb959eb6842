"""The reference engine: scipy's DOP853 on the loop's right-hand side (the compiled one
called through its entry point, or its Python source for a plant that does not compile),
restarted at every break and evaluated at the left limit of a stretch's end; sampled loops
step the public :class:`~dobadrc.design.DiscreteController` objects."""

from __future__ import annotations

import math

import numpy as np

from ..loop._rhs import loop_rhs_arrays, loop_rhs_py, make_view_py, make_work, sc_reference
from ..loop._solver import check_tolerances
from ..noise import measured
from . import _integrator as I
from ._finish import finish, n_samples, recorded_times

__all__ = ["compiled_entry", "discrete_controllers", "left_limit", "run_reference"]


def compiled_entry(dispatcher, *args):
    """The compiled specialisation of the numba ``dispatcher`` for ``args``, called directly:
    a call through the dispatcher from Python types every argument first (66 us per call of
    the loop RHS, 43 us of it typing the plant's function pointers and the run's named
    tuples); the entry point skips that and runs the same machine code."""
    dispatcher(*args)  # compiled (or loaded from the cache) for these types
    sig = tuple(dispatcher.typeof_pyval(a) for a in args)
    return dispatcher.overloads[sig].entry_point


def _rhs_callable(setup):
    """``(rhs(t, s) -> ds, counter)`` for scipy: compiled loop RHS, or its Python source."""
    sc = setup.scenario
    ks = sc.plant.kernels()
    w = make_work(setup.shared, setup.run.ns)
    counter = [0]
    if ks is not None:
        f, h = ks
        sh, run = setup.shared, setup.run
        probe = (0.0, np.zeros(run.ns), np.empty(run.ns), f, h, sh, run, make_work(sh, run.ns))
        call = compiled_entry(loop_rhs_arrays, *probe)  # the probe writes its own scratch

        def rhs(t, s):
            ds = np.empty(s.size)
            call(float(t), np.ascontiguousarray(s, dtype=float), ds, f, h, sh, run, w)
            counter[0] += 1
            return ds

    else:
        pl = sc.plant
        view = make_view_py(setup.shared, setup.run, w)

        def rhs(t, s):
            ds = np.empty(s.size)
            loop_rhs_py(t, s, ds, pl.f_into, pl.h_into, view)
            counter[0] += 1
            return ds

    return rhs, counter, w


class _StepBudget(Exception):
    """Raised inside the reference engine's RHS when ``max_steps`` is spent."""


#: DOP853 evaluates the right-hand side 12 times per step: the reference engine's step count
DOP853_STAGES = 12


def _budgeted(rhs, counter, max_steps):
    """``rhs`` that stops the reference engine after ``max_steps`` DOP853 steps (the solver
    setting the fast engine honours); ``last[0]`` is the latest time evaluated."""
    limit = DOP853_STAGES * max_steps
    last = [0.0]

    def f(t, s):
        if counter[0] >= limit:
            raise _StepBudget
        last[0] = t
        return rhs(t, s)

    return f, last


def left_limit(rhs, b: float):
    """``rhs`` for a smooth stretch that ends at the break ``b``: at ``t >= b`` it is
    evaluated one ulp before ``b``, so that the solver's stage at the stretch's end (DOP853's
    last stage, RK45's FSAL evaluation) sees the left limit of a step that switches on at
    ``b``, not the step itself."""
    b_left = math.nextafter(b, -math.inf)

    def f(t, s):
        return rhs(t if t < b else b_left, s)

    return f


def _solve(rhs, a, b, s, rtol, atol, record, bounds, switches=()):
    from scipy.integrate import solve_ivp

    rhs = left_limit(rhs, b)

    nx = bounds.size

    def bound(t, y):
        return float(np.min(bounds - np.abs(y[:nx])))

    bound.terminal = True
    events = ([bound] if np.any(np.isfinite(bounds)) else []) + list(switches)
    with np.errstate(all="ignore"):
        return solve_ivp(
            rhs, (a, b), s, method="DOP853", rtol=rtol, atol=atol, dense_output=record,
            events=events or None,
        )  # fmt: skip


def _switch_events(rhs, w, setup):
    """scipy events of the continuous input limits, two per limited channel, terminal on
    the way up: its command reaching ``hi`` from below while free, or falling below ``hi``
    while held there (``side = +1``), and the same at ``lo`` (``side = -1``); the command
    is read off an evaluation, the mode from ``w.mode`` (0 free, +1 at ``hi``, -1 at
    ``lo``; :mod:`~dobadrc.simulation._switching` does the same in the compiled engine).
    One function per side, so that a command that crosses the whole range within a step
    is still caught at each limit."""
    sh = setup.shared
    out = []
    for c in range(setup.nch):
        for side, lim in ((1.0, sh.lim_hi[c]), (-1.0, sh.lim_lo[c])):
            if not np.isfinite(lim):
                continue

            def g(t, y, c=c, side=side, lim=lim):
                md = w.mode[c]
                if md == -side:
                    return -1.0  # held at the other limit: this side cannot switch
                rhs(t, y)
                past = side * (w.utot[c] - lim)  # > 0: beyond this limit
                return -past if md == side else past

            g.terminal, g.direction, g.channel, g.side = True, 1.0, c, side
            out.append(g)
    return out


def _stretch(rhs, a, b, s, rtol, atol, bounds, w, setup):
    """``(start, sol, switched)`` of each piece of the smooth stretch ``[a, b]``: one
    solve, or with continuous input limits one per saturation mode, restarted at each
    located switch (``switched``: the piece ended at one)."""
    if setup.sampled or not any(np.isfinite(setup.shared.lim_lo)
                                | np.isfinite(setup.shared.lim_hi)):  # fmt: skip
        yield a, _solve(rhs, a, b, s, rtol, atol, True, bounds), False
        return
    sh = setup.shared
    rhs(a, s)
    w.mode[:] = np.where(w.utot > sh.lim_hi, 1.0, np.where(w.utot < sh.lim_lo, -1.0, 0.0))
    events = _switch_events(rhs, w, setup)
    while True:
        sol = _solve(rhs, a, b, s, rtol, atol, True, bounds, events)
        fired = [g for g, te in zip(events, sol.t_events[-len(events):], strict=True)
                 if te.size]  # fmt: skip
        yield a, sol, bool(fired) and sol.status == 1
        if sol.status != 1 or not fired or sol.t[-1] >= b:
            return
        a, s = sol.t[-1], sol.y[:, -1]
        for g in fired:  # held -> free, free -> held at the side it reached
            w.mode[g.channel] = 0.0 if w.mode[g.channel] == g.side else g.side


def discrete_controllers(setup) -> list:
    """The per-channel :class:`~dobadrc.design.DiscreteController` a sampled run steps
    (delay and observer input of the channel; its limits act on the total input, so the
    engine passes them per sample)."""
    from ..design.discrete._controller import DiscreteController

    return [
        DiscreteController(d, delay=ch.delay, observer_input=ch.observer_input)
        for d, ch in zip(setup.discrete, setup.scenario.channels, strict=True)
    ]


def run_reference(setup, record, rtol, *, atol, controllers=None):
    """One run of ``setup`` on scipy's DOP853 (the ``reference`` engine of
    :func:`~dobadrc.simulation.simulate`): every sample ``record``ed or only the tail,
    ``controllers`` (one per channel) in place of the sampled controllers."""
    check_tolerances(rtol, atol)
    sc = setup.scenario
    rhs, counter, w = _rhs_callable(setup)
    rhs, last_t = _budgeted(rhs, counter, sc.solver.max_steps)
    s = setup.run.x0[: setup.run.ns].copy()
    t_out = recorded_times(setup, record)
    states = np.full((t_out.size, s.size), np.nan)
    bounds = setup.shared.bounds
    nk = n_samples(setup) if setup.sampled else 0
    holds = np.zeros((nk, setup.nch, 2)) if setup.sampled else None
    if setup.sampled:
        from ..design.discrete._sample_step import sample_bounds

        ctrl = discrete_controllers(setup) if controllers is None else list(controllers)
        Ts = sc.sample_time
        E_prev = np.zeros(setup.nch)
        view = make_view_py(setup.shared, setup.run, make_work(setup.shared, setup.run.ns))
        pieces = [(k * Ts, min((k + 1) * Ts, sc.t_final), k) for k in range(nk)]
    else:
        pieces = [(0.0, sc.t_final, -1)]
    off = setup.run.off
    for tk, t_next, k in pieces:
        if k >= 0:  # one sample of every channel, through the public objects
            s = s.copy()
            for c, dc in enumerate(ctrl):
                s[off[c] : off[c + 1]] = dc.x
            w.u[:] = 0.0
            y = sc.plant.h(tk, s, w.u, setup.run.p)
            for c, (dc, ch) in enumerate(zip(ctrl, sc.channels, strict=True)):
                r, rn = sc_reference(setup, tk, c, v=view)
                ff = setup.run.ff[c] * rn
                lo, hi = sample_bounds(*ch.limits, ch.rate_limit or math.inf, Ts, E_prev[c], ff)
                sh = setup.shared
                ym = measured(y[ch.output], tk, k, sh.n_kind[c], sh.n_par[c, 0], sh.n_par[c, 1],
                              sh.tables, sh.n_tab[c, 0], sh.n_tab[c, 1])  # fmt: skip
                cmd = dc.step(ym - r, u_min=lo, u_max=hi)
                w.held[c] = ff + dc.u_prev
                E_prev[c] = w.held[c]
                holds[k, c] = (w.held[c], cmd)
        if sc.plant.discrete:  # x_{k+1} = f(t_k, x_k, u_k): one map, no integration
            s, code = _difference_step(rhs, tk, t_next, s, t_out, states, setup)
            if code != I.STATUS_OK:
                return finish(setup, "reference", code, t_next, s, t_out, states, counter[0],
                              holds, record)  # fmt: skip
            continue
        inner = [tk] + [b for b in setup.breaks if tk < b < t_next] + [t_next]
        for a0, b in zip(inner[:-1], inner[1:], strict=True):
            try:
                pieces = list(_stretch(rhs, a0, b, s, rtol, atol, bounds, w, setup))
            except _StepBudget:
                code = I.STATUS_MAXSTEPS
                return finish(setup, "reference", code, last_t[0], s, t_out, states, counter[0],
                               holds, record)  # fmt: skip
            for a, sol, switched in pieces:
                code = _piece(a, sol, switched, t_out, states, bounds)
                s = sol.y[:, -1]
                if code != I.STATUS_OK:
                    return finish(setup, "reference", code, sol.t[-1], s, t_out, states,
                                  counter[0], holds, record)  # fmt: skip
    if sc.plant.discrete:
        states[t_out >= sc.t_final - 1e-9 * sc.sample_time] = s
    return finish(setup, "reference", I.STATUS_OK, sc.t_final, s, t_out, states, counter[0],
                   holds, record)  # fmt: skip


def _difference_step(rhs, tk, t_next, s, t_out, states, setup):
    """One sample of a discrete-time plant: ``s`` recorded on ``[t_k, t_k+1)``, then the
    plant's map and the ISE's rectangle rule (what the compiled
    :func:`~dobadrc.simulation._sampling.iterate` does); ``(s_next, status)``."""
    Ts = setup.scenario.sample_time
    states[(t_out >= tk - 1e-9 * Ts) & (t_out < t_next - 1e-9 * Ts)] = s
    ds = rhs(tk, s)
    nx, i0 = setup.scenario.plant.nx, int(setup.run.off[-1])
    s = s.copy()
    s[:nx] = ds[:nx]
    s[i0:] += Ts * ds[i0:]
    return s, I.diverged(s, setup.shared.bounds)


def _piece(a, sol, switched, t_out, states, bounds):
    """Record one solved piece starting at ``a`` into ``states``; its status code (a piece
    that ended at a saturation switch is not a divergence)."""
    t_end = sol.t[-1]
    m = (t_out >= a) & (t_out <= t_end) if a == 0.0 else (t_out > a) & (t_out <= t_end)
    if np.any(m):
        states[m] = sol.sol(t_out[m]).T
    code = I.diverged(sol.y[:, -1], bounds)
    if sol.status == -1 and code == I.STATUS_OK:
        code = I.STATUS_STEPSIZE
    if sol.status == 1 and not switched and code == I.STATUS_OK:
        code = I.STATUS_DIVERGED
    return code
