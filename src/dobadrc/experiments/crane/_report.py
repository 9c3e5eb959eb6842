"""``report.md`` of :func:`dobadrc.experiments.crane._reproduce`: the ISE table, the
convergence check, the robustness sweep, the sampled-data study and processor-in-the-loop,
written from the content of ``summary.json`` (so the report says what was run)."""

from __future__ import annotations

import math

from ._fig5 import fig5_paragraph
from ._runs import SCHEME_LABELS, SCHEMES

__all__ = ["report_text"]


def report_text(summary) -> str:
    """``report.md`` from the content of ``summary.json``."""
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
        "Beside it, what sensor noise costs at the same tuning (eps = 0.2): noise to input "
        "`C S` and to error `T` (`dobadrc robust --noise` gives the numbers):",
        "",
        "![noise](fig2_noise.png)",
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
        from ._sampled_study import study_table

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
