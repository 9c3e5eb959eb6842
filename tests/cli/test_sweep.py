"""`dobadrc sweep`: CSV columns, Monte Carlo, errors."""

import csv
import json

import pytest

from dobadrc.cli import main
from dobadrc.simulation import SPEC_NAMES


def test_grid_sweep_files(tmp_path, capsys):
    out = tmp_path / "s"
    assert (
        main(
            [
                "sweep",
                "--scheme",
                "dob_adrc",
                "--beta-scales",
                "0.5:1.5:3",
                "--param",
                "m2=45:55:2",
                "--out",
                str(out),
                "--workers",
                "1",
            ]
        )
        == 0
    )
    rows = list(csv.DictReader((out / "sweep.csv").open()))
    assert len(rows) == 6
    assert {"scheme", "beta_scale", "m2", "ISE_y1", "ISE_y2", "stable"} <= set(rows[0])
    specs = {f"{s}_{c}" for s in SPEC_NAMES for c in ("y1", "y2")}
    assert specs <= set(rows[0]) and all(r["overshoot_y1"] for r in rows)
    s = json.loads((out / "summary.json").read_text())
    assert s["runs"] == 6 and s["per_scheme"]["dob_adrc"]["runs"] == 6
    lean = tmp_path / "lean"
    argv = ["sweep", "--scheme", "dob_adrc", "--beta-scales", "0.5:1.5:3", "--param",
            "m2=45:55:2", "--no-specs", "--out"]  # fmt: skip
    assert main([*argv, str(lean)]) == 0
    lean_rows = list(csv.DictReader((lean / "sweep.csv").open()))
    assert not specs & set(lean_rows[0])
    assert [r["ISE_y1"] for r in lean_rows] == [r["ISE_y1"] for r in rows]


def test_monte_carlo(tmp_path):
    out = tmp_path / "mc"
    assert (
        main(
            [
                "sweep",
                "--scheme",
                "roeso_adrc,dob_adrc",
                "--beta-scales",
                "1.0",
                "--monte-carlo",
                "4",
                "--seed",
                "3",
                "--spread",
                "0.05",
                "--mc-params",
                "m1,m2,k",
                "--out",
                str(out),
            ]
        )
        == 0
    )
    rows = list(csv.DictReader((out / "sweep.csv").open()))
    assert len(rows) == 8 and {"m1", "m2", "k", "sample"} <= set(rows[0])
    # paired: both schemes see the same 4 cranes
    a = [(r["sample"], r["m2"]) for r in rows if r["scheme"] == "roeso_adrc"]
    b = [(r["sample"], r["m2"]) for r in rows if r["scheme"] == "dob_adrc"]
    assert a == b
    # what was run is recorded: the Monte Carlo settings and the beta grid
    summary = json.loads((out / "summary.json").read_text())
    assert summary["monte_carlo"] == {
        "n": 4,
        "seed": 3,
        "spread": 0.05,
        "params": ["m1", "m2", "k"],
    }
    assert summary["beta_scales"] == [1.0] and summary["schemes"] == ["roeso_adrc", "dob_adrc"]
    # parameter columns are plain numbers (not "np.float64(...)")
    float(rows[0]["m2"])


@pytest.mark.parametrize(
    "argv",
    [
        ["sweep", "--scheme", "lqr"],
        ["sweep", "--scheme", "pid"],  # the crane's y2 loop has n = 4
        ["sweep", "--scheme", ","],  # no scheme: used to run nothing and exit 0
        ["sweep", "--scheme", "dob_adrc,dob_adrc"],  # used to run twice
        ["sweep", "--mc-params", "m2"],  # used to be ignored without --monte-carlo
        ["sweep", "--seed", "4"],
        ["sweep", "--param", "m2=50:60:2", "--param", "m2=70:80:2"],  # used to keep the last
        ["sweep", "--beta-scales", "1:2"],
        ["sweep", "--beta-scales", "-1"],
        ["sweep", "--param", "mass=1:2:2"],
        ["sweep", "--param", "m2"],
        ["sweep", "--monte-carlo", "0"],
        ["sweep", "--monte-carlo", "3", "--spread", "2"],
        ["sweep", "--workers", "0"],
        ["sweep", "--engine", "gpu"],
        ["sweep", "--out", "/proc/none/x"],
    ],
)
def test_errors(argv, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # the default --out is ./sweep_out
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert not list(tmp_path.iterdir())  # refused before anything is written


def test_an_interrupted_sweep_ends_its_progress_line(tmp_path, capsys):
    # Ctrl-C after the first chunk: the half-drawn bar ends with a newline, so that the
    # command's "dobadrc: interrupted" starts its own line (it was appended to the bar)
    from dobadrc.experiments.crane import CraneScenario, crane_sweep
    from dobadrc.studies import grid_points

    class Interrupted:
        def map(self, job, chunks):
            yield 0, job.run(chunks[0])
            raise KeyboardInterrupt

    pts = grid_points(["roeso_adrc"], [0.9, 1.0, 1.1, 1.2])
    with pytest.raises(KeyboardInterrupt):
        crane_sweep(CraneScenario(), pts, chunk=2, executor=Interrupted(),
                    csv_path=str(tmp_path / "s.csv"))  # fmt: skip
    err = capsys.readouterr().err
    assert "2/4" in err and err.endswith("\n") and "4/4" not in err
