"""Closed loops of a controller with the nominal integrator chain ``e^(n) = beta u + xi``.

Built from the controllers' state-space realisations only (no formula is reused), so that
they check the paper's sensitivity formulas independently::

    xi --(+)--> [ 1/s^n ] --+--> e
         ^                  |
    beta u <-- [controller (e, u_applied = u)] <--+
"""

from __future__ import annotations

import numpy as np

from ..design._linear import LinearSystem

__all__ = ["integrator_chain", "nominal_loop"]


def integrator_chain(n: int, beta: float) -> LinearSystem:
    """The nominal plant ``e^(n) = beta u + xi`` with states ``(e, e', ..., e^(n-1))``.

    Inputs ``(u, xi)``, output ``e``.
    """
    A = np.eye(n, k=1)
    B = np.zeros((n, 2))
    B[-1] = [beta, 1.0]
    C = np.zeros((1, n))
    C[0, 0] = 1.0
    return LinearSystem(
        A,
        B,
        C,
        np.zeros((1, 2)),
        ("u", "xi"),
        ("e",),
        tuple(f"e{k}" for k in range(1, n + 1)),
        name="chain",
    )


def nominal_loop(controller) -> LinearSystem:
    """Closed loop of ``controller`` with its nominal chain, from ``xi`` to every signal.

    Parameters
    ----------
    controller : ROESOADRC or DOBADRC
        Any design object with ``n``, ``beta`` and ``system()``.

    Returns
    -------
    LinearSystem
        Input ``xi``; outputs ``e`` followed by the controller's outputs (``u`` and estimates).
        Its ``A`` has the closed-loop characteristic polynomial as characteristic polynomial.
    """
    ctrl = controller.system().close_loop("u", "u_applied")  # inputs: (e,)
    plant = integrator_chain(controller.n, controller.beta)
    m = ctrl.nstates
    iu = ctrl.index("u")
    cu, du = ctrl.C[iu], ctrl.D[iu, 0]
    c_e = plant.C[0]
    bu, bxi = plant.B[:, 0], plant.B[:, 1]
    A = np.block(
        [
            [plant.A + np.outer(bu, du * c_e), np.outer(bu, cu)],
            [np.outer(ctrl.B[:, 0], c_e), ctrl.A],
        ]
    )
    B = np.concatenate([bxi, np.zeros(m)])[:, None]
    C = np.vstack(
        [
            np.concatenate([c_e, np.zeros(m)])[None, :],
            np.hstack([np.outer(ctrl.D[:, 0], c_e), ctrl.C]),
        ]
    )
    D = np.zeros((C.shape[0], 1))
    return LinearSystem(
        A,
        B,
        C,
        D,
        ("xi",),
        ("e",) + ctrl.outputs,
        plant.states + ctrl.states,
        name=f"{ctrl.name}_loop",
    )
