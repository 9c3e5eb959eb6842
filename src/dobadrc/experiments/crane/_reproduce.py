"""The paper's experiment (section III, Fig. 2, 4, 5, eq 34-35) from one call.

:func:`reproduce` runs both schemes on the default (or given) scenario, checks that the ISEs
are converged, runs the beta robustness sweep, and writes into ``out_dir``::

    summary.json        settings, nominal results, sweep rows (written last: marks completion)
    fig2_bode.png       sensitivity functions (n = 4, wn = 1, zeta = 1, eps = 0.1, 0.2, 0.5)
    fig2_noise.png      beside it: sensor noise to input (C S) and to error (T), both schemes
                        (n = 4, wn = 1, zeta = 1, eps = 0.2, beta = 1)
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
from ..._outdir import output_folder
from ...loop import build
from ...simulation._engines import compile_notice
from ...simulation._plotting import plot_channels
from ...studies import grid_points, run_sweep
from ._fig5 import fig5_comparison, plot_robustness
from ._report import report_text
from ._runs import SCHEME_LABELS, SCHEMES, crane_record, end_effector_error, simulate_crane
from ._scenario import CraneScenario

__all__ = ["crane_sweep", "reproduce"]

OUTPUTS = (
    "fig2_bode.png",
    "fig2_noise.png",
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
    """:func:`~dobadrc.studies.run_sweep` on the crane, with its extra columns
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
    *,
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
    from ...analysis._noise import noise_figure
    from ...design import tuning_from_paper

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
        _savefig(noise_figure(4, 1.0, tuning_from_paper(4, 1.0, 1.0, eps=0.2)),
                 os.path.join(tmp, "fig2_noise.png"))  # fmt: skip
        _savefig(
            plot_channels([nominal[s] for s in SCHEMES], [SCHEME_LABELS[s] for s in SCHEMES]),
            os.path.join(tmp, "fig4_tracking.png"),
        )
        sampled = None
        if scenario.sample_time is not None:
            from ._sampled_study import plot_sampled_study, sampled_study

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
            fh.write(report_text(summary))
        with open(os.path.join(tmp, "summary.json"), "w") as fh:
            json.dump(json_safe(summary), fh, indent=2, allow_nan=False)
    return summary
