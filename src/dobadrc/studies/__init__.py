"""Studies over many runs: sweeps and Monte Carlo (:mod:`~dobadrc.studies.sweep`), linearised
robust sets and parameter intervals of a plant (:mod:`~dobadrc.studies.robust`), and the
tuner (:mod:`~dobadrc.studies.tune`)."""

from .points import SweepPoint, beta_grid, grid_points, monte_carlo_points, parse_range
from .sweep import run_sweep

__all__ = [
    "SweepPoint",
    "beta_grid",
    "grid_points",
    "monte_carlo_points",
    "parse_range",
    "run_sweep",
]
