"""The paper's experiment (section III, Fig. 2, 4, 5, eq 34-35) from one call.

:func:`reproduce` runs both schemes on the default (or given) scenario, checks that the ISEs
are converged, runs the beta robustness sweep, and writes into ``out_dir``::

    summary.json        settings, nominal results, sweep rows (written last: marks completion)
    fig2_bode.png       sensitivity functions (n = 4, wn = 1, zeta = 1, eps = 0.1, 0.2, 0.5)
    fig4_tracking.png   outputs with references, tracking errors and voltages, both schemes
    fig5_robustness.png ISE against beta scale, both outputs, both schemes
    fig6_sampled.png    (with a sample time) ISE change against Ts for every discretisation
    sweep.csv           one row per sweep run
    report.md           the ISE table and the figures, readable on its own

Files are first written under a hidden temporary folder inside ``out_dir`` and moved into
place at the end, ``summary.json`` last, so an interrupted run leaves nothing that looks
complete.
"""

from __future__ import annotations

import json
import math
import os
import time

import numpy as np

from ..._json import json_safe
from ...simulation import build, grid_points, run_sweep
from ...simulation.engines import compile_notice
from ...simulation.plotting import plot_channels
from .._output import output_folder
from .fig5 import fig5_comparison, fig5_paragraph, plot_robustness
from .runs import SCHEME_LABELS, SCHEMES, crane_record, end_effector_error, simulate_crane
from .scenario import CraneScenario

__all__ = ["crane_sweep", "reproduce"]

OUTPUTS = (
    "fig2_bode.png",
    "fig4_tracking.png",
    "fig5_robustness.png",
    "fig6_sampled.png",
    "sweep.csv",
    "report.md",
    "summary.json",
)


def _savefig(fig, path):
    import matplotlib.pyplot as plt

    fig.savefig(path, dpi=110)
    plt.close(fig)


def crane_sweep(scenario: CraneScenario, points, **kw):
    """:func:`~dobadrc.simulation.run_sweep` on the crane, with its extra columns
    (``reached_target``, ``end_effector_error_m``)."""

    def extra(res):
        ee = end_effector_error(res, scenario)
        return {"reached_target": res.completed and ee < 0.01, "end_effector_error_m": ee}

    return run_sweep(
        scenario.to_scenario(),
        points,
        extra=extra,
        columns_extra=("reached_target", "end_effector_error_m"),
        **kw,
    )


def _convergence(scenario, schemes, nominal):
    """Relative ISE change when the tolerances are tightened 100x (reference integrator too)."""
    worst = 0.0
    details = {}
    for scheme in schemes:
        tight = simulate_crane(
            scenario,
            scheme,
            "fast",
            record=False,
            rtol=scenario.solver.rtol / 100,
            atol=scenario.solver.atol / 100,
        )
        d = {}
        if not (nominal[scheme].completed and tight.completed):
            # a run that stopped early has no converged ISE: no claim is made
            details[scheme] = {"ISE_y1": math.nan, "ISE_y2": math.nan}
            worst = math.nan
            continue
        for key in ("ISE_y1", "ISE_y2"):
            a, b = nominal[scheme].ISE(key[4:]), tight.ISE(key[4:])
            d[key] = abs(a - b) / abs(b) if b else float("nan")
            worst = max(worst, d[key])
        details[scheme] = d
    return worst, details


