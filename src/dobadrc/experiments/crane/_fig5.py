"""Fig. 5 of the paper: the beta robustness sweep's figure, and the paper's statements on it
checked against our sweep (computed from the rows, never written by hand)."""

from __future__ import annotations

import numpy as np

from ._runs import SCHEME_LABELS, SCHEMES

__all__ = ["fig5_comparison", "fig5_paragraph", "plot_robustness"]


def plot_robustness(rows, title="Fig. 5: ISE against the controllers' beta scale"):
    """ISE_y1 and ISE_y2 against beta scale for each scheme; unstable runs marked x."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    for scheme, color in zip(SCHEMES, ("tab:blue", "tab:red"), strict=True):
        r = [row for row in rows if row["scheme"] == scheme]
        if not r:
            continue
        b = np.array([row["beta_scale"] for row in r])
        ok = np.array([row["stable"] for row in r])
        for ax, key in zip(axes, ("ISE_y1", "ISE_y2"), strict=True):
            v = np.array([row[key] for row in r], dtype=float)
            ax.semilogy(b[ok], v[ok], "o-", color=color, ms=4, label=SCHEME_LABELS[scheme])
            if np.any(~ok):
                ax.semilogy(
                    b[~ok],
                    np.where(np.isfinite(v[~ok]) & (v[~ok] > 0), v[~ok], 1.0),
                    "x",
                    color=color,
                    ms=9,
                    label=f"{SCHEME_LABELS[scheme]}: unstable",
                )
    for ax, key in zip(axes, ("ISE_y1", "ISE_y2"), strict=True):
        ax.axvline(1.0, color="k", lw=0.8, alpha=0.5)
        ax.set_xlabel("beta scale s (controller beta = s * nominal)")
        ax.set_ylabel(key)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def fig5_comparison(rows) -> dict:
    """The paper's statements on Fig. 5, checked on the sweep rows (computed, not written).

    Per scheme: the beta scale where ISE_y1 is smallest (interior or at an edge), whether
    ISE_y2 grows monotonically with beta, and the order of magnitude of ISE_y1 at s = 1.
    A scheme is checked only when every one of its runs completed (an aborted run's ISE
    covers part of the horizon and would fake a trend).
    """
    out = {}
    for scheme in SCHEMES:
        r = sorted((x for x in rows if x["scheme"] == scheme), key=lambda x: x["beta_scale"])
        if len(r) < 3 or any(x["status"] != "completed" for x in r):
            continue
        b = np.array([x["beta_scale"] for x in r])
        i1 = np.array([x["ISE_y1"] for x in r], dtype=float)
        i2 = np.array([x["ISE_y2"] for x in r], dtype=float)
        k = int(np.nanargmin(i1))
        nom = int(np.argmin(np.abs(b - 1.0)))
        out[scheme] = {
            "ISE_y1_argmin_beta_scale": float(b[k]),
            "ISE_y1_min_is_interior": 0 < k < b.size - 1,
            "ISE_y2_increasing_with_beta": bool(np.all(np.diff(i2) > 0)),
            "ISE_y1_at_nominal": float(i1[nom]),
            "ISE_y1_order_of_magnitude": int(np.floor(np.log10(i1[nom]))),
        }
    return out


def fig5_paragraph(summary) -> list:
    """Markdown lines of the report's "Fig. 5, side by side with the paper" section."""
    cmp_ = summary.get("fig5_comparison") or {}
    if not cmp_:
        return []
    inj = summary["injection"]
    lines = [
        "### Fig. 5, side by side with the paper",
        "",
        f"Disturbances injected as `{inj}` "
        + ("(generalised forces F, tau: SPEC's default)." if inj == "force" else "(variant)."),
        "The paper says ISE_y1 is smallest at the nominal beta and grows for larger and smaller "
        "beta, ISE_y2 falls as beta falls, and its ISE_y1 axis is in units of 1e-3. This sweep:",
        "",
        "| statement | " + " | ".join(SCHEME_LABELS[s] for s in cmp_) + " |",
        "| --- | " + " | ".join("---" for _ in cmp_) + " |",
    ]

    def yes(v):
        return "yes" if v else "**no**"

    def where(c):
        return f"{yes(c['ISE_y1_min_is_interior'])} (s = {c['ISE_y1_argmin_beta_scale']:.3g})"

    def magnitude(c):
        return f"{c['ISE_y1_at_nominal']:.3g} ({yes(c['ISE_y1_order_of_magnitude'] == -3)})"

    rows = [
        ("ISE_y1 minimal at an interior beta (where)", where),
        ("ISE_y2 increases with beta", lambda c: yes(c["ISE_y2_increasing_with_beta"])),
        ("ISE_y1 at s = 1 (order 1e-3?)", magnitude),
    ]
    for label, fn in rows:
        lines.append(f"| {label} | " + " | ".join(fn(c) for c in cmp_.values()) + " |")
    return lines + [""]
