"""What ``dobadrc crane info`` prints: the crane's model facts in one dict."""

from __future__ import annotations

from ._equations import CraneParams, end_effector
from ._statics import flat_output_rows, holding_inputs, input_gains, linearize, rest_pose

__all__ = ["crane_info"]


def crane_info(target=(2.5, 2.5)) -> dict:
    """Facts of the default crane (Table I) as a JSON-ready dict: its linearisation at the
    upright pose, flat-output rows, input gains, the rest pose with the end effector at
    ``target`` [m] and the inputs that hold it (``dobadrc crane info --json``)."""
    params = CraneParams()
    lin = linearize(params)
    r1, r3 = flat_output_rows(params)
    q_f = rest_pose(params, float(target[0]), float(target[1]))
    hold = holding_inputs(params, q_f)
    X, Y = end_effector(params.to_array(), q_f)
    return {
        "M0": lin["M"].tolist(),
        "K": lin["K"].tolist(),
        "y1_row": r1.tolist(),
        "y2_row": r3.tolist(),
        **input_gains(params),
        "q_final": q_f.tolist(),
        "end_effector_final": [float(X), float(Y)],
        "target": [float(target[0]), float(target[1])],
        "y_final": [float(r1 @ q_f), float(r3 @ q_f)],
        "holding_inputs": {k: float(hold[k]) for k in ("F", "tau", "E1", "E2")},
        "link2_balance_residual": hold["link2_balance_residual"],
        "params": params.as_dict(),
        "units": {
            "q": "m, rad, rad",
            "F": "N",
            "tau": "N m",
            "E": "V",
            "beta11_star": "(kg m/s^2)/V",
            "beta22_star": "y2 units/s^4 per V",
        },
    }
