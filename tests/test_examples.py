"""The scripts in examples/ run and say what they claim (each prints a line per run)."""

import pathlib
import subprocess
import sys

import pytest

EXAMPLES = sorted((pathlib.Path(__file__).parents[1] / "examples").glob("*.py"))


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_example_runs(path, tmp_path):
    out = tmp_path / ("out.csv" if "sweep" in path.stem else "fig.png")
    r = subprocess.run(
        [sys.executable, str(path), str(out)],
        capture_output=True,
        text=True,
        timeout=600,
        env={"MPLBACKEND": "Agg", "PATH": "/usr/bin:/bin"},
        cwd=tmp_path,
    )
    assert r.returncode == 0, r.stderr
    assert "stable" in r.stdout or "True" in r.stdout
    assert out.stat().st_size > 0


def test_there_are_three_examples():
    assert {p.stem for p in EXAMPLES} >= {
        "own_plant_functions",
        "lti_from_python_control",
        "sweep_user_plant",
    }
