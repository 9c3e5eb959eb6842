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


#: thrust k u^2 (a rotor speed input): the loop's input gain 2 k u / m depends on the hover
ROTOR_PY = QUAD_PY.replace("u[0] / p[0] - p[1]", "p[2] * u[0] ** 2 / p[0] - p[1]")
K = 0.5


def test_at_other_parameters_the_rest_state_is_solved_for(tmp_path, capsys):
    # a robust set over the mass: another mass needs another hover input, and with thrust
    # k u^2 another input gain, so the given point (checked at the file's mass) must not be
    # used there; independent reference: the same set without the key, where every sample's
    # rest state is solved for (the control, the point used everywhere, differs)
    (tmp_path / "quad.py").write_text(ROTOR_PY)
    base = QUAD_TOML.replace("g = 9.81", f"g = 9.81\nk = {K}").replace("beta = 0.769", "beta = 3.9")
    hover = (M * G / K) ** 0.5
    op = f"operating_point = {{ x = [1.0, 0.0], u = [{hover!r}] }}\n"
    argv = ["--spread", "0.2", "--samples", "16", "--params", "m", "--json"]
    out = {}
    for name, text in (
        ("solved", base),
        ("given", base.replace("[plant.params]", op + "[plant.params]")),
    ):
        (tmp_path / f"{name}.toml").write_text(text)
        assert main(["robust", "--config", str(tmp_path / f"{name}.toml"), *argv]) == 0
        out[name] = json.loads(capsys.readouterr().out)
    assert out["given"]["operating_point"]["how"] == "the plant's equilibrium"
    assert out["given"]["stable_fraction"] == out["solved"]["stable_fraction"]
    assert out["given"]["worst"]["abscissa"] == pytest.approx(
        out["solved"]["worst"]["abscissa"], rel=1e-9
    )
