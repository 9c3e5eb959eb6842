"""`dobadrc compare`: the comparison table pinned, its verdicts, its files and its config.

Pins: ``tests/data/compare_pins.csv`` is the ``compare.csv`` written by
``dobadrc compare --out DIR`` (default settings, fast engine, rtol = atol = 1e-8) on the
development machine, 2026-12-15.  Numbers are compared at 1e-3 relative (the sampled and
continuous runs agree with the reference engine to about 1e-7, see
``test_new_schemes_fast_equals_reference``); statuses and verdicts exactly.
"""

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest

from dobadrc.cli import main
from dobadrc.experiments.compare import COLUMNS, CompareSettings, beta_interval
from tests.csv_readback import assert_reads_back

PINS = Path(__file__).parents[2] / "data" / "compare_pins.csv"
NUMBERS = ("ISE", "IAE", "rms_input", "peak_input", "limit")


@pytest.fixture(scope="module")
def full_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("compare")
    assert main(["compare", "--out", str(out), "--quiet"]) == 0
    return out


def _rows(path):
    return list(csv.DictReader(open(path)))


def test_table_matches_the_pins(full_run):
    got, pins = assert_reads_back(full_run / "compare.csv"), _rows(PINS)  # csv and pandas agree
    assert tuple(got[0]) == COLUMNS
    key = ("plant", "scheme", "variant", "channel")
    assert [tuple(r[k] for k in key) for r in got] == [tuple(r[k] for k in key) for r in pins]
    for g, p in zip(got, pins, strict=True):
        where = "/".join(g[k] for k in key)
        for k in ("status", "stable", "limited", "input", "order", "sample_time"):
            assert g[k] == p[k], (where, k)
        for k in ("beta_min_stable", "beta_max_stable"):
            assert float(g[k]) == pytest.approx(float(p[k]), rel=1e-12, nan_ok=True), where
        if p["status"] != "completed":
            continue  # the numbers of an aborted run depend on where it stopped
        for k in NUMBERS:
            assert float(g[k]) == pytest.approx(float(p[k]), rel=1e-3, nan_ok=True), (where, k)


def test_verdicts_of_the_study(full_run):
    rows = _rows(full_run / "compare.csv")

    def row(plant, scheme, variant, channel):
        (r,) = [x for x in rows if (x["plant"], x["scheme"], x["variant"], x["channel"])
                == (plant, scheme, variant, channel)]  # fmt: skip
        return r

    # the crane's numbers of the paper's scenario (tests/data/crane_pins_pre_redesign.json)
    assert float(row("crane", "dob_adrc", "continuous", "y1")["ISE"]) == pytest.approx(
        0.0031831, rel=1e-4
    )
    # PID placed on p_o p_c is the ROESO-ADRC loop (eq 10): same continuous ISE
    for plant, ch in (("pendulum", "th"), ("chain2", "y")):
        a = float(row(plant, "pid", "continuous", ch)["ISE"])
        b = float(row(plant, "roeso_adrc", "continuous", ch)["ISE"])
        assert a == pytest.approx(b, rel=1e-6)
    # no PID rows on plants with an order above 2
    assert not [r for r in rows if r["scheme"] == "pid" and int(r["order"]) > 2]
    # every limited run stays within its limit
    for r in rows:
        if r["limited"] == "true" and r["status"] == "completed":
            assert float(r["peak_input"]) <= float(r["limit"]) * (1 + 1e-12)


def test_report_and_figures(full_run):
    report = (full_run / "report.md").read_text()
    assert "## Matching rule" in report and "## Not run" in report
    assert "PID on crane: PID pole placement exists for n <= 2" in report
    # aborted runs are said so and never ranked
    assert "aborted: state left the sane range" in report
    for line in report.splitlines():
        if line.startswith("- ") and "lowest ISE" in line:
            assert "aborted" not in line
    summary = json.loads((full_run / "summary.json").read_text())
    assert summary["rows"] == len(_rows(full_run / "compare.csv"))
    assert summary["settings"]["sample_times"] == [0.001, 0.005]
    for name in ("ise_bars.png", "tracking_crane.png", "tracking_two_mass.png"):
        assert (full_run / name).stat().st_size > 10_000
    assert not [p for p in full_run.iterdir() if p.name.startswith(".dobadrc-partial")]


