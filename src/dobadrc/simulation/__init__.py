"""Simulation: the closed loop on the crane, its engines, metrics and sweeps."""

from .closed_loop import ENGINES, RunSetup, SimulationResult, build_run, simulate
from .metrics import tracking_metrics
from .scenario import ChannelTuning, Scenario, SolverSettings, load_scenario
from .sweep import SweepPoint, beta_grid, grid_points, monte_carlo_points, run_sweep

__all__ = [
    "ENGINES",
    "ChannelTuning",
    "RunSetup",
    "Scenario",
    "SimulationResult",
    "SolverSettings",
    "SweepPoint",
    "beta_grid",
    "build_run",
    "grid_points",
    "load_scenario",
    "monte_carlo_points",
    "run_sweep",
    "simulate",
    "tracking_metrics",
]
