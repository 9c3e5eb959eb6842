"""
A MIMO plant decoupled: a channel group
=======================================

Demonstrates :class:`dobadrc.ChannelGroup`: two outputs of a plant whose inputs are
coupled, ``y'' = B u + B d`` with ``B = [[2, 0.8], [-0.5, 1.5]]`` (a planar stage driven
by two skewed motors, positions in m, forces in N, unit masses), closed as one group::

    u = B_hat^-1 v        each output:  y_i'' = v_i + xi_i

Each channel is then the DOB+ADRC loop of its own double integrator, and the coupling that
remains (here none: ``B_hat = B``) is part of the total disturbance its observer estimates.
Without the group, the same two SISO loops fight each other through ``B``: the step load on
the first motor at 3 s moves both outputs, and the first output's ISE is 8.5 times larger
and the second's 137 times.
"""

import matplotlib.pyplot as plt
import numpy as np

from dobadrc import (
    Channel,
    ChannelGroup,
    Plant,
    RestToRest,
    Scenario,
    SolverSettings,
    StepDisturbance,
    simulate,
)

B = np.array([[2.0, 0.8], [-0.5, 1.5]])
A = np.zeros((4, 4))
A[0, 1] = A[2, 3] = 1.0
Bfull = np.zeros((4, 2))
Bfull[1], Bfull[3] = B
plant = Plant.from_lti((A, Bfull, np.array([[1.0, 0, 0, 0], [0, 0, 1, 0]]), np.zeros((2, 2))))


def channels(betas):
    return [Channel(output=k, input=k, order=2, scheme="dob_adrc", beta=b,
                    tuning=(3.0, 1.0, 0.2), reference=RestToRest(0.0, r, t0=0.0, tf=2.0),
                    name=f"y{k + 1}")
            for k, (b, r) in enumerate(zip(betas, (1.0, -1.0), strict=True))]  # fmt: skip


solver = SolverSettings(rtol=1e-10, atol=1e-12)
load = [StepDisturbance(0, 0.3, 3.0)]
runs = {
    "group (u = B_hat^-1 v)": simulate(Scenario(plant, channels((1.0, 1.0)), load, t_final=6.0,
                                       solver=solver, groups=(ChannelGroup(("y1", "y2"), B),))),
    "two SISO loops (beta = diag B)": simulate(Scenario(plant, channels((2.0, 1.5)), load,
                                                        t_final=6.0, solver=solver)),
}  # fmt: skip
for label, r in runs.items():
    print(f"{label:32s} ISE_y1 {r.ISE('y1'):.4g}, ISE_y2 {r.ISE('y2'):.4g}, stable {r.stable}")

# %%
fig, axes = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
for label, r in runs.items():
    sig = r.signals()
    for ax, name in zip(axes, ("y1", "y2"), strict=True):
        ax.plot(sig["t"], sig[f"{name}.e"] * 1e3, label=label)
for ax, name in zip(axes, ("y1", "y2"), strict=True):
    ax.set_title(f"tracking error of {name}")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("e [mm]")
    ax.axvline(3.0, c="k", lw=0.6, ls=":")
axes[0].legend(fontsize=8)
