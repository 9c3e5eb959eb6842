"""dobadrc: disturbance-observer-based ADRC design, analysis and simulation, for any plant.

The flat public API (harold / python-control style)::

    from dobadrc import Plant, Channel, Scenario, DOBADRC, tuning_from_paper, simulate

The schemes: :class:`ROESOADRC` (paper eq 3, 7, 10), :class:`DOBADRC` (eq 13-15, Fig. 1),
their disturbance observer :class:`DisturbanceObserver` (eq 11-12), and the baselines
:class:`LESOADRC` (full-order linear ADRC) and :class:`PID`; :func:`design_from_paper` builds
any of them from the paper's ``(wn, zeta, eps)`` at matched bandwidth.
"""

import importlib
import sys

from ._version import __version__  # noqa: F401 (the package version)

if sys.platform == "win32":  # pragma: no cover - refused, not tested
    raise ImportError(
        "dobadrc does not support Windows: its result store and output-folder locks use fcntl "
        "(POSIX); run it under WSL, on Linux or on macOS"
    )


#: where each public name lives; imported on first use, so that ``import dobadrc`` (and the
#: command line's start, which must answer Ctrl-C at once) stays light
_WHERE = {
    "chain": ".plants",
    "Channel": ".loop",
    "ChannelGroup": ".loop",
    "ConstantReference": ".references",
    "crane_plant": ".plants",
    "dc_motor": ".plants",
    "design_from_bandwidths": ".design",
    "design_from_paper": ".design",
    "DiscreteController": ".design",
    "DisturbanceObserver": ".design",
    "DOBADRC": ".design",
    "FunctionReference": ".references",
    "grid_points": ".studies",
    "LESOADRC": ".design",
    "LoopGain": ".analysis",
    "loop_gain": ".analysis",
    "loop_margins": ".analysis",
    "beta_interval": ".analysis",
    "plant_loop_gain": ".analysis._plant_loops",
    "plant_loop_margins": ".analysis._plant_loops",
    "LESOTuning": ".design",
    "load_config": ".config",
    "MeasurementNoise": ".noise",
    "monte_carlo_points": ".studies",
    "pendulum": ".plants",
    "PID": ".design",
    "Plant": ".plants",
    "RestToRest": ".references",
    "ROESOADRC": ".design",
    "run_sweep": ".studies",
    "Scenario": ".loop",
    "simulate": ".simulation",
    "SimulationResult": ".simulation",
    "SineDisturbance": ".disturbances",
    "SolverSettings": ".loop",
    "SpecWaveform": ".disturbances",
    "StepDisturbance": ".disturbances",
    "SweepPoint": ".studies",
    "TabulatedDisturbance": ".disturbances",
    "Tuning": ".design",
    "tuning_from_paper": ".design",
    "two_mass": ".plants",
}

__all__ = sorted(_WHERE, key=str.lower)


def __getattr__(name):
    try:
        module = _WHERE[name]
    except KeyError:
        raise AttributeError(f"module 'dobadrc' has no attribute {name!r}") from None
    value = getattr(importlib.import_module(module, __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_WHERE))
