"""The engines: ``fast`` (the compiled batch integrator, a single run is a batch of one) and
``reference`` (scipy's DOP853 on the same right-hand side; sampled loops step the public
:class:`~dobadrc.design.DiscreteController` objects).  A plant whose functions do not
compile runs on the reference engine, with the loop RHS in Python."""

from __future__ import annotations

import math
import warnings

import numpy as np

from . import integrator as I
from .arrays import build, stack
from .loop_rhs import (
    loop_rhs_arrays,
    loop_rhs_py,
    make_view_py,
    make_work,
    plant_matrices,
    plant_matrices_py,
)
from .result import SimulationResult
from .stability import spectral_abscissa

__all__ = ["ENGINES", "run_batch", "simulate"]

ENGINES = ("fast", "reference")
STATUS_TEXT = {
    I.STATUS_OK: "completed",
    I.STATUS_NONFINITE: "non-finite state (NaN or inf)",
    I.STATUS_DIVERGED: "state left the sane range (|x_i| > the plant's bounds)",
    I.STATUS_STEPSIZE: "step size underflow (blow-up)",
    I.STATUS_MAXSTEPS: "too many integration steps",
}


def engine_is_compiled():
    """Whether numba's disk cache already holds the compiled engine (``None``: unknown).

    A cold cache means the first run compiles the engine (tens of seconds, once); commands
    say so instead of staying silent.
    """
    import os

    try:
        return os.path.exists(I.integrate_batch._cache._cache_file._index_path)
    except AttributeError:  # numba's private layout changed: do not guess
        return None


def compile_notice(engine: str = "fast") -> str | None:
    """The line a command prints before its first run when that run will compile the fast
    engine (a cold numba cache: a fresh install); ``None`` otherwise."""
    if engine == "fast" and engine_is_compiled() is False:
        return "compiling the simulation engine (once: numba keeps it on disk; 20-60 s)"
    return None


def n_samples(setup) -> int:
    """Number of controller samples over ``[0, T)``."""
    sc = setup.scenario
    return int(np.ceil(sc.t_final / sc.sample_time - 1e-9))


def _finish(setup, engine, code, t_end, s_final, t=None, states=None, n_rhs=0, holds=None):
    res = SimulationResult(
        setup,
        engine,
        STATUS_TEXT.get(int(code), f"status {code}"),
        float(t_end),
        np.asarray(s_final, dtype=float).copy(),
        t,
        states,
        int(n_rhs),
        holds=holds,
    )
    res.spectral_abscissa = spectral_abscissa(setup, res)
    if states is not None and not res.completed:
        keep = t <= t_end
        res.t, res.states = t[keep], states[keep]
    return res


def _same_array(a, b) -> bool:
    """``np.array_equal(a, b)``, with a fast path for identical bytes (a sweep checks every
    member: 26 ``array_equal`` calls cost ~150 us a member, ~3 % of a crane run)."""
    if a is b:
        return True
    if isinstance(a, np.ndarray) and isinstance(b, np.ndarray):
        if a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes():
            return True
    return bool(np.array_equal(a, b))


