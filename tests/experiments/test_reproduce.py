"""`dobadrc reproduce`: files, contract of summary.json, the 42-run default sweep, errors."""

import csv
import json
import os

import pytest

from dobadrc.cli import main
from tests import pins as pins_


@pytest.fixture(scope="module")
def outdir(tmp_path_factory):
    d = tmp_path_factory.mktemp("repro")
    assert main(["reproduce", "--out", str(d)]) == 0
    return d


def test_files_exist_and_parse(outdir):
    for name in (
        "summary.json",
        "fig2_bode.png",
        "fig2_noise.png",
        "fig4_tracking.png",
        "fig5_robustness.png",
        "sweep.csv",
        "report.md",
    ):
        assert (outdir / name).stat().st_size > 0, name
    assert not [p for p in os.listdir(outdir) if p.startswith(".dobadrc-partial")]
    s = json.loads((outdir / "summary.json").read_text())
    assert set(s) >= {"scenario", "nominal", "sweep"}
    for scheme in ("roeso_adrc", "dob_adrc"):
        n = s["nominal"][scheme]
        assert {"ISE_y1", "ISE_y2", "stable"} <= set(n) and n["stable"] is True
    assert s["nominal"]["dob_adrc"]["ISE_y1"] < s["nominal"]["roeso_adrc"]["ISE_y1"]
    assert s["scenario"]["y2"] == {"wn": 12.0, "zeta": 1.5, "eps": 0.3}
    assert s["convergence"]["max_relative_ISE_change"] < 1e-4
    rows = list(csv.DictReader((outdir / "sweep.csv").open()))
    assert len(rows) == 42
    assert "ISE" in (outdir / "report.md").read_text()


def test_all_42_default_sweep_runs_stable(outdir):
    s = json.loads((outdir / "summary.json").read_text())
    sweep = s["sweep"]
    assert len(sweep) == 42
    assert {r["scheme"] for r in sweep} == {"roeso_adrc", "dob_adrc"}
    assert sorted({round(r["beta_scale"], 9) for r in sweep}) == [
        round(0.5 + 0.05 * k, 9) for k in range(21)
    ]
    for r in sweep:
        assert set(r) >= {"scheme", "beta_scale", "ISE_y1", "ISE_y2", "stable"}
        assert r["stable"] is True, r


def test_options_and_config(tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text('disturbance = "none"\n')
    out = tmp_path / "o"
    assert (
        main(
            [
                "reproduce",
                "--out",
                str(out),
                "--config",
                str(cfg),
                "--no-sweep",
                "--eps-on",
                "controller",
            ]
        )
        == 0
    )
    s = json.loads((out / "summary.json").read_text())
    assert s["scenario"]["disturbance"] == "none" and s["scenario"]["eps_on"] == "controller"
    assert s["sweep"] == [] and not (out / "sweep.csv").exists()
    out2 = tmp_path / "o2"
    assert (
        main(["reproduce", "--out", str(out2), "--disturbance", "force", "--sweep-points", "2"])
        == 0
    )
    assert len(json.loads((out2 / "summary.json").read_text())["sweep"]) == 4


@pytest.mark.parametrize(
    "argv",
    [
        ["reproduce", "--out", "/proc/nope/x"],
        ["reproduce"],
        ["reproduce", "--out", "OUT", "--disturbance", "wind"],
        ["reproduce", "--out", "OUT", "--config", "/nonexistent.toml"],
        ["reproduce", "--out", "OUT", "--sweep-points", "0"],
        ["reproduce", "--out", "OUT", "--config", "BADCFG"],
    ],
)
def test_errors_one_line_exit_2(argv, tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("[y1]\neps = 2.0\n")
    argv = [str(tmp_path / "o") if a == "OUT" else str(bad) if a == "BADCFG" else a for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert not (tmp_path / "o" / "summary.json").exists()


def test_fig5_shapes_with_force_injection_default(outdir):
    # issue 18: with the SPEC default (force injection) the sweep has ISE_y1 minimal at an
    # interior beta for both schemes and ISE_y2 increasing with beta (computed here from the
    # sweep rows, independently of the report's own comparison)
    s = json.loads((outdir / "summary.json").read_text())
    assert s["injection"] == "force" and s["scenario"]["disturbance"] == "force"
    for scheme in ("roeso_adrc", "dob_adrc"):
        r = sorted((x for x in s["sweep"] if x["scheme"] == scheme), key=lambda x: x["beta_scale"])
        i1 = [x["ISE_y1"] for x in r]
        i2 = [x["ISE_y2"] for x in r]
        k = i1.index(min(i1))
        assert 0 < k < len(i1) - 1
        assert all(b > a for a, b in zip(i2, i2[1:], strict=False))
        assert s["fig5_comparison"][scheme]["ISE_y1_min_is_interior"] is True
    assert s["fig5_comparison"]["dob_adrc"]["ISE_y1_order_of_magnitude"] == -3
    assert "Fig. 5, side by side with the paper" in (outdir / "report.md").read_text()


def test_voltage_variant_gives_the_first_release_numbers(tmp_path):
    # source: tests/data/crane_pins.json (the first release's runs, re-pinned after the
    # integrator's left-limit fix, which moved them by <= 4.1e-6; see test_pins.py): 1e-9 on
    # the platform that made the file, the measured cross-platform bound elsewhere
    data = pins_.load("crane_pins.json")
    pins, rel = data["runs"], 1e-9 if data["exact"] else pins_.ISE_REL
    out = tmp_path / "v"
    assert main(["reproduce", "--out", str(out), "--disturbance", "voltage", "--no-sweep"]) == 0
    s = json.loads((out / "summary.json").read_text())
    for scheme in ("roeso_adrc", "dob_adrc"):
        for k in ("ISE_y1", "ISE_y2"):
            assert s["nominal"][scheme][k] == pytest.approx(pins[f"voltage/{scheme}"][k], rel=rel)
