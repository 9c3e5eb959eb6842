"""Plants: the flexible moving crane with DC motors (paper section III) and its pieces."""

from .crane import (
    PARAM_NAMES,
    CraneParams,
    crane_accelerations,
    end_effector,
    flat_output_rows,
    holding_inputs,
    input_gains,
    kinetic_energy,
    linearize,
    motor_forces,
    potential_energy,
    potential_hessian,
    rest_pose,
    state_derivative,
)

__all__ = [
    "CraneParams",
    "PARAM_NAMES",
    "crane_accelerations",
    "motor_forces",
    "end_effector",
    "flat_output_rows",
    "holding_inputs",
    "input_gains",
    "kinetic_energy",
    "linearize",
    "potential_energy",
    "potential_hessian",
    "rest_pose",
    "state_derivative",
]