def run_batch(setups, record=False, rtol=None, atol=None):
    """Integrate several setups (same plant and shared arrays) in one parallel kernel call."""
    ref = setups[0]
    for s in setups[1:]:
        if s.scenario.plant is not ref.scenario.plant or not np.array_equal(s.breaks, ref.breaks):
            raise ValueError("batch members must share the plant, timing and disturbances")
        if s.shared is not ref.shared:  # the kernel reads the first member's for every member
            for name, a, b in zip(ref.shared._fields, ref.shared, s.shared, strict=True):
                if not _same_array(a, b):
                    raise ValueError(f"batch members must share the references, disturbances, "
                                     f"wiring and sampling (they differ in {name})")  # fmt: skip
    sc = ref.scenario
    ks = sc.plant.kernels()
    if ks is None:
        raise ValueError(f"plant {sc.plant.name!r} is not compiled: {sc.plant.why_not_compiled}")
    f, h = ks
    rtol = sc.solver.rtol if rtol is None else rtol
    atol = sc.solver.atol if atol is None else atol
    B = stack([s.run for s in setups])
    nb, ns = B.x0.shape
    counts, t_reached, S_final = np.zeros((nb, 2), np.int64), np.zeros(nb), np.zeros((nb, ns))
    OUT = np.zeros((nb, ref.t_out.size if record else 0, ns))
    nk = n_samples(ref) if ref.sampled else 0
    HOLDS = np.zeros((nb, nk, ref.nch, 2))
    tol = (float(rtol), float(atol), float(sc.solver.norm_size or 0))
    I.integrate_batch(
        f, h, ref.shared, B, (ref.breaks, ref.t_out), tol, sc.solver.max_steps, OUT, HOLDS,
        counts, t_reached, S_final,
    )  # fmt: skip
    out = []
    for b, s in enumerate(setups):
        n = s.run.ns
        out.append(
            _finish(
                s,
                "fast",
                counts[b, 0],
                t_reached[b],
                S_final[b, :n],
                s.t_out if record else None,
                OUT[b, :, :n].copy() if record else None,
                counts[b, 1],
                HOLDS[b] if s.sampled else None,
            )
        )
    return out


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


def plant_matrices_callable(setup):
    """``(t, s, held, shared, run, w) -> (A, B, C)`` of the setup's plant (compiled or Python;
    :func:`~dobadrc.simulation.loop_rhs.plant_matrices`)."""
    ks = setup.scenario.plant.kernels()
    if ks is not None:
        f, h = ks
        return lambda t, s, held, sh, run, w: plant_matrices(t, s, held, f, h, sh, run, w)
    pl = setup.scenario.plant
    return lambda t, s, held, sh, run, w: plant_matrices_py(
        t, s, held, pl.f_into, pl.h_into, sh, run, w
    )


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


def _solve(rhs, a, b, s, rtol, atol, record, bounds):
    from scipy.integrate import solve_ivp

    nx = bounds.size

    def bound(t, y):
        return float(np.min(bounds - np.abs(y[:nx])))

    bound.terminal = True
    with np.errstate(all="ignore"):
        return solve_ivp(
            rhs, (a, b), s, method="DOP853", rtol=rtol, atol=atol, dense_output=record,
            events=bound if np.any(np.isfinite(bounds)) else None,
        )  # fmt: skip


def discrete_controllers(setup) -> list:
    """The per-channel :class:`~dobadrc.design.DiscreteController` a sampled run steps
    (delay and observer input of the channel; its limits act on the total input, so the
    engine passes them per sample)."""
    from ..design.discrete import DiscreteController

    return [
        DiscreteController(d, delay=ch.delay, observer_input=ch.observer_input)
        for d, ch in zip(setup.discrete, setup.scenario.channels, strict=True)
    ]


def _run_reference(setup, record, rtol, atol, controllers=None):
    sc = setup.scenario
    rhs, counter, w = _rhs_callable(setup)
    rhs, last_t = _budgeted(rhs, counter, sc.solver.max_steps)
    s = setup.run.x0[: setup.run.ns].copy()
    t_out = setup.t_out
    states = np.full((t_out.size, s.size), np.nan) if record else None
    bounds = setup.shared.bounds
    nk = n_samples(setup) if setup.sampled else 0
    holds = np.zeros((nk, setup.nch, 2)) if setup.sampled else None
    if setup.sampled:
        from ..design.sample_step import sample_bounds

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
                r, rn = sc_reference(setup, tk, c, view)
                ff = setup.run.ff[c] * rn
                lo, hi = sample_bounds(*ch.limits, ch.rate_limit or math.inf, Ts, E_prev[c], ff)
                cmd = dc.step(y[ch.output] - r, u_min=lo, u_max=hi)
                w.held[c] = ff + dc.u_prev
                E_prev[c] = w.held[c]
                holds[k, c] = (w.held[c], cmd)
        inner = [tk] + [b for b in setup.breaks if tk < b < t_next] + [t_next]
        for a, b in zip(inner[:-1], inner[1:], strict=True):
            try:
                sol = _solve(rhs, a, b, s, rtol, atol, record, bounds)
            except _StepBudget:
                code = I.STATUS_MAXSTEPS
                return _finish(setup, "reference", code, last_t[0], s, t_out, states, counter[0],
                               holds)  # fmt: skip
            t_end = sol.t[-1]
            if record:
                m = (t_out >= a) & (t_out <= t_end) if a == 0.0 else (t_out > a) & (t_out <= t_end)
                if np.any(m):
                    states[m] = sol.sol(t_out[m]).T
            s = sol.y[:, -1]
            code = I.diverged(s, bounds)
            if sol.status == -1 and code == I.STATUS_OK:
                code = I.STATUS_STEPSIZE
            if sol.status == 1 and code == I.STATUS_OK:
                code = I.STATUS_DIVERGED
            if code != I.STATUS_OK:
                return _finish(setup, "reference", code, t_end, s, t_out, states, counter[0], holds)
    return _finish(setup, "reference", I.STATUS_OK, sc.t_final, s, t_out, states, counter[0], holds)


