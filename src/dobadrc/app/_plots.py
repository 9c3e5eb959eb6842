"""The page's Bokeh figures: per channel the nominal chain's sensitivities, four response
panels (output and reference, error, input, the observers' estimates) and the Bode plot of the
loop the margins are of, updated in place through their data sources."""

from __future__ import annotations

import numpy as np

from ._model import OMEGA, Evaluation

__all__ = ["COLORS", "STALE_FILL", "Plots"]

COLORS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b")
#: the background of plots that show the last accepted values (the current ones refused)
STALE_FILL = "#e4e4e4"


class Plots:
    """The Bokeh figures (per channel: sensitivities, four response panels, the loop's Bode
    plot), updated in place through their data sources."""

    def __init__(self, channels):
        from bokeh.layouts import gridplot
        from bokeh.models import ColumnDataSource
        from bokeh.plotting import figure

        self.src, rows, self.legends = {}, [], {}
        self.loop_titles, self.phase_ranges = {}, {}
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
            panels.append(self._loop_figure(name))
            rows += [panels[:3], panels[3:]]
        self.figures = [f for row in rows for f in row]
        self.layout = gridplot(rows, toolbar_location="right")

    def stale(self, flag: bool):
        """Grey every plot's background while the page's values are refused (the plots then
        show the last accepted ones), white again when an evaluation is drawn."""
        for f in self.figures:
            f.background_fill_color = STALE_FILL if flag else "#ffffff"

    def _loop_figure(self, name):
        """The Bode plot of the loop the margins are of: magnitude [dB] on the left axis,
        phase [deg] on the right one (drawn when the margins come)."""
        from bokeh.models import ColumnDataSource, LinearAxis, Range1d
        from bokeh.plotting import figure

        f = figure(title=f"{name}: loop L(jw) (computing ...)", x_axis_type="log", height=230,
                   width=400, x_axis_label="omega [rad/s]", y_axis_label="|L| [dB]",
                   name=f"loop-{name}")  # fmt: skip
        f.extra_y_ranges = {"phase": Range1d(-360.0, 0.0)}
        f.add_layout(LinearAxis(y_range_name="phase", axis_label="phase [deg]"), "right")
        src = ColumnDataSource({"w": OMEGA, "mag": OMEGA * np.nan, "phase": OMEGA * np.nan})
        f.line("w", "mag", source=src, color=COLORS[0], legend_label="|L|")
        f.line("w", "phase", source=src, color=COLORS[1], legend_label="phase",
               y_range_name="phase")  # fmt: skip
        f.add_layout(f.legend[0], "right")
        self.src[f"loop-{name}"] = src
        self.loop_titles[name] = f.title
        self.phase_ranges[name] = f.extra_y_ranges["phase"]
        return f

    def update_loop(self, ev: Evaluation):
        """Draw the loop Bode data of ``ev``'s margins (NaN, and the title saying so, until
        they are computed: never the previous evaluation's curves)."""
        for name in self.names:
            a = ev.analysis.get(name)
            loop = a.loop if a is not None else None
            nan = OMEGA * np.nan
            if loop is None:
                self.src[f"loop-{name}"].data = {"w": OMEGA, "mag": nan, "phase": nan}
                self.loop_titles[name].text = f"{name}: loop L(jw) (computing ...)"
                continue
            on = (a.margins or {}).get("on", "")
            self.src[f"loop-{name}"].data = {"w": OMEGA, "mag": loop["mag_db"],
                                             "phase": loop["phase_deg"]}  # fmt: skip
            self.loop_titles[name].text = f"{name}: loop L(jw) on the {on.split(' (')[0]}"
            ph = loop["phase_deg"][np.isfinite(loop["phase_deg"])]
            if ph.size:
                self.phase_ranges[name].start = 90.0 * np.floor(ph.min() / 90.0)
                self.phase_ranges[name].end = 90.0 * np.ceil(ph.max() / 90.0)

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
        self.update_loop(ev)
