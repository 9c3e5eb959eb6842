"""Simulation: the generic closed loop (plant + channels), its compiled and reference
engines, results, stability and sweeps."""

from .arrays import RunSetup, build
from .budget import allow_large
from .engines import ENGINES, run_batch, simulate
from .loop import Channel, Scenario, SolverSettings
from .metrics import tracking_metrics
from .result import SimulationResult
from .sweep import SweepPoint, beta_grid, grid_points, monte_carlo_points, parse_range, run_sweep

__all__ = [
    "ENGINES",
    "Channel",
    "RunSetup",
    "allow_large",
    "Scenario",
    "SimulationResult",
    "SolverSettings",
    "SweepPoint",
    "beta_grid",
    "grid_points",
    "monte_carlo_points",
    "parse_range",
    "run_sweep",
    "build",
    "run_batch",
    "simulate",
    "tracking_metrics",
]
