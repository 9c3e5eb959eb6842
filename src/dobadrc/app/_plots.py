"""The page's Bokeh figures: per channel a Bode plot and four response panels (output and
reference, error, input, the observers' estimates), updated in place through their data
sources."""

from __future__ import annotations

import numpy as np

from ._model import OMEGA, Evaluation

__all__ = ["COLORS", "Plots"]

COLORS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b")


class Plots:
    """The Bokeh figures (one Bode plot and four response panels per channel), updated in
    place through their data sources."""

    def __init__(self, channels):
        from bokeh.layouts import gridplot
        from bokeh.models import ColumnDataSource
        from bokeh.plotting import figure

        self.src, rows, self.legends = {}, [], {}
        self.names = [ch.get("name", f"ch{k}") for k, ch in enumerate(channels)]
        x_range = None
        for name in self.names:
            bode = figure(title=f"{name}: sensitivities (nominal chain)", x_axis_type="log",
                          height=230, width=400, x_axis_label="omega [rad/s]",
                          y_axis_label="magnitude [dB]", name=f"bode-{name}")  # fmt: skip
            src = ColumnDataSource({"w": OMEGA, "a": OMEGA * 0, "b": OMEGA * 0, "c": OMEGA * 0})
            for key, label, color in (("a", "e/xi", COLORS[0]), ("b", "z/xi", COLORS[1]),
                                      ("c", "residual", COLORS[2])):  # fmt: skip
                bode.line("w", key, source=src, color=color, legend_label=label)
            bode.add_layout(bode.legend[0], "right")  # beside the curves, not over them
            self.src[f"bode-{name}"] = src
            panels = [bode]
            for key, ylabel, axis, lines in (
                ("y", "output", "y, r [output units]", (("y", "y"), ("r", "reference"))),
                ("e", "error e", "e = y - r [output units]", (("e", "e"),)),
                ("u", "input", "u [input units]",
                 (("command", "command"), ("input", "applied + disturbances"))),
                ("z", "estimates", "estimate [its units]",
                 (("z1", "estimate 1"), ("z2", "estimate 2"))),
            ):  # fmt: skip
                f = figure(height=230, width=400, title=f"{name}: {ylabel}",
                           x_axis_label="t [s]", y_axis_label=axis,
                           name=f"{key}-{name}")  # fmt: skip
                if x_range is None:
                    x_range = f.x_range
                f.x_range = x_range
                src = ColumnDataSource({"t": [], **{c: [] for c, _ in lines}})
                for (col, label), color in zip(lines, COLORS, strict=False):
                    f.line("t", col, source=src, color=color, legend_label=label)
                f.add_layout(f.legend[0], "right")
                if key == "z":
                    self.legends[name] = f.legend[0]
                self.src[f"{key}-{name}"] = src
                panels.append(f)
            rows += [panels[:3], [*panels[3:], None]]
        self.layout = gridplot(rows, toolbar_location="right")

    def update(self, ev: Evaluation):
        """Draw evaluation ``ev``: its signals in the response panels, its Bode data."""
        s = ev.signals
        t = s["t"]
        for name in self.names:
            est = [k for k in s if k.startswith(f"{name}.") and k.split(".", 1)[1] not in
                   ("y", "r", "e", "u", "ff", "command", "input")]  # fmt: skip
            z1 = s[est[0]] if est else t * 0
            z2 = s[est[1]] if len(est) > 1 else t * np.nan
            for item, label in zip(self.legends[name].items, est, strict=False):
                item.label = {"value": label.split(".", 1)[1]}
            self.src[f"y-{name}"].data = {"t": t, "y": s[f"{name}.y"], "r": s[f"{name}.r"]}
            self.src[f"e-{name}"].data = {"t": t, "e": s[f"{name}.e"]}
            self.src[f"u-{name}"].data = {"t": t, "command": s[f"{name}.command"],
                                          "input": s[f"{name}.input"]}  # fmt: skip
            self.src[f"z-{name}"].data = {"t": t, "z1": z1, "z2": z2}
            a = ev.analysis.get(name)
            if a is not None:
                b = a.bode
                nan = OMEGA * np.nan
                self.src[f"bode-{name}"].data = {
                    "w": OMEGA, "a": b["e/xi"], "b": b.get("z/xi (estimate)", nan),
                    "c": b.get("residual", nan)}  # fmt: skip
