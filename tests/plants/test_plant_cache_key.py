"""A compiled plant is never stale: editing a module constant or a helper of the plant file
changes the result, in a new process and in the same one; a Python-file plant runs on Dask.

Independent reference: the reference engine (scipy, the plant's Python functions called as
they are, nothing compiled or cached) on the same file, and the sweep run in process."""

import csv
import json
import subprocess
import sys

import pytest

from dobadrc.cli import main
from dobadrc.config import load_config
from dobadrc.simulation import simulate

PLANT = """
import numba
import numpy as np

GAIN = 1.0

@numba.njit
def helper(v):
    return -v

def f(t, x, u, p):
    return np.array([x[1], GAIN * p[0] * u[0] + helper(x[1])])

def h(t, x, u, p):
    return np.array([x[0]])
"""

CONFIG = """
t_final = 2.0
[plant]
kind = "python"
file = "plant.py"
rhs = "f"
output = "h"
x0 = [0.0, 0.0]
[plant.params]
b = 2.0
[[channel]]
name = "y"
output = 0
input = 0
order = 2
beta = 2.0
wn = 4.0
zeta = 1.0
eps = 0.25
[channel.reference]
kind = "constant"
value = 0.2
"""

EDITS = [("GAIN = 1.0", "GAIN = 5.0"), ("return -v", "return -3.0 * v")]


@pytest.fixture
def plant_dir(tmp_path):
    (tmp_path / "plant.py").write_text(PLANT)
    (tmp_path / "c.toml").write_text(CONFIG)
    return tmp_path


def _edit(d, old, new):
    p = d / "plant.py"
    p.write_text(p.read_text().replace(old, new))


def _reference_ise(d):
    return simulate(load_config(str(d / "c.toml")), "reference", False).ISE("y")


def test_an_edited_constant_or_helper_is_a_new_result_in_a_new_process(plant_dir):
    def run(out):
        p = subprocess.run([sys.executable, "-m", "dobadrc", "run", "c.toml", "--out", out],
                           cwd=plant_dir, capture_output=True, text=True)  # fmt: skip
        assert p.returncode == 0, p.stderr
        s = json.loads((plant_dir / out / "summary.json").read_text())
        assert s["engine"] == "fast"
        return s["channels"]["y"]["ISE"]

    seen = [run("r0")]
    assert seen[0] == pytest.approx(_reference_ise(plant_dir), rel=1e-6)
    for k, (old, new) in enumerate(EDITS, start=1):
        _edit(plant_dir, old, new)
        seen.append(run(f"r{k}"))
        assert seen[-1] == pytest.approx(_reference_ise(plant_dir), rel=1e-6)
    assert len({round(v, 12) for v in seen}) == 3  # three different plants


def test_an_edited_constant_or_helper_is_a_new_result_in_the_same_process(plant_dir):
    seen = []
    for k in range(len(EDITS) + 1):
        if k:
            _edit(plant_dir, *EDITS[k - 1])
        sc = load_config(str(plant_dir / "c.toml"))
        assert sc.plant.compiled
        seen.append(simulate(sc, "fast", False).ISE("y"))
        assert seen[-1] == pytest.approx(_reference_ise(plant_dir), rel=1e-6)
    assert len({round(v, 12) for v in seen}) == 3


def test_a_python_file_plant_sweeps_on_dask_as_in_process(plant_dir, capsys):
    def sweep(out, *extra):
        argv = ["sweep", "--config", str(plant_dir / "c.toml"), "--beta-scales", "0.8:1.2:3",
                "--out", str(plant_dir / out), *extra]  # fmt: skip
        assert main(argv) == 0
        return list(csv.reader(open(plant_dir / out / "sweep.csv")))

    local = sweep("local", "--workers", "1")
    assert sweep("dask", "--dask", "local:2") == local
    assert "Traceback" not in capsys.readouterr().err
