"""The ``tracked`` verdict beside the small-signal ``stable``.

Independent references: the weight of each plant against its thrust limit (a quadrotor whose
weight ``m g`` exceeds the 14 N it can give cannot hover: it falls, whatever its
linearisation says); the verdict's definition applied here to the fully recorded signals
(``|y - r|`` over the last 10 % of the run against 2 % of ``|r(T) - y(0)|``)."""

import csv

import numpy as np
import pytest

from dobadrc.cli import main
from dobadrc.config import load_config
from dobadrc.simulation import simulate

from ..configs import QUAD_PY as QUAD
from ..configs import QUAD_TOML as CONFIG


@pytest.fixture
def quad(tmp_path):
    (tmp_path / "quad.py").write_text(QUAD)
    (tmp_path / "q.toml").write_text(CONFIG)
    return tmp_path


def test_a_quadrotor_that_cannot_hover_is_not_tracked(quad, capsys):
    out = quad / "mc"
    argv = ["sweep", "--config", str(quad / "q.toml"), "--scheme", "dob_adrc", "--beta-scales",
            "1", "--monte-carlo", "100", "--spread", "0.2", "--mc-params", "m",
            "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    text = capsys.readouterr().out
    rows = list(csv.DictReader(open(out / "sweep.csv")))
    weight = np.array([float(r["m"]) * 9.81 for r in rows])
    tracked = np.array([r["tracked"] == "true" for r in rows])
    stable = np.array([r["stable"] == "true" for r in rows])
    falls = weight > 14.0
    assert 15 <= falls.sum() <= 45  # +-20 % of 1.3 kg: m > 1.427 kg for about 25 % of them
    assert not np.any(tracked[falls])  # every plant that cannot hover
    assert np.all(tracked[weight < 13.5])  # 3.5 % thrust headroom and more: tracks
    assert np.all(stable)  # what the small-signal verdict says of all of them
    assert f"100 runs: {tracked.sum()} tracked, 100 linearly stable at the final state" in text


@pytest.mark.parametrize("engine", ["fast", "reference"])
@pytest.mark.parametrize("m", [1.3, 1.5])
def test_the_verdict_is_its_definition_on_the_recorded_signals(quad, engine, m):
    sc = load_config(str(quad / "q.toml"))
    sc = sc.replace(params={"m": m})
    full = simulate(sc, engine, True)
    sig = full.signals()
    t, e = sig["t"], sig["z.y"] - sig["z.r"]
    tail = t >= 0.9 * sc.t_final
    band = 0.02 * abs(1.0 - 0.0)  # r(T) = 1, y(0) = 0
    worst = float(np.max(np.abs(e[tail])))
    assert full.tracked == (worst <= band) == (m * 9.81 < 14.0)
    fast = simulate(sc, engine, False)  # not recorded: the tail alone is
    d = fast.tracking()["z"]
    assert d["band"] == pytest.approx(band, rel=1e-12)
    assert d["tail_max_error"] == pytest.approx(worst, rel=1e-9, abs=1e-12)
    assert fast.tracked == full.tracked and fast.ISE("z") == full.ISE("z")


def test_a_band_given_in_the_config_is_used(quad):
    worst = simulate(load_config(str(quad / "q.toml")), "fast", False).tracking()["z"]
    band = worst["tail_max_error"] / 2  # half the run's own worst tail error: not tracked
    (quad / "b.toml").write_text(
        CONFIG.replace("limit = [0.0, 14.0]", f"limit = [0.0, 14.0]\ntracking_band = {band!r}")
    )
    r = simulate(load_config(str(quad / "b.toml")), "fast", False)
    assert r.tracking()["z"]["band"] == band and not r.tracked and r.stable