def sc_reference(setup, t, c, v=None):
    """``(r, r^(n))`` of channel ``c`` at ``t`` (the engine's own evaluation); ``v`` is a
    view from ``make_view_py`` (made here when not given)."""
    from ..references import reference_value

    if v is None:
        v = make_view_py(setup.shared, setup.run, make_work(setup.shared, setup.run.ns))
    return reference_value(
        float(t), c, v.ref_kind[c], v.ref_par, v.ref_c0, v.ref_n0[c], v.ref_cn, v.ref_nn[c],
        v.ncol, v.ch_order[c], v.tables, v.ref_tab[2 * c], v.ref_tab[2 * c + 1],
    )  # fmt: skip


def simulate(
    scenario, engine="fast", record=True, rtol=None, atol=None, controllers=None
) -> SimulationResult:
    """Simulate one closed-loop run.

    Parameters
    ----------
    scenario : Scenario
        Plant, channels, disturbances, horizon.
    engine : {"fast", "reference"}
        Compiled Dormand-Prince 5(4) (default) or scipy's DOP853 on the same right-hand
        side.  A plant that does not compile runs on the reference engine (a warning says
        so; ``result.engine`` tells which ran).
    record : bool
        Keep the sampled time series (``scenario.solver.output_dt``).
    rtol, atol : float, optional
        Override the scenario's tolerances.
    controllers : sequence, optional
        Sampled runs on the reference engine only: per channel, an object stepped in place
        of the Python controller, with the interface of
        :class:`~dobadrc.design.DiscreteController` (``step(e, u_min=, u_max=)``, ``x``,
        ``u_prev``), freshly reset; e.g. compiled C from
        :func:`dobadrc.codegen.load_c_controller` (processor-in-the-loop).

    Returns
    -------
    SimulationResult
        An unstable or diverging run is a result (``stable=False``, reason in ``status``).
    """
    if engine not in ENGINES:
        raise ValueError(f"engine must be one of {', '.join(ENGINES)} (got {engine!r})")
    setup = build(scenario)
    if engine == "fast" and scenario.plant.kernels() is None:
        warnings.warn(
            f"plant {scenario.plant.name!r} is not compiled "
            f"({scenario.plant.why_not_compiled}): running the reference engine",
            stacklevel=2,
        )
        engine = "reference"
    if controllers is not None:
        if engine != "reference" or not setup.sampled:
            raise ValueError("controllers= replaces sampled controllers on the reference engine")
        if len(controllers) != setup.nch:
            raise ValueError(f"controllers: need one per channel ({setup.nch})")
        for c, (obj, d) in enumerate(zip(controllers, setup.discrete, strict=True)):
            if np.shape(obj.x) != (d.nstates,):
                raise ValueError(
                    f"controllers[{c}]: state size {np.shape(obj.x)}, need {d.nstates}"
                )
    if engine == "fast":
        return run_batch([setup], record, rtol, atol)[0]
    sv = scenario.solver
    return _run_reference(
        setup,
        record,
        sv.rtol if rtol is None else rtol,
        sv.atol if atol is None else atol,
        controllers,
    )
