"""Sampled-data controllers: emulation of a continuous design (ZOH, Tustin, forward Euler),
the direct z-domain design, and the one sample step that the Python controller, both
engines and the exported C code share."""

from ._controller import DISCRETIZATIONS, DiscreteController, DiscreteSystem, chain_zoh, discretize
from ._direct import direct_design, discretize_controller
from ._sample_step import run_samples, sample_bounds, sample_step, solve_limited

__all__ = [
    "DISCRETIZATIONS",
    "DiscreteController",
    "DiscreteSystem",
    "chain_zoh",
    "direct_design",
    "discretize",
    "discretize_controller",
    "run_samples",
    "sample_bounds",
    "sample_step",
    "solve_limited",
]
