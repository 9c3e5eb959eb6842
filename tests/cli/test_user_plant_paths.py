"""The paths a user takes on their own plant, end to end, on three kinds of plant: a
Python-file plant (a mass-spring-damper with viscous friction), an LTI plant given by its
matrices, and a plant that needs a holding input to rest (a quadrotor's altitude under
gravity).  Every command either works or says in one line why not.

Independent references: the in-process sweep for the Dask one (rows equal), the run's own
summary for the store export, the exported C controller compiled and stepped against
``DiscreteController`` (``export-c --check``), and, for the holding input, ``m g`` by hand."""

import csv
import json

import pytest

from dobadrc.cli import main

from ..configs import QUAD_PY as QUAD

MSD = """
import numpy as np

def f(t, x, u, p):
    return np.array([x[1], (u[0] - p[1] * x[1] - p[2] * x[0]) / p[0]])

def h(t, x, u, p):
    return np.array([x[0]])
"""


CHANNEL = """
[[channel]]
name = "y"
output = 0
input = 0
order = 2
beta = BETA
wn = 3.0
zeta = 1.0
eps = 0.2
sample_time = 0.01
[channel.reference]
kind = "bezier"
initial = 0.0
final = 1.0
t0 = 0.5
tf = 3.0
"""

PLANTS = {
    "python": ('kind = "python"\nfile = "plant.py"\nrhs = "f"\noutput = "h"\n'
               "x0 = [0.0, 0.0]\n[plant.params]\nm = 2.0\nc = 0.8\nk = 3.0\n", MSD, 0.5),
    "lti": ('kind = "lti"\nA = [[0.0, 1.0], [-1.5, -0.4]]\nB = [[0.0], [0.5]]\n'
            "C = [[1.0, 0.0]]\n", None, 0.5),
    "holding": ('kind = "python"\nfile = "plant.py"\nrhs = "f"\noutput = "h"\n'
                "x0 = [0.0, 0.0]\n[plant.params]\nm = 1.3\ng = 9.81\n", QUAD, 1 / 1.3),
}  # fmt: skip


@pytest.fixture(params=list(PLANTS))
def plant(request, tmp_path):
    table, code, beta = PLANTS[request.param]
    if code:
        (tmp_path / "plant.py").write_text(code)
    cfg = tmp_path / "c.toml"
    cfg.write_text("t_final = 6.0\n[plant]\n" + table + CHANNEL.replace("BETA", repr(beta)))
    return request.param, cfg, tmp_path


def _ok(argv, capsys):
    code = main(argv)
    out, err = capsys.readouterr()
    assert code == 0, err
    assert "Traceback" not in err
    return out


def test_run_sweep_dask_store(plant, capsys):
    kind, cfg, d = plant
    _ok(["run", str(cfg), "--out", str(d / "run")], capsys)
    s = json.loads((d / "run" / "summary.json").read_text())
    assert s["status"] == "completed" and s["tracked"] and s["stable"]
    sweep = ["sweep", "--config", str(cfg), "--beta-scales", "0.8:1.2:2", "--scheme",
             "dob_adrc,roeso_adrc"]  # fmt: skip
    _ok([*sweep, "--out", str(d / "s1"), "--workers", "1", "--store", str(d / "s.sqlite")],
        capsys)  # fmt: skip
    _ok([*sweep, "--out", str(d / "s2"), "--dask", "local:2"], capsys)
    a = list(csv.reader(open(d / "s1" / "sweep.csv")))
    assert a == list(csv.reader(open(d / "s2" / "sweep.csv")))  # Dask: the same rows
    _ok(["results", str(d / "s.sqlite"), "--csv", str(d / "runs.csv")], capsys)
    exported = list(csv.DictReader(open(d / "runs.csv")))
    assert [r["ISE_y"] for r in exported] == [r[a[0].index("ISE_y")] for r in a[1:]]


def test_robust_tune_export(plant, capsys):
    kind, cfg, d = plant
    out = _ok(["robust", "--config", str(cfg), "--margins", "--json"], capsys)
    r = json.loads(out)
    assert r["beta_scale_min"] < 1 < (r["beta_scale_max"] or float("inf"))
    m = r["channel_margins"]["y"]
    assert m["gain_margin_lower"] is None or m["gain_margin_lower"] < 1
    if kind == "holding":  # the rest state holds the weight: u = m g (by hand)
        assert r["operating_point"]["holding_inputs"][0] == pytest.approx(1.3 * 9.81, rel=1e-9)
        assert r["operating_point"]["how"] == "solved for the holding inputs"
    _ok(["tune", "--config", str(cfg), "--out", str(d / "tune"), "--samples", "8",
         "--final-samples", "8", "--maxiter", "1", "--popsize", "2"], capsys)  # fmt: skip
    assert (d / "tune" / "tuned.toml").exists()
    _ok(["run", str(d / "tune" / "tuned.toml"), "--out", str(d / "tuned_run")], capsys)
    out = _ok(["export-c", "--config", str(cfg), "--channel", "y", "--name", "ctl", "--out",
               str(d / "c"), "--check"], capsys)  # fmt: skip
    assert (d / "c" / "ctl.c").exists() and (d / "c" / "ctl.h").exists()
