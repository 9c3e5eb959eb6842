"""Figures of closed-loop runs: per channel, output with reference, tracking error, input."""

from __future__ import annotations

import numpy as np

__all__ = ["plot_channels"]


def plot_channels(results, labels, fig=None):
    """One column per channel (output and reference, error, controller command), one line
    per run; the applied input is drawn beside the command where a disturbance enters that
    input, and the command's limits as red dashed lines where the channel has them.

    Parameters
    ----------
    results : list of SimulationResult
        Recorded runs of scenarios with the same channels.
    labels : list of str
        Legend labels.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    names = results[0].channel_names
    pl = results[0].scenario.plant
    nch = len(names)
    if fig is None:
        fig, axes = plt.subplots(3, nch, figsize=(6 * nch, 9), sharex=True, squeeze=False)
    else:
        axes = np.array(fig.axes).reshape(3, nch)
    for k, (res, lab) in enumerate(zip(results, labels, strict=True)):
        s = res.signals()
        t = s["t"]
        style = ["-", "--", ":", "-."][k % 4]
        for c, name in enumerate(names):
            if k == 0:
                axes[0, c].plot(t, s[f"{name}.r"], "k-", lw=3, alpha=0.3, label=f"{name}* (ref)")
            axes[0, c].plot(t, s[f"{name}.y"], style, label=f"{name}, {lab}")
            axes[1, c].plot(t, s[f"{name}.e"], style, label=f"{lab}: ISE={res.ISE(c):.3e}")
            line = axes[2, c].plot(t, s[f"{name}.command"], style, label=f"{lab}: command")
            if not np.array_equal(s[f"{name}.input"], s[f"{name}.command"]):
                # a disturbance enters this input: the applied input differs from the command
                axes[2, c].plot(t, s[f"{name}.input"], style, lw=0.8, alpha=0.6,
                                color=line[0].get_color(), label=f"{lab}: applied")  # fmt: skip
    for c, (name, ch) in enumerate(zip(names, results[0].scenario.channels, strict=True)):
        axes[0, c].set_title(f"output {name}", fontsize=10)
        axes[1, c].set_title(f"tracking error e = {name} - {name}*", fontsize=10)
        axes[2, c].set_title(f"controller command to {pl.inputs[ch.input]}", fontsize=10)
        lo, hi = ch.limits
        for k, bound in enumerate(b for b in (lo, hi) if np.isfinite(b)):
            axes[2, c].axhline(bound, color="r", lw=1, ls="--", label=None if k else "limit")
        for i in range(3):
            axes[i, c].grid(alpha=0.3)
            axes[i, c].legend(fontsize=7)
        axes[-1, c].set_xlabel("t [s]")
    fig.tight_layout()
    return fig
