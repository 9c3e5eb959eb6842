"""Drawing of the crane at given poses (matplotlib)."""

from __future__ import annotations

import numpy as np

from ._equations import P_L1, P_L2, CraneParams, end_effector

__all__ = ["draw_crane", "plot_poses"]


def draw_crane(ax, params: CraneParams, q, *, color="tab:blue", label=None, alpha=1.0):
    """Draw cart, both links and the end effector for the pose ``q = (x, th1, th2)`` [m, rad]."""
    p = params.to_array()
    x, th1, th2 = (float(v) for v in q)
    j1 = np.array([x, 0.0])
    j2 = j1 + p[P_L1] * np.array([np.sin(th1), np.cos(th1)])
    tip = j2 + p[P_L2] * np.array([np.sin(th2), np.cos(th2)])
    from matplotlib.patches import Rectangle

    ax.add_patch(Rectangle((x - 0.4, -0.35), 0.8, 0.35, color=color, alpha=0.3 * alpha))
    ax.plot(*np.column_stack([j1, j2, tip]), "-o", color=color, lw=3, alpha=alpha, label=label)
    X, Y = end_effector(p, np.array([x, th1, th2]))
    ax.plot([X], [Y], "*", color=color, ms=12, alpha=alpha)
    return ax


def plot_poses(params: CraneParams, poses, labels, *, target=None):
    """Figure with the crane drawn at each pose; ``target`` marks the desired end effector."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 5))
    colors = ["tab:blue", "tab:red", "tab:green", "tab:purple"]
    for k, (q, lab) in enumerate(zip(poses, labels, strict=True)):
        draw_crane(ax, params, q, color=colors[k % 4], label=lab)
    if target is not None:
        ax.plot([target[0]], [target[1]], "kx", ms=12, mew=2, label="target end effector")
    ax.axhline(-0.35, color="k", lw=1)
    ax.set_aspect("equal")
    ax.set_xlabel("X [m]")
    ax.set_ylabel("Y [m]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("flexible moving crane: initial and final rest poses")
    return fig
