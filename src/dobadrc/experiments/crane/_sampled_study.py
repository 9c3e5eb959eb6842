"""What survives discretisation: sampled-data controllers on the crane (issue: sampled data).

For each discretisation method and scheme, the default scenario is run with the controllers
sampled at ``Ts`` (zero-order hold into the continuous plant) and compared with the
continuous design: relative ISE change at the chosen sample times, and the smallest sampled
``Ts`` of a log grid at which the run is no longer stable.
"""

from __future__ import annotations

import numpy as np

from ..._vocabulary import PAPER_SCHEMES
from ...design import DISCRETIZATIONS
from ...loop import build
from ...loop._stability import spectral_abscissa
from ...simulation import run_batch
from ._runs import simulate_crane
from ._scenario import CraneScenario

__all__ = ["STUDY_TS", "instability_onset", "plot_sampled_study", "sampled_study", "study_table"]

STUDY_TS = (0.5e-3, 1e-3, 2e-3, 5e-3)
SCHEMES = PAPER_SCHEMES


def instability_onset(
    scenario: CraneScenario,
    scheme: str,
    method: str,
    *,
    lo: float = 1e-4,
    hi: float = 0.1,
    points_per_decade: int = 60,
    rtol: float = 1e-4,
):
    """Smallest Ts where the crane's sampled loop, linearised at its operating point, is
    unstable (scan then bisection on the sampled loop's spectral abscissa); ``None`` if
    stable over ``[lo, hi]``."""

    def unstable(ts):
        sc = scenario.replace(sample_time=float(ts), discretization=method)
        return not spectral_abscissa(build(sc.to_scenario(scheme))) < 0.0

    grid = np.geomspace(lo, hi, int(points_per_decade * np.log10(hi / lo)) + 1)
    prev = None
    for ts in grid:
        if unstable(ts):
            if prev is None:
                return float(ts)
            a, b = prev, ts
            while b - a > rtol * a:
                mid = 0.5 * (a + b)
                a, b = (a, mid) if unstable(mid) else (mid, b)
            return float(b)
        prev = ts
    return None


def sampled_study(
    scenario: CraneScenario | None = None,
    sample_times=STUDY_TS,
    methods=DISCRETIZATIONS,
    *,
    schemes=SCHEMES,
) -> dict:
    """ISE change against the continuous design, and where each sampled loop goes unstable.

    Returns
    -------
    dict
        ``continuous``: {scheme: {ISE_y1, ISE_y2}}; ``rows``: one dict per (method, scheme,
        Ts) with ``ISE_y1``, ``ISE_y2``, ``dISE_y1``, ``dISE_y2`` (relative changes, NaN when
        unstable), ``stable``; ``first_unstable``: {method: {scheme: Ts [s] or None}}, the
        onset of instability of the linearised sampled loop (:func:`instability_onset`).
    """
    # discretisation alone: no limits, no delay (those are studied by the scenario's own run)
    sc = (scenario or CraneScenario()).replace(
        sample_time=None, voltage_limit=None, rate_limit=None, delay=False, observer_input="applied"
    )
    cont = {s: simulate_crane(sc, s, record=False) for s in schemes}
    rows = []
    first = {}
    for m in methods:
        first[m] = {}
        for s in schemes:
            first[m][s] = instability_onset(sc, s, m)
            for ts in sample_times:
                sm = sc.replace(sample_time=float(ts), discretization=m)
                r = run_batch([build(sm.to_scenario(s))])[0]
                row = {
                    "method": m,
                    "scheme": s,
                    "sample_time": float(ts),
                    "stable": r.stable,
                    "status": r.status,
                    "ISE_y1": r.ISE("y1"),
                    "ISE_y2": r.ISE("y2"),
                }
                for key in ("ISE_y1", "ISE_y2"):
                    ref = cont[s].ISE(key[4:])
                    row["d" + key] = (row[key] - ref) / ref if r.stable else float("nan")
                rows.append(row)
    return {
        "continuous": {
            s: {"ISE_y1": cont[s].ISE("y1"), "ISE_y2": cont[s].ISE("y2")} for s in schemes
        },
        "rows": rows,
        "first_unstable": first,
    }


def plot_sampled_study(study: dict, mark_ts: float | None = None):
    """Relative ISE change against Ts, one panel per (output, scheme); marks a chosen Ts."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(12, 8), sharex=True)
    styles = {"zoh": "o-", "tustin": "s-", "euler": "^-", "direct": "d-"}
    for j, s in enumerate(SCHEMES):
        for i, key in enumerate(("dISE_y1", "dISE_y2")):
            ax = axes[i, j]
            for m in styles:
                r = [row for row in study["rows"] if row["method"] == m and row["scheme"] == s]
                if not r:
                    continue
                ts = np.array([row["sample_time"] for row in r]) * 1e3
                v = np.array([abs(row[key]) for row in r], dtype=float)
                ax.loglog(ts, np.where(np.isfinite(v), v, np.nan), styles[m], label=m)
                fu = study["first_unstable"].get(m, {}).get(s)
                if fu is not None:
                    ax.axvline(fu * 1e3, color=ax.lines[-1].get_color(), ls=":", lw=1)
            if mark_ts:
                ax.axvline(mark_ts * 1e3, color="k", lw=1.5, alpha=0.5)
            ax.set_title(f"{s}: |relative change of {key[1:]}| vs continuous", fontsize=10)
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("sample time Ts [ms] (dotted: onset of instability)")
    fig.tight_layout()
    return fig


def study_table(study: dict) -> str:
    """Markdown table of the study (ISE changes in %, instability onset in ms), one column
    per sample time it ran."""
    times = sorted({row["sample_time"] for row in study["rows"]})
    lines = [
        "| method | scheme | "
        + " | ".join(f"dISE_y1, dISE_y2 at {ts * 1e3:g} ms" for ts in times)
        + " | unstable from |",
        "| --- | --- | " + " | ".join("---" for _ in times) + " | --- |",
    ]
    for m in study["first_unstable"]:
        for s in study["first_unstable"][m]:
            cells = []
            for ts in times:
                r = [
                    row
                    for row in study["rows"]
                    if row["method"] == m
                    and row["scheme"] == s
                    and np.isclose(row["sample_time"], ts)
                ]
                if not r:
                    cells.append("-")
                elif not r[0]["stable"]:
                    cells.append("unstable")
                else:
                    cells.append(f"{100 * r[0]['dISE_y1']:+.2f} %, {100 * r[0]['dISE_y2']:+.2f} %")
            fu = study["first_unstable"][m][s]
            lines.append(
                f"| {m} | {s} | "
                + " | ".join(cells)
                + " | "
                + (f"{fu * 1e3:.2f} ms" if fu else "> 50 ms")
                + " |"
            )
    return "\n".join(lines)