@pytest.mark.parametrize(
    "betas, stable, expected",
    [
        ([0.5, 1.0, 2.0], [True, True, True], (0.5, 2.0)),
        ([0.5, 0.8, 1.0, 1.5, 2.0], [True, False, True, True, False], (1.0, 1.5)),
        ([2.0, 1.0, 0.5], [False, True, True], (0.5, 1.0)),
        ([0.5, 1.0], [True, False], (math.nan, math.nan)),
    ],
)
def test_beta_interval(betas, stable, expected):
    np.testing.assert_array_equal(beta_interval(betas, stable), expected)


def test_config_subset(tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text('[compare]\nplants = ["chain2"]\nschemes = ["pid", "leso_adrc"]\n'
                   'sample_times = [0.002]\nbeta_scales = [0.5, 1.0, 2.0]\n')  # fmt: skip
    out = tmp_path / "o"
    assert main(["compare", "--out", str(out), "--config", str(cfg), "--quiet"]) == 0
    rows = _rows(out / "compare.csv")
    assert {r["variant"] for r in rows} == {"continuous", "tustin_2ms", "tustin_2ms_limited"}
    assert {r["scheme"] for r in rows} == {"pid", "leso_adrc"} and len(rows) == 6
    # the config's pins: same values as in the full run for the continuous chain2 rows
    pins = {(r["scheme"], r["variant"]): r for r in _rows(PINS) if r["plant"] == "chain2"}
    for r in rows:
        if r["variant"] == "continuous":
            p = pins[(r["scheme"], "continuous")]
            assert float(r["ISE"]) == pytest.approx(float(p["ISE"]), rel=1e-9)


@pytest.mark.parametrize(
    "text, msg",
    [
        ('[compare]\nplants = "crane"\n', "plants must be a list"),
        ('[compare]\nschemes = ["lqr"]\n', "unknown 'lqr'"),
        ("[compare]\nsample_times = [0.0]\n", "sample_times must be in"),
        ("[compare]\nlimit_fraction = 2\n", "limit_fraction must be in"),
        ("[compare]\nbeta_scales = [-1]\n", "beta_scales must be numbers > 0"),
        ("[compare]\nfoo = 1\n", "unknown key 'foo'"),
        ("[other]\n", "needs a [compare] table"),
    ],
)
def test_bad_config_one_line_exit_2(tmp_path, capsys, text, msg):
    cfg = tmp_path / "c.toml"
    cfg.write_text(text)
    assert main(["compare", "--out", str(tmp_path / "o"), "--config", str(cfg)]) == 2
    err = capsys.readouterr().err.strip()
    assert msg in err and len(err.splitlines()) == 1
    assert not (tmp_path / "o").exists()


def test_settings_validation():
    with pytest.raises(ValueError, match="unknown plant"):
        CompareSettings(plants=("moon",))


CHAIN2_TOML = """name = "loop"
t_final = 8.0
[plant]
kind = "chain"
order = 2
[[channel]]
output = 0
input = 0
order = 2
beta = 1.0
wn = 2.0
zeta = 1.0
eps = 0.2
sample_time = 0.01
limit = [-5.0, 5.0]
reference = { kind = "bezier", initial = 0.0, final = 1.0, t0 = 0.5, tf = 3.7 }
[[disturbance]]
kind = "step"
input = 1
amplitude = 1.0
time = 5.0
[compare]
schemes = ["dob_adrc", "pid"]
sample_times = [0.005]
beta_scales = [0.5, 1.0, 2.0]
"""


def test_compare_on_a_config_loop_is_the_built_in_case_it_describes(tmp_path, capsys):
    # independent reference: the built-in chain2 case (cases.py's table), which this config
    # writes out key by key; the config's own sampling and limit are dropped for the
    # continuous variant and replaced by the study's, as for the built-in cases
    from dobadrc.experiments.compare import compare, settings_from_config

    path = tmp_path / "loop.toml"
    path.write_text(CHAIN2_TOML)
    s = settings_from_config(str(path))
    assert s.plants == ("loop",) and s.schemes == ("dob_adrc", "pid")
    settings = CompareSettings(**{**s.__dict__, "plants": ("loop", "chain2")})
    both = compare(settings, log=lambda m: None)

    def rows(plant):
        return [{k: v for k, v in r.items() if k != "plant"} for r in both.rows
                if r["plant"] == plant]  # fmt: skip

    mine, ref = rows("loop"), rows("chain2")
    assert len(mine) == 2 * 3 and mine == ref  # 2 schemes x (continuous, sampled, limited)
    assert main(["compare", "--config", str(path), "--out", str(tmp_path / "out"),
                 "--quiet"]) == 0  # fmt: skip
    assert "loop" in (tmp_path / "out" / "report.md").read_text()
    capsys.readouterr()