def reproduce(
    out_dir: str,
    scenario: CraneScenario | None = None,
    sweep: bool = True,
    sweep_points: int = 21,
    engine: str = "fast",
    progress: bool = True,
    log=print,
    controller_c: str | None = None,
    c_real: str = "double",
) -> dict:
    """Run the paper's experiment and write its figures and tables into ``out_dir``.

    Parameters
    ----------
    out_dir : str
        Output folder (created if needed).
    scenario : Scenario, optional
        Defaults to SPEC's.
    sweep : bool
        Run the beta robustness sweep (eq 35).
    sweep_points : int
        Number of beta scales in [0.5, 1.5] (SPEC: 21).
    engine : {"fast", "reference"}
    progress : bool
        Progress bar on stderr for the sweep.
    log : callable
        Receives one-line progress messages.
    controller_c : str, optional
        Sampled runs only: export every scheme's controllers as C into this folder, compile
        them and run the nominal loops with the compiled code next to the Python
        controllers on the reference engine (processor-in-the-loop; ``summary.json`` key
        ``processor_in_the_loop``).
    c_real : {"double", "float"}
        The C code's real type.

    Returns
    -------
    dict
        The content of ``summary.json``.
    """
    from ...analysis import fig2

    scenario = scenario or CraneScenario()
    if int(sweep_points) != sweep_points or sweep_points < 1:
        raise ValueError(f"sweep points must be an integer >= 1 (got {sweep_points!r})")
    t_start = time.perf_counter()
    for s in SCHEMES:  # every size and setting checked before the folder is touched
        build(scenario.to_scenario(s))
    if controller_c is not None and scenario.sample_time is None:
        raise ValueError("processor-in-the-loop (controller_c) needs a sample time")
    with output_folder(out_dir, OUTPUTS) as tmp:
        if notice := compile_notice(engine):
            log(notice)
        nominal = {s: simulate_crane(scenario, s, engine) for s in SCHEMES}
        worst, conv = _convergence(scenario, SCHEMES, nominal)
        if math.isfinite(worst):
            log(f"nominal runs done; ISE converged to {worst:.1e} relative (tolerances 100x "
                "tighter)")  # fmt: skip
        else:
            bad = [f"{s}: {nominal[s].status}" for s in SCHEMES if not nominal[s].completed]
            log("nominal runs done; not completed (" + "; ".join(bad or ["tight run"]) + ")")
        _savefig(fig2(), os.path.join(tmp, "fig2_bode.png"))
        _savefig(
            plot_channels([nominal[s] for s in SCHEMES], [SCHEME_LABELS[s] for s in SCHEMES]),
            os.path.join(tmp, "fig4_tracking.png"),
        )
        sampled = None
        if scenario.sample_time is not None:
            from .sampled_study import plot_sampled_study, sampled_study

            study = sampled_study(scenario)
            cont = study["continuous"]
            sampled = {
                "sample_time": scenario.sample_time,
                "discretization": scenario.discretization,
                "voltage_limit": scenario.voltage_limit,
                "rate_limit": scenario.rate_limit,
                "delay": scenario.delay,
                "observer_input": scenario.observer_input,
                "continuous": cont,
                "relative_ISE_change": {
                    s: {
                        k: (nominal[s].ISE(k[4:]) - cont[s][k]) / cont[s][k]
                        for k in ("ISE_y1", "ISE_y2")
                    }
                    for s in SCHEMES
                },
                "study": study,
            }
            _savefig(
                plot_sampled_study(study, scenario.sample_time),
                os.path.join(tmp, "fig6_sampled.png"),
            )
            log(
                f"sampled-data study done (Ts = {scenario.sample_time:g} s, "
                f"{scenario.discretization})"
            )
        if controller_c is not None:
            from ...codegen import compare_pil

            pil = {}
            for s in SCHEMES:
                log(f"processor-in-the-loop: {s} with compiled C controllers ({c_real}) and "
                    "with Python ones (reference engine)")  # fmt: skip
                pil[s] = compare_pil(scenario.to_scenario(s), controller_c, c_real)[0]
        rows = []
        if sweep:
            pts = grid_points(SCHEMES, np.linspace(0.5, 1.5, int(sweep_points)))
            rows = crane_sweep(
                scenario,
                pts,
                engine=engine,
                progress=progress,
                csv_path=os.path.join(tmp, "sweep.csv"),
            )
            _savefig(plot_robustness(rows), os.path.join(tmp, "fig5_robustness.png"))
        summary = {
            "scenario": scenario.to_dict(),
            "default_settings": scenario.to_dict() == CraneScenario().to_dict(),
            "nominal": {s: crane_record(nominal[s], scenario) for s in SCHEMES},
            "injection": scenario.disturbance,
            "fig5_comparison": fig5_comparison(rows),
            "convergence": {
                "max_relative_ISE_change": worst,
                "per_scheme": conv,
                "check": "tolerances tightened 100x",
            },
            "sweep": [
                {
                    k: row[k]
                    for k in (
                        "scheme",
                        "beta_scale",
                        "ISE_y1",
                        "ISE_y2",
                        "stable",
                        "reached_target",
                        "status",
                    )
                }
                for row in rows
            ],
            "elapsed_s": time.perf_counter() - t_start,
        }
        if sampled is not None:
            summary["sampled"] = sampled
        if controller_c is not None:
            summary["processor_in_the_loop"] = pil
        with open(os.path.join(tmp, "report.md"), "w") as fh:
            fh.write(_report(summary))
        with open(os.path.join(tmp, "summary.json"), "w") as fh:
            json.dump(json_safe(summary), fh, indent=2, allow_nan=False)
    return summary


