"""Figures of closed-loop runs: per channel, output with reference, tracking error, input."""

from __future__ import annotations

import numpy as np

__all__ = ["plot_channels"]


def plot_channels(results, labels, fig=None):
    """One column per channel (output and reference, error, total applied input), one line
    per run.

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
            axes[2, c].plot(t, s[f"{name}.input"], style, label=lab)
    for c, (name, ch) in enumerate(zip(names, results[0].scenario.channels, strict=True)):
        axes[0, c].set_title(f"output {name}", fontsize=10)
        axes[1, c].set_title(f"tracking error e = {name} - {name}*", fontsize=10)
        axes[2, c].set_title(f"applied input {pl.inputs[ch.input]}", fontsize=10)
        for i in range(3):
            axes[i, c].grid(alpha=0.3)
            axes[i, c].legend(fontsize=7)
        axes[-1, c].set_xlabel("t [s]")
    fig.tight_layout()
    return fig
