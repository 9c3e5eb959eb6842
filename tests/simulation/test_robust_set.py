"""Robust stability over an uncertainty set, linearised (issue 12).

References: the one-parameter scale interval (``param_scale_interval``, a bisection on the
same linearisation) for the grid verdicts; the fast engine's nonlinear Monte Carlo runs of
the same plants for the agreement that docs/guide/robustness.rst reports."""

import json

import numpy as np
import pytest

from dobadrc.cli import main
from dobadrc.experiments.crane import CraneScenario
from dobadrc.plants.crane import UNCERTAIN_PARAMS
from dobadrc.studies import SweepPoint, param_scale_interval, robust_set, run_sweep

NAMES = list(UNCERTAIN_PARAMS)


def test_grid_verdicts_follow_the_parameter_interval():
    sc = CraneScenario().to_scenario("dob_adrc")
    r = robust_set(sc, 0.1, ["L1"], samples=41, method="grid")
    iv = param_scale_interval(sc, "L1")
    f = r.factors[:, 0]
    inside = (f > iv["scale_min"] * (1 + 1e-4)) & (f < iv["scale_max"] * (1 - 1e-4))
    outside = (f < iv["scale_min"] * (1 - 1e-4)) | (f > iv["scale_max"] * (1 + 1e-4))
    assert np.all(r.stable[inside]) and not np.any(r.stable[outside])
    assert inside.sum() + outside.sum() == 41  # no grid point within 1e-4 of an end
    # the fraction is the interval's share of the +-10 % box, to the grid's resolution
    share = (min(iv["scale_max"], 1.1) - max(iv["scale_min"], 0.9)) / 0.2
    assert r.stable_fraction == pytest.approx(share, abs=1.5 / 40)


def test_sobol_set_is_reproducible_and_its_worst_is_the_largest_abscissa():
    sc = CraneScenario().to_scenario("roeso_adrc")
    a = robust_set(sc, 0.1, NAMES, samples=64, seed=3)
    b = robust_set(sc, 0.1, NAMES, samples=64, seed=3)
    np.testing.assert_array_equal(a.abscissa, b.abscissa)
    assert a.factors.shape == (64, len(NAMES)) and np.all(np.abs(a.factors - 1) <= 0.1)
    w = a.worst()
    assert w["abscissa"] == np.max(a.abscissa)
    df = a.to_pandas()
    assert (
        list(df.columns) == [*NAMES, "abscissa", "stable"] and df.stable.mean() == a.stable_fraction
    )


def test_linearised_verdicts_against_nonlinear_monte_carlo_on_the_crane():
    # 512 plants (+-10 % of every physical parameter, Sobol), ROESO-ADRC: the linearised
    # verdict at the final rest pose against whether the fast engine's run of the paper's
    # scenario completes (does not diverge out of the plant's bounds).  Measured here: 74.6 %
    # agree; 75 of 512 are linearly stable but diverge in the 2.5 m transient (outside the
    # region of attraction), 55 are linearly unstable but complete (the unstable mode grows
    # from tiny residuals, abscissa median 0.08 1/s: not out of bounds by t = 12 s).
    sc = CraneScenario().to_scenario("roeso_adrc")
    r = robust_set(sc, 0.1, NAMES, samples=512)
    pts = [SweepPoint(None, 1.0, dict(zip(NAMES, v, strict=True))) for v in r.values().tolist()]
    rows = run_sweep(sc, pts, progress=False)
    completed = np.array([row["status"] == "completed" for row in rows])
    agree = float(np.mean(completed == r.stable))
    assert 0.65 <= agree <= 0.85, agree  # loose pin around the measured 0.746
    lin = np.array([row["spectral_abscissa"] < 0 for row in rows])
    np.testing.assert_array_equal(lin, r.stable)  # the sweep's abscissa is the same one


def test_robust_command_reports_the_set(tmp_path, capsys):
    argv = ["robust", "--crane", "--scheme", "dob_adrc", "--spread", "0.1", "--samples", "64",
            "--params", "L1,lc2,m2", "--region", "L1,lc2", "--png", str(tmp_path / "r.png"),
            "--json"]  # fmt: skip
    assert main(argv) == 0
    d = json.loads(capsys.readouterr().out)
    # the loops, drawn: each title carries the numbers --json gives
    argv = ["robust", "--crane", "--scheme", "dob_adrc", "--margins", "--png",
            str(tmp_path / "loops.png"), "--json"]  # fmt: skip
    assert main(argv) == 0
    d.update(json.loads(capsys.readouterr().out))
    assert (tmp_path / "loops.png").stat().st_size > 50_000
    r = robust_set(CraneScenario().to_scenario("dob_adrc"), 0.1, ["L1", "lc2", "m2"], samples=64)
    assert d["stable_fraction"] == r.stable_fraction and d["samples"] == 64
    assert d["worst"] == pytest.approx(r.worst())
    from dobadrc import plant_loop_margins

    m = plant_loop_margins(CraneScenario().to_scenario("dob_adrc"), "y1")
    assert d["channel_margins"]["y1"]["phase_margin_deg"] == m.phase_margin_deg
    assert d["channel_intervals"]["y2"]["gain_margin_upper"] is None
    assert (tmp_path / "r.png").stat().st_size > 10_000
    assert main(["robust", "--crane", "--spread", "1.5"]) == 2
    assert "--spread must be in (0, 1)" in capsys.readouterr().err


def test_the_loop_figure_marks_the_margins_it_states():
    # independent: python-control's margin() on the same loop (the phase margin at the
    # crossover of a loop with one crossover), read back from the figure's titles
    import matplotlib

    matplotlib.use("Agg")
    import control

    from dobadrc.analysis import LoopGain, loop_margins
    from dobadrc.analysis._loop_figure import loop_figure

    L = LoopGain.from_control(control.tf([4.0], [1.0, 2.0, 0.0]))
    fig = loop_figure({"y": (L, loop_margins(L))})
    _, pm, _, wc = control.margin(control.tf([4.0], [1.0, 2.0, 0.0]))
    titles = " ".join(ax.get_title() for ax in fig.axes)
    assert f"phase margin {pm:.4g} deg at {wc:.4g} rad/s" in titles
    marked = [ln.get_xdata()[0] for ln in fig.axes[0].lines[1:] if ln.get_linestyle() == "--"]
    assert marked == [pytest.approx(wc, rel=1e-9)]  # the gain crossover, marked once
