"""Plants: the :class:`Plant` type every engine runs, its constructors, and the built-in
library (the paper's crane with its DC motors, a pendulum, a DC motor, a two-mass drive and
the integrator chain).  Plants know nothing of controllers or engines."""

from .base import Plant, PlantCompileWarning, PlantError
from .crane import (
    PARAM_NAMES,
    CraneParams,
    crane_accelerations,
    end_effector,
    kinetic_energy,
    motor_forces,
    potential_energy,
    potential_hessian,
    state_derivative,
)
from .crane_plant import crane_plant
from .crane_statics import flat_output_rows, holding_inputs, input_gains, linearize, rest_pose
from .library import BUILTIN, chain, dc_motor, pendulum, two_mass
from .lti import lti_matrices

BUILTIN = {**BUILTIN, "crane": crane_plant}

__all__ = [
    "BUILTIN",
    "CraneParams",
    "PARAM_NAMES",
    "Plant",
    "PlantCompileWarning",
    "PlantError",
    "chain",
    "crane_accelerations",
    "crane_plant",
    "dc_motor",
    "end_effector",
    "flat_output_rows",
    "holding_inputs",
    "input_gains",
    "kinetic_energy",
    "linearize",
    "lti_matrices",
    "motor_forces",
    "pendulum",
    "potential_energy",
    "potential_hessian",
    "rest_pose",
    "state_derivative",
    "two_mass",
]
