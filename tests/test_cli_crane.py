"""`dobadrc crane info|plot`: JSON contract and errors."""

import json

import numpy as np
import pytest

from dobadrc.cli import main
from dobadrc.plants import CraneParams, input_gains, rest_pose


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
