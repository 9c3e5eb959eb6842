"""`dobadrc reproduce`: files, contract of summary.json, the 42-run default sweep, errors."""

import csv
import json
import os

import pytest

from dobadrc.cli import main


@pytest.fixture(scope="module")
def outdir(tmp_path_factory):
    d = tmp_path_factory.mktemp("repro")
    assert main(["reproduce", "--out", str(d)]) == 0
    return d


def test_files_exist_and_parse(outdir):
    for name in (
        "summary.json",
        "fig2_bode.png",
        "fig4_tracking.png",
        "fig5_robustness.png",
        "sweep.csv",
        "report.md",
    ):
        assert (outdir / name).stat().st_size > 0, name
    assert not [p for p in os.listdir(outdir) if p.startswith(".partial")]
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
