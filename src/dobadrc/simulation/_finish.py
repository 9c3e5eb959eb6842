"""How both engines finish a run: the status texts, the samples each records (all, or the
tail the ``tracked`` verdict is judged on) and the :class:`SimulationResult` they return."""

from __future__ import annotations

import numpy as np

from ..loop._stability import spectral_abscissa
from . import _integrator as I
from ._result import SimulationResult
from ._tracking import tail_times

__all__ = ["STATUS_TEXT", "finish", "n_samples", "recorded_times"]

STATUS_TEXT = {
    I.STATUS_OK: "completed",
    I.STATUS_NONFINITE: "non-finite state (NaN or inf)",
    I.STATUS_DIVERGED: "state left the sane range (|x_i| > the plant's bounds)",
    I.STATUS_STEPSIZE: "step size underflow (blow-up)",
    I.STATUS_MAXSTEPS: "too many integration steps",
}


def n_samples(setup) -> int:
    """Number of controller samples over ``[0, T)``."""
    sc = setup.scenario
    return int(np.ceil(sc.t_final / sc.sample_time - 1e-9))


def recorded_times(setup, record: bool) -> np.ndarray:
    """The output samples an engine records: all of them, or only the tail from which the
    ``tracked`` verdict is judged (:func:`~dobadrc.simulation._tracking.tail_times`)."""
    return setup.t_out if record else tail_times(setup)


def finish(setup, engine, code, t_end, s_final, t, states, n_rhs, holds, record):
    """The result of a run; ``(t, states)`` are the samples at
    :func:`recorded_times` (the whole run when ``record``, else the tail)."""
    keep = t <= t_end
    t, states = t[keep], states[keep]
    tail = t >= tail_times(setup)[0]
    res = SimulationResult(
        setup,
        engine,
        STATUS_TEXT.get(int(code), f"status {code}"),
        float(t_end),
        np.asarray(s_final, dtype=float).copy(),
        t if record else None,
        states if record else None,
        int(n_rhs),
        holds=holds,
        tail_t=t[tail],
        tail_states=states[tail],
    )
    res.spectral_abscissa = spectral_abscissa(setup, res)
    return res
