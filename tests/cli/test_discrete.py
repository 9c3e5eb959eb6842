"""`dobadrc discrete`, `bode --sample-time`, and the sampled options of reproduce/sweep."""

import csv
import json

import control
import numpy as np
import pytest

from dobadrc.cli import main
from dobadrc.design import make_controller, tuning_from_paper


def test_discrete_max_stable_ts_json(capsys):
    assert (
        main(
            [
                "discrete",
                "--order",
                "4",
                "--wn",
                "12",
                "--zeta",
                "1.5",
                "--eps",
                "0.3",
                "--scheme",
                "dob_adrc",
                "--discretization",
                "euler",
                "--max-stable-ts",
                "--json",
            ]
        )
        == 0
    )
    out = json.loads(capsys.readouterr().out)
    assert out["spectral_radius_below"] < 1.0 < out["spectral_radius_above"]
    # independent of the loop the command builds: forward Euler is the substitution
    # s -> (z - 1)/Ts in C(s) (realisation-free), the plant 1/s^4 is held by python-control's
    # ZOH c2d, and the loop 1 + P_d C_d is closed by control.feedback; its poles must cross the
    # unit circle at the reported Ts (bisection tolerance 1e-6 relative)
    c = make_controller("dob_adrc", 4, 1.0, tuning=tuning_from_paper(4, 12, 1.5, eps=0.3))
    num, den = c.C().num, c.C().den  # beta u / e as polynomials in s
    ts = out["max_stable_sample_time"]

    def in_z(poly, Ts, m):  # Ts^m poly((z - 1)/Ts) as coefficients in z
        out = np.zeros(1)
        for k, a in enumerate(poly):
            j = len(poly) - 1 - k
            term = a * Ts ** (m - j) * np.poly(np.ones(j))
            out = np.polyadd(out, term)
        return out

    def radius(Ts):
        m = max(len(num), len(den)) - 1
        Cd = control.tf(in_z(num, Ts, m), in_z(den, Ts, m), Ts)
        Pd = control.c2d(control.tf([1.0], [1.0, 0, 0, 0, 0]), Ts, "zoh")
        return np.max(np.abs(control.poles(control.feedback(Pd * Cd, 1))))

    assert radius(ts * (1 - 1e-5)) < 1.0 < radius(ts * (1 + 1e-5))


def test_discrete_direct_is_unbounded(capsys):
    assert (
        main(
            [
                "discrete",
                "--order",
                "2",
                "--wn",
                "1",
                "--zeta",
                "1",
                "--eps",
                "0.5",
                "--scheme",
                "roeso_adrc",
                "--discretization",
                "direct",
                "--max-stable-ts",
                "--json",
            ]
        )
        == 0
    )
    out = json.loads(capsys.readouterr().out)
    assert out["max_stable_sample_time"] is None and out["stable_over_whole_scan"] is True
    assert (
        main(
            [
                "discrete",
                "--order",
                "2",
                "--wn",
                "1",
                "--zeta",
                "1",
                "--eps",
                "0.5",
                "--scheme",
                "roeso_adrc",
                "--discretization",
                "tustin",
                "--max-stable-ts",
            ]
        )
        == 0
    )
    assert "stable for every Ts <" in capsys.readouterr().out


def test_bode_sampled_columns(tmp_path, capsys):
    path = tmp_path / "b.csv"
    assert (
        main(
            [
                "bode",
                "--order",
                "4",
                "--wn",
                "1",
                "--zeta",
                "1",
                "--eps",
                "0.2",
                "--omega",
                "0.01,0.1,4000",
                "--sample-time",
                "0.001",
                "--discretization",
                "tustin",
                "--csv",
                str(path),
            ]
        )
        == 0
    )
    rows = list(csv.DictReader(path.open()))
    assert list(rows[0])[:7] == [
        "omega_rad_s",
        "L_dB",
        "one_minus_L_dB",
        "L_one_minus_L_dB",
        "one_minus_L_squared_dB",
        "e_xi_roeso_dB",
        "e_xi_dobadrc_dB",
    ]
    # at low frequency the sampled loop (1 ms, Tustin) matches the continuous eq 8 closely
    for r in rows[:2]:
        assert float(r["e_xi_roeso_sampled_dB"]) == pytest.approx(
            float(r["e_xi_roeso_dB"]), abs=0.01
        )
    # above Nyquist (pi/Ts = 3142 rad/s): an empty cell, said once on stderr
    assert rows[2]["e_xi_dobadrc_sampled_dB"] == "" and rows[2]["e_xi_roeso_sampled_dB"] == ""
    err = capsys.readouterr().err
    assert err.count("Nyquist") == 1 and "3142 rad/s" in err


def test_reproduce_sampled(tmp_path):
    out = tmp_path / "r"
    assert (
        main(
            [
                "reproduce",
                "--out",
                str(out),
                "--no-sweep",
                "--sample-time",
                "0.002",
                "--discretization",
                "euler",
                "--voltage-limit",
                "700,9",
            ]
        )
        == 0
    )
    s = json.loads((out / "summary.json").read_text())
    assert s["scenario"]["sample_time"] == 0.002 and s["scenario"]["voltage_limit"] == [700, 9]
    assert s["nominal"]["dob_adrc"]["sample_time"] == 0.002
    assert s["nominal"]["dob_adrc"]["discretization"] == "euler"
    assert (out / "fig6_sampled.png").stat().st_size > 1000
    st = s["sampled"]["study"]
    assert {r["method"] for r in st["rows"]} == {"zoh", "tustin", "euler", "direct"}
    assert "Sampled-data controllers" in (out / "report.md").read_text()


def test_sweep_sampled(tmp_path):
    out = tmp_path / "s"
    assert (
        main(
            [
                "sweep",
                "--scheme",
                "dob_adrc",
                "--beta-scales",
                "0.8:1.2:2",
                "--sample-time",
                "0.002",
                "--out",
                str(out),
            ]
        )
        == 0
    )
    rows = list(csv.DictReader((out / "sweep.csv").open()))
    assert len(rows) == 2 and all(r["stable"] == "true" for r in rows)
    assert np.isfinite(float(rows[0]["ISE_y1"]))


@pytest.mark.parametrize(
    "argv",
    [
        [
            "discrete",
            "--order",
            "2",
            "--wn",
            "1",
            "--zeta",
            "1",
            "--eps",
            "0.5",
            "--scheme",
            "lqr",
            "--discretization",
            "zoh",
            "--max-stable-ts",
        ],
        ["reproduce", "--out", "X", "--sample-time", "-1"],
        ["reproduce", "--out", "X", "--voltage-limit", "5"],
        ["reproduce", "--out", "X", "--discretization", "bilinear"],
        ["bode", "--order", "2", "--wn", "1", "--zeta", "1", "--eps", "0.5", "--sample-time", "0"],
    ],
)
def test_errors(argv, tmp_path, capsys):
    argv = [str(tmp_path / "x") if a == "X" else a for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
