"""`dobadrc crane info|plot`: JSON contract and errors."""

import json

import numpy as np
import pytest

from dobadrc.cli import main
from dobadrc.plants.crane import CraneParams, input_gains, rest_pose


def test_info_json_keys_and_values(capsys):
    assert main(["crane", "info", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    for key in (
        "M0",
        "K",
        "y1_row",
        "y2_row",
        "beta22",
        "beta11_star",
        "beta22_star",
        "q_final",
        "holding_inputs",
    ):
        assert key in info
    assert np.shape(info["M0"]) == (3, 3) and np.shape(info["K"]) == (3, 3)
    assert set(info["holding_inputs"]) >= {"F", "tau", "E1", "E2"}
    np.testing.assert_allclose(info["q_final"], rest_pose(CraneParams(), 2.5, 2.5))
    assert info["beta22"] == pytest.approx(input_gains(CraneParams())["beta22"])
    # y rows are the rows 1 and 3 of M(0) (eq 24): M + m1 + m2 = 550 kg (Table I)
    assert info["y1_row"][0] == pytest.approx(550.0)


def test_info_text_and_plot(tmp_path, capsys):
    assert main(["crane", "info", "--target", "2.0", "3.0"]) == 0
    assert "rest pose" in capsys.readouterr().out
    out = tmp_path / "c.png"
    assert main(["crane", "plot", "--out", str(out)]) == 0
    assert out.stat().st_size > 1000


@pytest.mark.parametrize(
    "argv",
    [
        ["crane", "info", "--target", "1", "9"],
        ["crane", "info", "--target", "1"],
        ["crane", "plot"],
        ["crane", "plot", "--out", "/nonexistent-dir/c.png"],
        ["crane"],
    ],
)
def test_errors(argv, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_info_values_derived_by_hand_from_table_i(capsys):
    # Independent of CraneParams: Table I typed here, the linear model of SPEC (eq 21-24)
    # written out. q = (x, th1, th2), angles from the vertical, spring k on th2 - th1.
    M, m1, m2, lc1, L1, lc2, k, I1, I2, g = 400, 100, 50, 0.75, 2.0, 0.75, 800, 0.5, 0.3, 9.85
    km, Rm, rt = 3.61, 1.76, 0.25
    M0 = np.array([[M + m1 + m2, m1 * lc1 + m2 * L1, m2 * lc2],
                   [m1 * lc1 + m2 * L1, m1 * lc1**2 + m2 * L1**2 + I1, m2 * L1 * lc2],
                   [m2 * lc2, m2 * L1 * lc2, m2 * lc2**2 + I2]])  # fmt: skip
    K = np.array([[0, 0, 0],
                  [0, k - g * (m1 * lc1 + m2 * L1), -k],
                  [0, -k, k - g * m2 * lc2]])  # fmt: skip
    # y2 = M0[2] q: y2'' = -K[2] q (tau and F do not enter row 3), so
    # y2'''' = -K[2] M0^-1 (B u - K q) and beta22 = -K[2] M0^-1 e_th1 (tau drives th1)
    beta22 = -K[2] @ np.linalg.solve(M0, [0.0, 1.0, 0.0])
    assert main(["crane", "info", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    np.testing.assert_allclose(info["M0"], M0, rtol=1e-15)
    np.testing.assert_allclose(info["K"], K, rtol=1e-15, atol=1e-12)
    np.testing.assert_allclose(info["y1_row"], M0[0], rtol=1e-15)
    np.testing.assert_allclose(info["y2_row"], M0[2], rtol=1e-15)
    assert info["beta22"] == pytest.approx(beta22, rel=1e-12)
    assert info["beta11_star"] == pytest.approx(km / (Rm * rt), rel=1e-15)
    assert info["beta22_star"] == pytest.approx(beta22 * km / Rm, rel=1e-12)