def _report(summary) -> str:
    sc = summary["scenario"]
    nom = summary["nominal"]
    lines = [
        "# DOB+ADRC vs ROESO-ADRC on the flexible moving crane",
        "",
        "Reproduction of section III of the paper (Aguilar-Orduña, Sira-Ramírez et al., "
        "DOB+ADRC) with "
        + (
            "the default settings (SPEC section 2)"
            if summary.get("default_settings", True)
            else "settings changed from the defaults (SPEC section 2)"
        )
        + ": "
        f"y1 loop (n = 2) wn = {sc['y1']['wn']}, zeta = {sc['y1']['zeta']}, eps = "
        f"{sc['y1']['eps']}; y2 loop (n = 4) wn = {sc['y2']['wn']}, zeta = {sc['y2']['zeta']}, "
        f"eps = {sc['y2']['eps']}; eps on the {sc['eps_on']}; disturbance injection "
        f"`{sc['disturbance']}`; references from t0 = {sc['t0']} s to tf = {sc['tf']} s, "
        f"horizon T = {sc['T']} s, target end effector {sc['target']} m.",
        "",
        "## ISE (eq 34)",
        "",
        "| scheme | status | ISE_y1 | ISE_y2 | stable | end effector error at T [m] "
        "| peak E1 [V] | peak E2 [V] |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for s in SCHEMES:
        r = nom[s]
        status = r["status"] if r["status"] == "completed" else f"**{r['status']}** at t = " \
            f"{r['t_end']:.3g} s"  # fmt: skip
        lines.append(
            f"| {SCHEME_LABELS[s]} | {status} | {r['ISE_y1']:.6g} | {r['ISE_y2']:.6g} | "
            f"{r['stable']} | {r['end_effector_error_m']:.2e} | "
            f"{r.get('peak_input_y2', float('nan')):.4g} | "
            f"{r.get('peak_input_y1', float('nan')):.4g} |"
        )
    conv = summary["convergence"]["max_relative_ISE_change"]
    done = all(nom[s]["status"] == "completed" for s in SCHEMES)
    if done:
        ratio1 = nom["roeso_adrc"]["ISE_y1"] / nom["dob_adrc"]["ISE_y1"]
        ratio2 = nom["roeso_adrc"]["ISE_y2"] / nom["dob_adrc"]["ISE_y2"]
        verdict = f"DOB+ADRC lowers ISE_y1 by a factor {ratio1:.3g} and ISE_y2 by {ratio2:.3g}."
    else:
        verdict = ("No ISE ratio: a nominal run did not complete, so its ISE covers only part "
                   "of the horizon.")  # fmt: skip
    conv_text = (
        f"The ISEs are converged to {conv:.1e} relative (change when the integrator "
        "tolerances are tightened 100x)."
        if math.isfinite(conv)
        else "No convergence claim: a run (nominal or with 100x tighter tolerances) did not "
        "complete."
    )
    lines += [
        "",
        verdict,
        conv_text,
        "",
        "![Fig. 4](fig4_tracking.png)",
        "",
        "## Sensitivities (Fig. 2)",
        "",
        "![Fig. 2](fig2_bode.png)",
        "",
    ]
    sweep = summary["sweep"]
    if sweep:
        n_st = sum(r["stable"] for r in sweep)
        lines += [
            "## Robustness to the input gain (eq 35, Fig. 5)",
            "",
            f"{len(sweep)} runs, {n_st} stable. The controllers' beta (feedforward, observers, "
            "control laws, DO) is scaled by s; the plant is unchanged.",
            "",
            "| s | ROESO ISE_y1 | ROESO ISE_y2 | DOB ISE_y1 | DOB ISE_y2 |",
            "| --- | --- | --- | --- | --- |",
        ]
        by = {(r["scheme"], round(r["beta_scale"], 12)): r for r in sweep}
        for b in sorted({round(r["beta_scale"], 12) for r in sweep}):
            cells = []
            for s in SCHEMES:
                r = by.get((s, b))
                for key in ("ISE_y1", "ISE_y2"):
                    if r is None:
                        cells.append("-")
                    else:
                        tag = "" if r["stable"] else " (unstable)"
                        if r["status"] != "completed":
                            tag = f" (aborted: {r['status'].split(' (')[0]})"
                        cells.append(f"{r[key]:.4g}{tag}")
            lines.append(f"| {b:.3g} | " + " | ".join(cells) + " |")
        lines += ["", "![Fig. 5](fig5_robustness.png)", ""]
        lines += fig5_paragraph(summary)
    if "sampled" in summary:
        from .sampled_study import study_table

        smp = summary["sampled"]
        lines += [
            "## Sampled-data controllers",
            "",
            f"Controllers sampled at Ts = {smp['sample_time'] * 1e3:g} ms, discretisation "
            f"`{smp['discretization']}`, voltage limits {smp['voltage_limit']}, rate limits "
            f"{smp['rate_limit']}, delay {smp['delay']}, observers read the "
            f"{smp['observer_input']} input. The results above are for this sampled loop; "
            "the change of ISE against the continuous design:",
            "",
            "| scheme | ISE_y1 change | ISE_y2 change |",
            "| --- | --- | --- |",
        ]
        for s in SCHEMES:
            d = smp["relative_ISE_change"][s]
            lines.append(
                f"| {SCHEME_LABELS[s]} | {100 * d['ISE_y1']:+.3f} % | {100 * d['ISE_y2']:+.3f} % |"
            )
        lines += [
            "",
            "Every method, no limits (onset: linearised sampled loop at the operating point):",
            "",
            study_table(smp["study"]),
            "",
            "![Fig. 6](fig6_sampled.png)",
            "",
        ]
    if "processor_in_the_loop" in summary:
        pil = summary["processor_in_the_loop"]
        lines += [
            "## Processor-in-the-loop (compiled C controllers)",
            "",
            "Every controller exported with `dobadrc export-c`'s generator, compiled by the "
            "system C compiler and stepped by the reference engine in place of the Python "
            "controller; the same loop with the Python controllers beside it:",
            "",
            "| scheme | C code | ISE_y1 (C) | ISE_y1 (Python) | ISE_y2 (C) | ISE_y2 (Python) "
            "| max relative difference |",
            "| --- | --- | --- | --- | --- | --- | --- |",
        ]
        for s, r in pil.items():
            c, p = r["ISE_c"], r["ISE_python"]
            lines.append(
                f"| {SCHEME_LABELS[s]} | {r['real']} | {c['y1']:.6g} | {p['y1']:.6g} | "
                f"{c['y2']:.6g} | {p['y2']:.6g} | {r['max_relative_ISE_difference']:.1e} |"
            )
        lines.append("")
    lines.append(f"Elapsed: {summary['elapsed_s']:.1f} s.")
    return "\n".join(lines) + "\n"
