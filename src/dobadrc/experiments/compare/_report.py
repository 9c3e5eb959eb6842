"""Writing the comparison study: ``compare.csv``, ``report.md``, ``summary.json`` and the
figures (tracking and effort per plant, ISE bar chart), all into one output folder at once."""

from __future__ import annotations

import json
import math
import os
import re

import numpy as np

from ... import _csv as _csvfmt
from ..._json import json_safe
from ..._outdir import output_folder
from ._study import COLUMNS, CompareSettings, compare, variants

__all__ = ["run_compare", "LABELS"]

LABELS = {
    "roeso_adrc": "ROESO-ADRC",
    "dob_adrc": "DOB+ADRC",
    "leso_adrc": "LESO-ADRC",
    "pid": "PID",
    "gpi_adrc": "GPI-ADRC",
}
COLORS = {"roeso_adrc": "tab:blue", "dob_adrc": "tab:red", "leso_adrc": "tab:green",
          "pid": "tab:purple", "gpi_adrc": "tab:orange"}  # fmt: skip


def _csv(rows) -> str:
    return _csvfmt.table(COLUMNS, [[r.get(c, "") for c in COLUMNS] for r in rows])


def _cell(r) -> str:
    if r["status"] != "completed":
        return f"aborted: {r['status'].split(' (')[0]}"
    text = f"{r['ISE']:.4g}"
    return text if r["stable"] else text + " (unstable)"


def _interval(r) -> str:
    lo, hi = r["beta_min_stable"], r["beta_max_stable"]
    if not math.isfinite(lo):
        return "unstable at 1"
    return f"[{lo:.3g}, {hi:.3g}]"


def _plant_table(rows, plant, labels) -> list[str]:
    sub = [r for r in rows if r["plant"] == plant]
    head = ["scheme", "channel"] + [f"ISE {v}" for v in labels]
    head += ["RMS input", "peak input", "beta interval"]
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    keys = dict.fromkeys((r["scheme"], r["channel"]) for r in sub)
    for scheme, ch in keys:
        by_v = {r["variant"]: r for r in sub if r["scheme"] == scheme and r["channel"] == ch}
        cont = by_v["continuous"]
        cells = [LABELS[scheme], ch] + [_cell(by_v[v]) for v in labels]
        cells += [f"{cont['rms_input']:.4g}", f"{cont['peak_input']:.4g}", _interval(cont)]
        out.append("| " + " | ".join(cells) + " |")
    return out


def _findings(rows, plant, labels) -> list[str]:
    """Best scheme per channel and variant, from completed and stable runs only."""
    out = []
    sub = [r for r in rows if r["plant"] == plant]
    for ch in dict.fromkeys(r["channel"] for r in sub):
        for v in (labels[0], labels[-1]):
            ok = [r for r in sub if r["channel"] == ch and r["variant"] == v
                  and r["status"] == "completed" and r["stable"]]  # fmt: skip
            if len(ok) < 2:
                out.append(f"- {ch}, {v}: fewer than two stable runs; no ranking")
                continue
            ok.sort(key=lambda r: r["ISE"])
            best, nxt = ok[0], ok[1]
            out.append(
                f"- {ch}, {v}: lowest ISE {LABELS[best['scheme']]} ({best['ISE']:.3g}); "
                f"next {LABELS[nxt['scheme']]} ({nxt['ISE']:.3g}, {nxt['ISE'] / best['ISE']:.3g}x)"
            )
    return out


def _report(result) -> str:
    s = result.settings
    labels = [v.label for v in variants(s)]
    lines = [
        "# Comparison of ROESO-ADRC, DOB+ADRC, LESO-ADRC and PID",
        "",
        "Produced by `dobadrc compare`; every number is in `compare.csv`.",
        "",
        "## Settings",
        f"- plants: {', '.join(s.plants)}; schemes: {', '.join(LABELS[x] for x in s.schemes)}",
        f"- sampled variants: {s.discretization}, Ts = "
        + ", ".join(f"{t * 1e3:g} ms" for t in s.sample_times),
        f"- limited variants clip each channel's total input at |u_hold| + {s.limit_fraction:g} "
        "(peak - |u_hold|), from the final and the peak input of the continuous, unlimited "
        "DOB+ADRC run: the holding input stays available, part of the transient headroom "
        "goes (the `limit` column gives each value)",
        f"- beta interval: contiguous stable beta scales around 1 on a grid of "
        f"{len(s.beta_scales)} points in [{min(s.beta_scales):.3g}, {max(s.beta_scales):.3g}] "
        "(continuous loop; eq 35 scaling of every gain); an end of the grid means at least that",
        f"- engine: {s.engine}",
        "",
        "## Matching rule",
        "All schemes come from the same paper tuning (wn, zeta, eps) of each case: the "
        "controller poles are q(s; wn) and the observer bandwidth is wn/eps for all of them "
        "(LESO-ADRC's full-order observer has one pole more at that bandwidth; PID, n <= 2, "
        "places the poles of ROESO-ADRC's closed loop and has back-calculation anti-windup). "
        "Equal tracking and observer bandwidths give equal speed and comparable noise "
        "sensitivity, so the differences come from the structure of each scheme.",
        "",
        "A run marked *(unstable)* completed but its loop is not asymptotically stable at the "
        "operating point; *aborted* runs did not reach the end. Neither enters a ranking.",
    ]
    for plant in s.plants:
        lines += ["", f"## {plant}", ""]
        lines += _plant_table(result.rows, plant, labels)
        lines += ["", "Findings (completed, stable runs only):"]
        lines += _findings(result.rows, plant, labels)
        lines += ["", f"![tracking and effort](tracking_{plant}.png)"]
    if result.skipped:
        lines += ["", "## Not run", ""]
        lines += [f"- {LABELS[sch]} on {p}: {why}" for p, sch, why in result.skipped]
    lines += ["", "![ISE by scheme](ise_bars.png)", ""]
    return "\n".join(lines)


