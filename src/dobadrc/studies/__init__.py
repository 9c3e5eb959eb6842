"""Studies over many runs: sweeps and Monte Carlo (:mod:`~dobadrc.studies._sweep`), linearised
robust sets and parameter intervals of a plant (:mod:`~dobadrc.studies._robust`), and the
tuner (:mod:`~dobadrc.studies._tune`)."""

from ._points import SweepPoint, beta_grid, grid_points, monte_carlo_points, parse_range
from ._robust import (
    RobustSet,
    beta_scale_interval,
    param_scale_interval,
    robust_set,
    scale_interval,
)
from ._sweep import SweepJob, point_scenario, run_sweep
from ._tune import TuneResult, TuneSettings, pareto_front, tune, tuned_config

__all__ = [
    "beta_grid",
    "beta_scale_interval",
    "grid_points",
    "monte_carlo_points",
    "param_scale_interval",
    "pareto_front",
    "parse_range",
    "point_scenario",
    "robust_set",
    "RobustSet",
    "run_sweep",
    "scale_interval",
    "SweepJob",
    "SweepPoint",
    "tune",
    "tuned_config",
    "TuneResult",
    "TuneSettings",
]
