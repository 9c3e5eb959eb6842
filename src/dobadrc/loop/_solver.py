"""The integrator's settings of a run: tolerances, step budget, recording, method."""

from __future__ import annotations

import math
from dataclasses import dataclass

from .._vocabulary import METHODS

__all__ = ["ATOL_MAX", "RTOL_MAX", "RTOL_MIN", "SolverSettings", "check_tolerances"]


#: the tolerances the engines accept: looser than RTOL_MAX the error control no longer
#: bounds anything (rtol 0.1 gave a negative ISE), tighter than RTOL_MIN is below the
#: rounding of a double over a run
RTOL_MIN, RTOL_MAX = 1e-14, 1e-3
ATOL_MAX = 1e-2


def check_tolerances(rtol, atol) -> None:
    """Refuse tolerances outside ``RTOL_MIN <= rtol <= RTOL_MAX``, ``0 < atol <= ATOL_MAX``."""
    for name, v, lo, hi in (("rtol", rtol, RTOL_MIN, RTOL_MAX), ("atol", atol, 0.0, ATOL_MAX)):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not (lo <= v <= hi and v > 0):
            raise ValueError(f"solver {name} must be a number in [{lo:g}, {hi:g}] (got {v!r})")


@dataclass(frozen=True)
class SolverSettings:
    """Integrator tolerances, step budget and the sampling of recorded signals [s].

    ``rtol`` in ``[1e-14, 1e-3]``, ``atol`` in ``(0, 1e-2]`` (:func:`check_tolerances`)."""

    rtol: float = 1e-8
    atol: float = 1e-8
    output_dt: float = 0.01
    max_steps: int = 2_000_000
    #: the error RMS divides by this many states (None: the run's state count)
    norm_size: int | None = None
    #: the fast engine's method: ``"dopri5"`` (Dormand-Prince 5(4), the default) or
    #: ``"dop853"`` (order 8: every ISE of the crane's beta sweep to 2e-7 at rtol 1e-5, in
    #: half the time, but a lightly damped mode's recorded signals can then be far off)
    method: str = "dopri5"

    def __post_init__(self):
        check_tolerances(self.rtol, self.atol)
        for name in ("output_dt",):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not 0 < v < math.inf:
                raise ValueError(f"solver {name} must be a finite number > 0 (got {v!r})")
        if not isinstance(self.max_steps, int) or self.max_steps < 1:
            raise ValueError(f"solver max_steps must be an integer >= 1 (got {self.max_steps!r})")
        if self.method not in METHODS:
            raise ValueError(
                f"solver method must be one of {', '.join(METHODS)} (got {self.method!r})"
            )
        if self.norm_size is not None and (
            not isinstance(self.norm_size, int) or self.norm_size < 1
        ):
            raise ValueError(f"solver norm_size must be an integer >= 1 (got {self.norm_size!r})")