def _tracking_figure(result, plant):
    import matplotlib.pyplot as plt

    traces = {k[1]: v for k, v in result.traces.items() if k[0] == plant}
    inputs = {r["channel"]: r["input"] for r in result.rows if r["plant"] == plant}
    chans = list(inputs)
    fig, axes = plt.subplots(2, len(chans), figsize=(6 * len(chans), 6), squeeze=False,
                             sharex=True)  # fmt: skip
    for j, ch in enumerate(chans):
        for scheme, sig in traces.items():
            kw = dict(color=COLORS[scheme], label=LABELS[scheme], lw=1.2)
            axes[0, j].plot(sig["t"], sig[f"{ch}.e"], **kw)
            axes[1, j].plot(sig["t"], sig[f"{ch}.input"], **kw)
        axes[0, j].set_title(f"{plant}: {ch}, continuous")
        axes[0, j].set_ylabel(f"tracking error e ({ch})")
        axes[1, j].set_ylabel(f"applied input {inputs[ch]} (drives {ch})")
        axes[1, j].set_xlabel("t [s]")
        for ax in axes[:, j]:
            ax.grid(alpha=0.3)
        axes[0, j].legend(fontsize=9)
    fig.tight_layout()
    return fig


def _ise_figure(result):
    import matplotlib.pyplot as plt

    s = result.settings
    labels = [v.label for v in variants(s)]
    shown = (labels[0], labels[-1])
    groups = list(dict.fromkeys((r["plant"], r["channel"]) for r in result.rows))
    fig, axes = plt.subplots(1, 2, figsize=(max(8, 1.6 * len(groups) * 2), 4.5), sharey=True)
    width = 0.8 / max(len(s.schemes), 1)
    for ax, v in zip(axes, shown, strict=True):
        for k, scheme in enumerate(s.schemes):
            vals = []
            for p, ch in groups:
                r = [x for x in result.rows if (x["plant"], x["channel"], x["scheme"],
                                                x["variant"]) == (p, ch, scheme, v)]  # fmt: skip
                ok = r and r[0]["status"] == "completed" and r[0]["stable"]
                vals.append(r[0]["ISE"] if ok else np.nan)
            x = np.arange(len(groups)) + (k - (len(s.schemes) - 1) / 2) * width
            ax.bar(x, vals, width, color=COLORS[scheme], label=LABELS[scheme])
        ax.set_yscale("log")
        ax.set_xticks(np.arange(len(groups)))
        ax.set_xticklabels([f"{p}\n{ch}" for p, ch in groups], fontsize=9)
        ax.set_title(f"ISE, {v} (missing bar: unstable, aborted or not run)")
        ax.grid(axis="y", alpha=0.3)
    axes[0].set_ylabel("ISE")
    axes[0].legend(fontsize=9)
    fig.tight_layout()
    return fig


def _figure_name(plant: str) -> str:
    """``tracking_<plant>.png``, the name made safe for a file (a config names its loop)."""
    return "tracking_" + re.sub(r"[^A-Za-z0-9_.-]", "_", plant) + ".png"


def run_compare(out_dir: str, settings: CompareSettings | None = None, log=print):
    """Run :func:`~dobadrc.experiments.compare.compare` and write its folder.

    Files: ``compare.csv`` (one row per plant, scheme, variant and channel: columns
    ``COLUMNS``), ``report.md``, ``summary.json`` (settings and skipped runs),
    ``tracking_<plant>.png``, ``ise_bars.png``.
    """
    import matplotlib.pyplot as plt

    settings = settings or CompareSettings()
    names = ["compare.csv", "report.md", "summary.json", "ise_bars.png"]
    names += [_figure_name(p) for p in settings.plants]
    with output_folder(out_dir, names) as tmp:  # locked and its targets checked first
        result = compare(settings, log)
        with open(os.path.join(tmp, "compare.csv"), "w") as fh:
            fh.write(_csv(result.rows))
        with open(os.path.join(tmp, "report.md"), "w") as fh:
            fh.write(_report(result))
        cases = {c.name: c.description for c in settings.cases}
        summary = {
            "settings": {
                k: list(v) if isinstance(v, tuple) else v
                for k, v in settings.__dict__.items()
                if k != "cases"
            },  # fmt: skip
            "config_cases": cases,
            "variants": [v.__dict__ for v in variants(settings)],
            "skipped": [{"plant": p, "scheme": s, "reason": w} for p, s, w in result.skipped],
            "rows": len(result.rows),
        }
        with open(os.path.join(tmp, "summary.json"), "w") as fh:
            json.dump(json_safe(summary), fh, indent=2, allow_nan=False)
        for plant in settings.plants:
            fig = _tracking_figure(result, plant)
            fig.savefig(os.path.join(tmp, _figure_name(plant)), dpi=100)
            plt.close(fig)
        fig = _ise_figure(result)
        fig.savefig(os.path.join(tmp, "ise_bars.png"), dpi=100)
        plt.close(fig)
    return result
