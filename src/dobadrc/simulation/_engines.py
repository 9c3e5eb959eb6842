"""The engines: ``fast`` (the compiled batch integrator, a single run is a batch of one) and
``reference`` (scipy's DOP853 on the same right-hand side; sampled loops step the public
:class:`~dobadrc.design.DiscreteController` objects).  A plant whose functions do not
compile runs on the reference engine, with the loop RHS in Python."""

from __future__ import annotations

import warnings

import numpy as np

from ..loop._arrays import build, stack
from ..loop._solver import check_tolerances
from ..plants._base import PlantError
from . import _integrator as I
from ._finish import STATUS_TEXT, finish, n_samples, recorded_times
from ._reference_engine import run_reference
from ._result import SimulationResult

__all__ = ["ENGINES", "run_batch", "simulate"]

ENGINES = ("fast", "reference")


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


def _same_array(a, b) -> bool:
    """``np.array_equal(a, b)``, with a fast path for identical bytes (a sweep checks every
    member: 26 ``array_equal`` calls cost ~150 us a member, ~3 % of a crane run)."""
    if a is b:
        return True
    if isinstance(a, np.ndarray) and isinstance(b, np.ndarray):
        if a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes():
            return True
    return bool(np.array_equal(a, b))


def run_batch(setups, record=False, rtol=None, *, atol=None):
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
    check_tolerances(rtol, atol)
    B = stack([s.run for s in setups])
    nb, ns = B.x0.shape
    counts, t_reached, S_final = np.zeros((nb, 2), np.int64), np.zeros(nb), np.zeros((nb, ns))
    t_rec = recorded_times(ref, record)
    OUT = np.zeros((nb, t_rec.size, ns))
    nk = n_samples(ref) if ref.sampled else 0
    HOLDS = np.zeros((nb, nk, ref.nch, 2))
    method = I.METHOD_DOP853 if sc.solver.method == "dop853" else I.METHOD_DOPRI5
    tol = (float(rtol), float(atol), float(sc.solver.norm_size or 0), method)
    I.integrate_batch(
        f, h, ref.shared, B, (ref.breaks, t_rec), tol, sc.solver.max_steps, OUT, HOLDS,
        counts, t_reached, S_final,
    )  # fmt: skip
    out = []
    for b, s in enumerate(setups):
        n = s.run.ns
        out.append(
            finish(
                s,
                "fast",
                counts[b, 0],
                t_reached[b],
                S_final[b, :n],
                t_rec,
                OUT[b, :, :n].copy(),
                counts[b, 1],
                HOLDS[b] if s.sampled else None,
                record,
            )
        )
    return out


def simulate(
    scenario, engine="fast", record=True, *, rtol=None, atol=None, controllers=None
) -> SimulationResult:
    """Simulate one closed-loop run.

    Parameters
    ----------
    scenario : Scenario
        Plant, channels, disturbances, horizon.
    engine : {"fast", "reference"}
        The compiled integrator (``scenario.solver.method``: Dormand-Prince 5(4), the
        default, or DOP853) or scipy's DOP853 on the same right-hand side.  A plant that
        does not compile runs on the reference engine (a warning says so; ``result.engine``
        tells which ran).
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
    sv = scenario.solver
    rtol = sv.rtol if rtol is None else rtol
    atol = sv.atol if atol is None else atol
    if engine == "fast":
        res = run_batch([setup], record, rtol, atol=atol)[0]
    else:
        res = run_reference(setup, record, rtol, atol=atol, controllers=controllers)
    raise_plant_error(scenario, res, rtol, atol)
    return res


def raise_plant_error(scenario, res, rtol, atol) -> bool:
    """Raise the plant's own :class:`~dobadrc.plants.PlantError` where ``res`` stopped as a
    raising compiled plant does; otherwise return whether it was replayed (the mark was
    there, yet the Python functions raised nothing).

    A compiled plant cannot pass an exception out of its C callback: it returns NaN, every
    step is rejected and the step size underflows with the state still finite (a loop that
    blows up by itself ends non-finite or out of range, and is not replayed).  Such a run's
    Python functions are run on the reference engine up to where it stopped, which raises
    the plant's error with its message and time; a run that stopped for another reason is
    left as it was."""
    pl = scenario.plant
    if not (res.status == STATUS_TEXT[I.STATUS_STEPSIZE] and pl.compiled and pl.python_code
            and np.all(np.isfinite(res.final_state))):  # fmt: skip
        return False
    import dataclasses

    plain = dataclasses.replace(scenario.plant, compiled=False, _kernels=None, _factory=None)
    probe = scenario.replace(plant=plain, t_final=min(scenario.t_final, res.t_end * 1.001 + 1e-9))
    try:
        run_reference(build(probe), False, rtol, atol=atol)
    except PlantError:
        raise
    except Exception:  # noqa: BLE001 - the diagnosis found no plant error: keep the result
        return True
    return True
