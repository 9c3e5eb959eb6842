"""The paper's flexible crane with its DC motors (Section III, Table I): its equations of
motion, statics (rest poses, holding inputs, linearisation, flat outputs), the crane as a
:class:`~dobadrc.Plant`, a python-control system, and its drawing."""

from ._drawing import draw_crane, plot_poses
from ._equations import (
    PARAM_NAMES,
    CraneParams,
    crane_accelerations,
    end_effector,
    kinetic_energy,
    mass_matrix,
    motor_forces,
    potential_energy,
    potential_hessian,
    state_derivative,
)
from ._info import crane_info
from ._iosystem import crane_iosystem
from ._plant import OUTPUT_ROW_NAMES, PHYSICAL_PARAMS, UNCERTAIN_PARAMS, crane_plant
from ._statics import flat_output_rows, holding_inputs, input_gains, linearize, rest_pose

__all__ = [
    "crane_accelerations",
    "crane_info",
    "crane_iosystem",
    "crane_plant",
    "CraneParams",
    "draw_crane",
    "end_effector",
    "flat_output_rows",
    "holding_inputs",
    "input_gains",
    "kinetic_energy",
    "linearize",
    "mass_matrix",
    "motor_forces",
    "OUTPUT_ROW_NAMES",
    "PARAM_NAMES",
    "PHYSICAL_PARAMS",
    "plot_poses",
    "potential_energy",
    "potential_hessian",
    "rest_pose",
    "state_derivative",
    "UNCERTAIN_PARAMS",
]
