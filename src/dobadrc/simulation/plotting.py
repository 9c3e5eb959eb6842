"""Figures of closed-loop runs (Fig. 4 style)."""

from __future__ import annotations

import numpy as np

__all__ = ["plot_tracking"]


def plot_tracking(results, labels, fig=None):
    """Outputs with references, tracking errors and applied inputs, one line per run.

    Parameters
    ----------
    results : list of SimulationResult
        Recorded runs.
    labels : list of str
        Legend labels.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    if fig is None:
        fig, axes = plt.subplots(3, 2, figsize=(12, 9), sharex=True)
    else:
        axes = np.array(fig.axes).reshape(3, 2)
    unit = "V" if results[0].setup.scenario.with_motors else "N, N m"
    for k, (res, lab) in enumerate(zip(results, labels, strict=True)):
        s = res.signals()
        t = s["t"]
        style = ["-", "--", ":", "-."][k % 4]
        if k == 0:
            axes[0, 0].plot(t, s["y1_ref"], "k-", lw=3, alpha=0.3, label="y1* (reference)")
            axes[0, 1].plot(t, s["y2_ref"], "k-", lw=3, alpha=0.3, label="y2* (reference)")
        axes[0, 0].plot(t, s["y1"], style, label=f"y1, {lab}")
        axes[0, 1].plot(t, s["y2"], style, label=f"y2, {lab}")
        axes[1, 0].plot(t, s["e1"], style, label=f"{lab}: ISE={res.ISE_y1:.3e}")
        axes[1, 1].plot(t, s["e2"], style, label=f"{lab}: ISE={res.ISE_y2:.3e}")
        axes[2, 0].plot(t, s["E2"], style, label=f"E2, {lab}")
        axes[2, 1].plot(t, s["E1"], style, label=f"E1, {lab}")
    titles = [
        ["flat output y1 [kg m]", "flat output y2 [kg m^2]"],
        ["tracking error e1 = y1 - y1*", "tracking error e2 = y2 - y2*"],
        [f"input E2 (cart motor) [{unit}]", f"input E1 (joint motor) [{unit}]"],
    ]
    for i in range(3):
        for j in range(2):
            axes[i, j].set_title(titles[i][j], fontsize=10)
            axes[i, j].grid(alpha=0.3)
            axes[i, j].legend(fontsize=7)
    for ax in axes[-1]:
        ax.set_xlabel("t [s]")
    fig.tight_layout()
    return fig
