"""Simulation: the generic closed loop (plant + channels), its compiled and reference
engines, results, stability and sweeps."""

from .arrays import RunSetup, build
from .engines import ENGINES, run_batch, simulate
from .loop import Channel, Scenario, SolverSettings
from .metrics import tracking_metrics
from .result import SimulationResult

__all__ = [
    "ENGINES",
    "Channel",
    "RunSetup",
    "Scenario",
    "SimulationResult",
    "SolverSettings",
    "build",
    "run_batch",
    "simulate",
    "tracking_metrics",
]
