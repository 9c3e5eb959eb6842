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


LAG = """
t_final = 60.0
[plant]
kind = "tf"
num = [1.0]
den = [100.0, 80.0, 17.0, 1.0]
[[channel]]
name = "T"
order = 3
beta = 0.01
wn = 2.0
zeta = 1.0
eps = 0.125
[channel.reference]
kind = "bezier"
final = 1.0
tf = 20.0
"""


def test_on_a_thermal_lag_the_tuner_returns_a_design_one_would_deploy(tmp_path):
    """The third-order lag 1 / ((10 s + 1)(5 s + 1)(2 s + 1)) started from an observer at
    wn / eps = 16 rad/s (32x its fastest pole, 0.5 rad/s): by default the tuner keeps the
    observer within 10x of that pole, and the phase margin it claims is python-control's on
    the loop assembled here from transfer functions."""
    import control
    import numpy as np

    from dobadrc.design import design_from_paper

    cfg = tmp_path / "lag.toml"
    cfg.write_text(LAG)
    out = tmp_path / "tune"
    argv = ["tune", "--config", str(cfg), "--samples", "8", "--final-samples", "16",
            "--maxiter", "2", "--popsize", "2", "--min-phase-margin", "30", "--out", str(out),
            "--no-plot"]  # fmt: skip
    assert main(argv) == 0
    claim = json.loads((out / "tune.json").read_text())
    assert claim["start"] == "the config's tuning"
    (ch,) = claim["channels"]
    fastest = np.max(np.abs(np.roots([100.0, 80.0, 17.0, 1.0])))  # 0.5 rad/s
    assert ch["start"]["wo"] == pytest.approx(16.0)
    assert ch["wo"] == pytest.approx(ch["wn"] / ch["eps"]) and ch["wo"] <= 10 * fastest
    assert ch["wo_max_rad_s"] == pytest.approx(10 * fastest)
    assert ch["noise_gain"] < ch["start"]["noise_gain"] / 10  # the price of the fast observer
    P = control.tf([1.0], [100.0, 80.0, 17.0, 1.0])
    c = design_from_paper("dob_adrc", 3, 0.01, wn=ch["wn"], zeta=ch["zeta"], eps=ch["eps"])
    H = c.system().close_loop("u", "u_applied").to_control()[0, 0]  # u = H e, e = y - r
    _, pm, _, _ = control.margin(-H * P)
    assert pm == pytest.approx(ch["phase_margin_deg"], abs=0.05) and pm >= 30.0
    assert ch["noise_gain"] == pytest.approx(abs(H.horner(1e9)[0, 0]), rel=1e-6)
