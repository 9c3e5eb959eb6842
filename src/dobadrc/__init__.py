"""dobadrc: disturbance-observer-based ADRC design, analysis and simulation, for any plant.

The flat public API (harold / python-control style)::

    from dobadrc import Plant, Channel, Scenario, DOBADRC, tuning_from_bandwidth, simulate
"""

from .design import DOBADRC, ROESOADRC, DisturbanceObserver, Tuning, tuning_from_bandwidth
from .design.discrete import DiscreteController
from .disturbances import Sine, SpecWaveform, Step, Tabulated
from .plants import Plant, chain, crane_plant, dc_motor, pendulum, two_mass
from .references import Constant, FunctionReference, RestToRest
from .simulation import (
    Channel,
    Scenario,
    SimulationResult,
    SolverSettings,
    SweepPoint,
    grid_points,
    monte_carlo_points,
    run_sweep,
    simulate,
)
from .simulation.config import load_config

__version__ = "0.2.0"

__all__ = [
    "Channel",
    "Constant",
    "DOBADRC",
    "DiscreteController",
    "DisturbanceObserver",
    "FunctionReference",
    "Plant",
    "ROESOADRC",
    "RestToRest",
    "Scenario",
    "SimulationResult",
    "Sine",
    "SolverSettings",
    "SpecWaveform",
    "Step",
    "SweepPoint",
    "Tabulated",
    "Tuning",
    "chain",
    "crane_plant",
    "dc_motor",
    "grid_points",
    "load_config",
    "monte_carlo_points",
    "pendulum",
    "run_sweep",
    "simulate",
    "tuning_from_bandwidth",
    "two_mass",
]
