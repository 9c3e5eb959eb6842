"""Up-front estimates of the memory and work a run or a sweep needs, checked before anything
is allocated, so that a size that cannot fit is refused in one line instead of ending in a
``MemoryError`` or an afternoon of waiting.

Limits (:data:`LIMITS`) are deliberately generous for a workstation; ``with allow_large():``
(the command line's ``--allow-large``) lifts them.
"""

from __future__ import annotations

import contextlib
import contextvars

__all__ = ["LIMITS", "allow_large", "check_run", "check_samples", "check_sweep"]

#: memory of one run's recorded signals [bytes], controller samples per run, runs per sweep
LIMITS = {"memory_bytes": 2 * 2**30, "samples": 5e7, "runs": 2e6}

_ALLOWED = contextvars.ContextVar("dobadrc_allow_large", default=False)

_HINT = "(pass --allow-large, or use dobadrc.simulation.allow_large(), to run it anyway)"


@contextlib.contextmanager
def allow_large():
    """Lift :data:`LIMITS` inside the ``with`` block."""
    token = _ALLOWED.set(True)
    try:
        yield
    finally:
        _ALLOWED.reset(token)


def _size(x: float) -> str:
    for unit, f in (("TiB", 2**40), ("GiB", 2**30), ("MiB", 2**20)):
        if x >= f:
            return f"{x / f:.3g} {unit}"
    return f"{x / 1024:.3g} KiB"


def check_run(t_final: float, output_dt: float, sample_time, *, n_states: int) -> None:
    """``ValueError`` naming the setting when one run would record more than
    ``LIMITS["memory_bytes"]`` or take more than ``LIMITS["samples"]`` controller samples."""
    if _ALLOWED.get():
        return
    n_out = t_final / output_dt + 1.0
    mem = n_out * (n_states + 1) * 8.0 * 2.0  # the recorded states and the time grid, twice
    if mem > LIMITS["memory_bytes"]:
        raise ValueError(
            f"output_dt = {output_dt:g} s over t_final = {t_final:g} s records {n_out:.3g} "
            f"samples of {n_states} states, about {_size(mem)} (limit "
            f"{_size(LIMITS['memory_bytes'])}); raise output_dt {_HINT}"
        )
    if sample_time is not None:
        nk = t_final / sample_time
        if nk > LIMITS["samples"]:
            raise ValueError(
                f"sample_time = {sample_time:g} s over t_final = {t_final:g} s is {nk:.3g} "
                f"controller samples per run (limit {LIMITS['samples']:.3g}) {_HINT}"
            )


def check_samples(n: int, what: str) -> None:
    """``ValueError`` when a study of ``n`` linearisations or runs (``what`` names it)
    exceeds ``LIMITS["runs"]``."""
    if _ALLOWED.get() or n <= LIMITS["runs"]:
        return
    raise ValueError(f"{what}: {n:,} samples (limit {LIMITS['runs']:,.0f}; each is a "
                     f"linearisation or a run) {_HINT}")  # fmt: skip


def check_sweep(n_runs: int) -> None:
    """``ValueError`` when a sweep has more than ``LIMITS["runs"]`` runs."""
    if _ALLOWED.get() or n_runs <= LIMITS["runs"]:
        return
    raise ValueError(
        f"the sweep has {n_runs:,} runs (schemes x beta scales x parameter values or Monte "
        f"Carlo samples; limit {LIMITS['runs']:,.0f}) {_HINT}"
    )
