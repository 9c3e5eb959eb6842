"""The engine: integrators (compiled Dormand-Prince 5(4) and DOP853 with their sampled-data
driver, scipy's DOP853 as the reference), the two engines over the loop model of
:mod:`dobadrc.loop`, results with their metrics, verdicts and plots."""

from ._engines import ENGINES, run_batch, simulate
from ._metrics import tracking_metrics
from ._plotting import plot_channels
from ._result import SimulationResult
from ._specs import SPEC_NAMES, response_specs
from ._tracking import tracking

__all__ = [
    "ENGINES",
    "plot_channels",
    "response_specs",
    "run_batch",
    "simulate",
    "SPEC_NAMES",
    "SimulationResult",
    "tracking",
    "tracking_metrics",
]
