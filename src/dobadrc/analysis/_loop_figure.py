"""The loop, drawn: Bode (magnitude and phase) with the crossovers and margins marked, and
Nyquist with the critical point, one row per channel.

::

    |L| [dB]  --+-- 0 dB line, gain crossover(s) marked, the gain margins' frequencies
    phase     --+-- -180 deg line, the phase margin drawn at its crossover
    Nyquist   --+-- L(jw) for w > 0 (and its mirror), the point -1, the unit circle

``L`` is a :class:`~dobadrc.analysis.LoopGain` broken at the plant input (closed-loop
``1 + L``); the numbers in each title are its :class:`~dobadrc.analysis.LoopMargins`.
"""

from __future__ import annotations

import numpy as np

__all__ = ["loop_figure"]


def _num(v, unit=""):
    """A margin for a title: 4 significant digits, ``none`` where it does not exist."""
    return "none" if v is None else f"{v:.4g}{unit}"


def _grid(loop, margins):
    marks = [w for w in (*margins.gain_crossovers_rad_s, *margins.phase_crossovers_rad_s) if w]
    lo = min([*marks, 1.0]) / 100.0
    hi = max([*marks, 1.0]) * 100.0
    if loop.Ts is not None:
        hi = min(hi, np.pi / loop.Ts)
    return np.geomspace(lo, hi, 2000)


def loop_figure(loops: dict, *, title: str = ""):
    """A figure of each channel's loop: ``loops`` maps a channel name to
    ``(LoopGain, LoopMargins)``; returns the matplotlib figure.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import control
    >>> from dobadrc.analysis import LoopGain, loop_margins
    >>> L = LoopGain.from_control(control.tf([4.0], [1.0, 2.0, 0.0]))
    >>> fig = loop_figure({"y": (L, loop_margins(L))})
    >>> len(fig.axes)
    3
    """
    import matplotlib.pyplot as plt

    n = len(loops)
    fig, axes = plt.subplots(n, 3, figsize=(14, 3.6 * n), squeeze=False,
                             gridspec_kw={"width_ratios": [1.4, 1.4, 1.0]})  # fmt: skip
    for row, (name, (L, m)) in zip(axes, loops.items(), strict=True):
        w = _grid(L, m)
        g = np.asarray(L(w))
        mag = 20 * np.log10(np.abs(g))
        phase = np.degrees(np.unwrap(np.angle(g)))
        ax_m, ax_p, ax_n = row
        ax_m.semilogx(w, mag, color="C0")
        ax_m.axhline(0.0, color="0.5", lw=0.8)
        for wc in m.gain_crossovers_rad_s:
            ax_m.axvline(wc, color="C2", lw=0.8, ls="--")
        for k, wk in ((m.gain_margin_lower, m.gain_margin_lower_rad_s),
                      (m.gain_margin_upper, m.gain_margin_upper_rad_s)):  # fmt: skip
            if k is not None and wk:
                gm = -20 * np.log10(k)
                ax_m.annotate("", xy=(wk, 0.0), xytext=(wk, gm),
                              arrowprops={"arrowstyle": "<->", "color": "C3"})  # fmt: skip
        ax_m.set_ylabel("|L| [dB]")
        ax_m.set_xlabel("w [rad/s]")
        ax_p.semilogx(w, phase, color="C0")
        if m.crossover_rad_s and m.phase_margin_deg is not None:
            # the -180 deg (mod 360) line the margin is measured from, at its crossover
            wc = m.crossover_rad_s
            at = float(np.interp(np.log(wc), np.log(w), phase))
            line = at - m.phase_margin_deg
            ax_p.axhline(line, color="0.5", lw=0.8)
            ax_p.plot([wc, wc], [at, line], alpha=0.0)  # the arrow inside the axes' limits
            ax_p.annotate("", xy=(wc, at), xytext=(wc, line),
                          arrowprops={"arrowstyle": "<->", "color": "C2"})  # fmt: skip
        else:  # the -180 deg line nearest the curve (the phase is unwrapped)
            ax_p.axhline(-180.0 + 360.0 * np.round((np.median(phase) + 180.0) / 360.0),
                         color="0.5", lw=0.8)  # fmt: skip
        ax_p.set_ylabel("phase L [deg]")
        ax_p.set_xlabel("w [rad/s]")
        ok = np.isfinite(g)
        ax_n.plot(g.real[ok], g.imag[ok], color="C0", label="L(jw), w > 0")
        ax_n.plot(g.real[ok], -g.imag[ok], color="C0", ls=":", lw=0.8)
        t = np.linspace(0, 2 * np.pi, 200)
        ax_n.plot(np.cos(t), np.sin(t), color="0.7", lw=0.8)
        ax_n.plot([-1.0], [0.0], "r+", ms=12, mew=2, label="-1")
        r = 3.0
        ax_n.set_xlim(-r, r)
        ax_n.set_ylim(-r, r)
        ax_n.set_aspect("equal")
        ax_n.set_xlabel("Re L")
        ax_n.set_ylabel("Im L")
        ax_n.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8)

        ax_m.set_title(f"{name}: gain margins {_num(m.gain_margin_lower)} .. "
                       f"{_num(m.gain_margin_upper)}; disk margin {m.disk_margin:.4g}",
                       fontsize=9)  # fmt: skip
        ax_p.set_title(f"phase margin {_num(m.phase_margin_deg, ' deg')} at "
                       f"{_num(m.crossover_rad_s, ' rad/s')}; delay margin "
                       f"{_num(m.delay_margin_s, ' s')}", fontsize=9)  # fmt: skip
        ax_n.set_title("Nyquist (zoom |L| <= 3)", fontsize=9)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig
