"""The tuner (issue 12): its TOML output, its Pareto front, and its claim checked
independently: the tuned config, run through ``dobadrc sweep --monte-carlo`` on another
seed (uniform random plants, nonlinear runs), has a stable fraction within the statistical
error of the claimed one (a linearised verdict on a Sobol sample)."""

import json
import math
import tomllib

import pytest

from dobadrc._toml import dumps
from dobadrc.cli import main
from dobadrc.config import load_config
from dobadrc.studies import pareto_front
from tests.csv_readback import assert_reads_back

from ..configs import PENDULUM


def test_toml_written_reads_back_identically():
    for text in (PENDULUM, 'a = 1\nb = "x \\"y\\""\nc = [1.5, -2.0e-300, inf]\n[t]\nd = true\n'):
        data = tomllib.loads(text)
        assert tomllib.loads(dumps(data)) == data
    tricky = {"x": 0.1 + 0.2, "y": [1, 2], "z": {"w": math.pi}, "arr": [{"k": 1}, {"k": 2}]}
    assert tomllib.loads(dumps(tricky)) == tricky  # floats exactly (repr)
    import numpy as np

    assert tomllib.loads(dumps({"v": np.float64(0.1), "n": np.int64(3)})) == {"v": 0.1, "n": 3}


def test_pareto_front_by_hand():
    ev = [{"ise_rel": r, "stable_fraction": f} for r, f in
          [(1.0, 0.5), (0.8, 0.4), (1.2, 0.9), (0.9, 0.5), (2.0, 0.9), (0.7, 0.1),
           (math.inf, 1.0)]]  # fmt: skip
    front = [(e["stable_fraction"], e["ise_rel"]) for e in pareto_front(ev)]
    # nondominated: (0.1, 0.7), (0.4, 0.8), (0.5, 0.9), (0.9, 1.2); inf ISE is no design
    assert front == [(0.1, 0.7), (0.4, 0.8), (0.5, 0.9), (0.9, 1.2)]


def test_tuned_config_claim_holds_in_an_independent_monte_carlo(tmp_path, capsys):
    # sampled at 20 ms, so that a faster design costs robustness (continuous DOB+ADRC on this
    # pendulum has no upper gain margin: the tuner would reach 100 % and prove nothing);
    # measured: claim 0.842 (start 0.707), Monte Carlo 493/600 = 0.822
    cfg = tmp_path / "p.toml"
    cfg.write_text(PENDULUM.replace("eps = 0.25\n", "eps = 0.25\nsample_time = 0.02\n"))
    spread = 0.9
    out = tmp_path / "tune"
    argv = ["tune", "--config", str(cfg), "--spread", str(spread), "--samples", "32",
            "--final-samples", "512", "--min-stable", "0.8", "--maxiter", "2", "--popsize",
            "3", "--params", "m,l", "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    claim = json.loads((out / "tune.json").read_text())
    for key in ("stable_fraction", "channels", "verify"):
        assert key in claim
    (ch,) = claim["channels"]
    assert set(ch) >= {"name", "wn", "zeta", "eps", "ISE"}
    sc = load_config(str(out / "tuned.toml"))  # the config the other commands accept
    assert sc.channels[0].tuning == pytest.approx((ch["wn"], ch["zeta"], ch["eps"]), rel=1e-15)
    n = 600
    verify = ["sweep", "--config", str(out / "tuned.toml"), "--scheme", "dob_adrc",
              "--beta-scales", "1", "--monte-carlo", str(n), "--seed", "11", "--spread",
              str(spread), "--mc-params", "m,l", "--out", str(tmp_path / "v")]  # fmt: skip
    assert main(verify) == 0
    s = json.loads((tmp_path / "v" / "summary.json").read_text())["per_scheme"]["dob_adrc"]
    p_mc, p = s["stable"] / s["runs"], claim["stable_fraction"]
    se = math.sqrt(max(p * (1 - p), 1e-4) * (1 / n + 1 / 512))  # both estimates' errors
    assert abs(p_mc - p) <= 3.5 * se, (p_mc, p, se)
    assert 0.8 <= p < 1.0 and claim["stable_fraction_start"] < 0.8  # a real trade-off
    assert (out / "pareto.png").stat().st_size > 10_000
    assert (out / "pareto.csv").read_text().startswith("stable_fraction,ise_relative")
    assert len(assert_reads_back(out / "pareto.csv")) >= 2  # csv and pandas agree
