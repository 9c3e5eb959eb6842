"""`dobadrc bode`: CSV contract, table, PNG and one-line errors with exit status 2."""

import subprocess
import sys

import numpy as np
import pytest
import sympy as sp

from dobadrc.cli import main
from dobadrc.cli._analysis import BODE_COLUMNS
from dobadrc.design import tuning_from_paper
from tests.csv_readback import assert_reads_back
from tests.design.test_sympy_derivation import sympy_roeso_C


def test_csv_columns_and_values(tmp_path):
    path = tmp_path / "b.csv"
    rc = main(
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
            "0.01,0.1,1",
            "--csv",
            str(path),
        ]
    )
    assert rc == 0
    rows = assert_reads_back(path)  # csv and pandas agree
    assert (
        tuple(rows[0].keys())
        == BODE_COLUMNS
        == (
            "omega_rad_s",
            "L_dB",
            "one_minus_L_dB",
            "L_one_minus_L_dB",
            "one_minus_L_squared_dB",
            "e_xi_roeso_dB",
            "e_xi_dobadrc_dB",
        )
    )
    assert [float(r["omega_rad_s"]) for r in rows] == [0.01, 0.1, 1.0]
    # independent of the code the command calls: L = lambda_0 / p_o with p_o = (s^2 + 2 w s
    # + w^2)^2, w = wn / eps = 5 (SPEC eq 16-17); e/xi = 1/(s^4 + C(s)) with C(s) from the
    # sympy derivation of eq 3 and 7 (tests/design/test_sympy_derivation.py), and
    # e/xi_DOB = (1 - L) e/xi (eq 15)
    t = tuning_from_paper(4, 1, 1, eps=0.2)
    C_sym, s_sym = sympy_roeso_C(4, [sp.nsimplify(v) for v in t.lambdas],
                                 [sp.nsimplify(v) for v in t.gammas])  # fmt: skip
    C = sp.lambdify(s_sym, C_sym, "numpy")
    s = 1j * np.array([0.01, 0.1, 1.0])
    L = 625.0 / (s**2 + 10.0 * s + 25.0) ** 2
    S = 1.0 / (s**4 + C(s))
    db = {"L_dB": L, "one_minus_L_dB": 1 - L, "L_one_minus_L_dB": L * (1 - L),
          "one_minus_L_squared_dB": (1 - L) ** 2, "e_xi_roeso_dB": S,
          "e_xi_dobadrc_dB": (1 - L) * S}  # fmt: skip
    for col, h in db.items():
        np.testing.assert_allclose([float(r[col]) for r in rows], 20 * np.log10(np.abs(h)),
                                   rtol=1e-9, atol=1e-9, err_msg=col)  # fmt: skip


def test_grid_png_and_table(tmp_path, capsys):
    png = tmp_path / "f.png"
    csvp = tmp_path / "f.csv"
    assert (
        main(
            [
                "bode",
                "--order",
                "2",
                "--wn",
                "2",
                "--zeta",
                "0.7",
                "--eps",
                "0.5",
                "--eps-on",
                "controller",
                "--wmin",
                "0.1",
                "--wmax",
                "10",
                "--points",
                "7",
                "--csv",
                str(csvp),
                "--png",
                str(png),
            ]
        )
        == 0
    )
    assert png.stat().st_size > 1000
    assert len(csvp.read_text().splitlines()) == 8
    assert (
        main(["bode", "--order", "1", "--wn", "1", "--zeta", "1", "--eps", "0.5", "--points", "3"])
        == 0
    )
    out = capsys.readouterr().out
    assert "omega[rad/s]" in out and len(out.splitlines()) == 5


@pytest.mark.parametrize(
    "argv",
    [
        ["bode", "--order", "0", "--wn", "1", "--zeta", "1", "--eps", "0.2"],
        ["bode", "--order", "x", "--wn", "1", "--zeta", "1", "--eps", "0.2"],
        ["bode", "--order", "2", "--wn", "-1", "--zeta", "1", "--eps", "0.2"],
        ["bode", "--order", "2", "--wn", "1", "--zeta", "0", "--eps", "0.2"],
        ["bode", "--order", "2", "--wn", "1", "--zeta", "1", "--eps", "1.5"],
        ["bode", "--order", "2", "--wn", "nan", "--zeta", "1", "--eps", "0.2"],
        ["bode", "--order", "2", "--wn", "1", "--zeta", "1", "--eps", "0.2", "--eps-on", "x"],
        ["bode", "--order", "2", "--wn", "1", "--zeta", "1", "--eps", "0.2", "--omega", "a,b"],
        ["bode", "--order", "2", "--wn", "1", "--zeta", "1", "--eps", "0.2", "--omega", "-1"],
        [
            "bode",
            "--order",
            "2",
            "--wn",
            "1",
            "--zeta",
            "1",
            "--eps",
            "0.2",
            "--wmin",
            "5",
            "--wmax",
            "1",
        ],
        ["bode", "--order", "2", "--wn", "1", "--zeta", "1", "--eps", "0.2", "--points", "1"],
        [
            "bode",
            "--order",
            "2",
            "--wn",
            "1",
            "--zeta",
            "1",
            "--eps",
            "0.2",
            "--csv",
            "/nonexistent-dir/x.csv",
        ],
        ["bode", "--order", "2"],
        ["nosuchcommand"],
        [],
    ],
)
def test_bad_input_one_line_exit_2(argv, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert err.startswith("dobadrc")


def test_module_entry_point_subprocess():
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "dobadrc",
            "bode",
            "--order",
            "2",
            "--wn",
            "1",
            "--zeta",
            "1",
            "--eps",
            "2",
        ],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2 and "eps" in r.stderr and "Traceback" not in r.stderr
