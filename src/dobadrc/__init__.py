"""dobadrc: disturbance-observer-based ADRC design, analysis and simulation, for any plant.

The flat public API (harold / python-control style)::

    from dobadrc import Plant, Channel, Scenario, DOBADRC, tuning_from_bandwidth, simulate

The schemes: :class:`ROESOADRC` (paper eq 3, 7, 10), :class:`DOBADRC` (eq 13-15, Fig. 1),
their disturbance observer :class:`DisturbanceObserver` (eq 11-12), and the baselines
:class:`LESOADRC` (full-order linear ADRC) and :class:`PID`; :func:`design_from_paper` builds
any of them from the paper's ``(wn, zeta, eps)`` at matched bandwidth.
"""

from .design import (
    DOBADRC,
    LESOADRC,
    PID,
    ROESOADRC,
    DisturbanceObserver,
    LESOTuning,
    Tuning,
    design_from_bandwidths,
    design_from_paper,
    tuning_from_bandwidth,
)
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

__version__ = "0.3.0"

__all__ = [
    "Channel",
    "Constant",
    "DOBADRC",
    "DiscreteController",
    "DisturbanceObserver",
    "FunctionReference",
    "LESOADRC",
    "LESOTuning",
    "PID",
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
    "design_from_bandwidths",
    "design_from_paper",
    "grid_points",
    "load_config",
    "monte_carlo_points",
    "pendulum",
    "run_sweep",
    "simulate",
    "tuning_from_bandwidth",
    "two_mass",
]
