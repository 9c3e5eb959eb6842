"""The paper's flexible crane with its DC motors (Section III, Table I): its equations of
motion, statics (rest poses, holding inputs, linearisation, flat outputs), the crane as a
:class:`~dobadrc.Plant`, a python-control system, and its drawing."""

from .equations import (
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
from .info import crane_info
from .plant import crane_plant
from .statics import flat_output_rows, holding_inputs, input_gains, linearize, rest_pose

__all__ = [
    "PARAM_NAMES",
    "CraneParams",
    "crane_accelerations",
    "crane_info",
    "crane_plant",
    "end_effector",
    "flat_output_rows",
    "holding_inputs",
    "input_gains",
    "kinetic_energy",
    "linearize",
    "motor_forces",
    "potential_energy",
    "potential_hessian",
    "rest_pose",
    "state_derivative",
]
