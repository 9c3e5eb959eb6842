"""The engine: integrators (compiled Dormand-Prince 5(4) and its sampled-data driver, scipy's
DOP853 as the reference), the two engines over the loop model of :mod:`dobadrc.loop`,
results with their metrics, verdicts and plots."""

from .engines import ENGINES, run_batch, simulate
from .metrics import tracking_metrics
from .result import SimulationResult

__all__ = ["ENGINES", "SimulationResult", "run_batch", "simulate", "tracking_metrics"]
