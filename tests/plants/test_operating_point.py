"""``[plant.operating_point]``: the rest state a config gives for linearising the loop.

Independent reference: the holding rest state solved for (``scipy.optimize.root`` on
``f = 0``, the outputs at the references' ends: the quadrotor's hover, thrust ``m g``), which
a config without the key uses; with the key at that state the margins are the same numbers,
and the analytic hover thrust ``m g = 12.753 N`` is what ``robust`` reports.  A point where
``f`` does not vanish, or of the wrong size, is refused with one line.
"""

import json

import pytest

from dobadrc.cli import main
from dobadrc.config import load_config

from ..configs import QUAD_PY, QUAD_TOML

M, G = 1.3, 9.81


def _config(tmp_path, op=""):
    (tmp_path / "quad.py").write_text(QUAD_PY)
    text = QUAD_TOML.replace("[plant.params]", op + "[plant.params]")
    (tmp_path / "q.toml").write_text(text)
    return str(tmp_path / "q.toml")


def _robust(path, capsys):
    assert main(["robust", "--config", path, "--margins", "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_the_given_operating_point_is_the_one_linearised_at(tmp_path, capsys):
    solved = _robust(_config(tmp_path), capsys)
    assert solved["operating_point"]["how"] == "solved for the holding inputs"
    assert solved["operating_point"]["holding_inputs"] == [pytest.approx(M * G, rel=1e-9)]
    given = _robust(_config(tmp_path, f"operating_point = {{ x = [1.0, 0.0], u = [{M * G!r}] }}\n"),
                    capsys)  # fmt: skip
    assert given["operating_point"]["how"] == "the plant's equilibrium"
    assert given["operating_point"]["holding_inputs"] == [pytest.approx(M * G, rel=1e-12)]
    for key in ("phase_margin_deg", "gain_margin_lower", "disk_margin"):
        a, b = solved["channel_margins"]["z"][key], given["channel_margins"]["z"][key]
        assert a == pytest.approx(b, rel=1e-9), key


@pytest.mark.parametrize(
    ("op", "message"),
    [
        ("{ x = [1.0, 0.0], u = [10.0] }", "plant.operating_point: is not a rest state"),
        ("{ x = [1.0], u = [12.753] }", "plant.operating_point.x: needs 2 numbers (got 1)"),
        ("{ x = [1.0, 0.0] }", "plant.operating_point.u: missing"),
        ("{ x = [1.0, 0.0], u = [12.753], t = 0 }", "plant.operating_point.t: unknown key"),
    ],
)
def test_an_operating_point_that_is_not_one_is_refused(tmp_path, op, message):
    with pytest.raises(ValueError) as info:
        load_config(_config(tmp_path, f"operating_point = {op}\n"))
    assert message in str(info.value) and "\n" not in str(info.value)
