"""Settings and names that cannot give a meaningful number are refused in one line; the
numbers a run reports are ones that can be (an ISE is never negative; an aborted run has no
ISE to rank).

Independent references: the definitions (an integral of a square is >= 0; C99 7.1.3
reserves identifiers that begin with an underscore at file scope; TOML's ``true`` is not a
number), and the same run at a tight tolerance."""

import csv

import pytest

from dobadrc import Channel
from dobadrc.cli import main
from dobadrc.config import load_config
from dobadrc.simulation import simulate

from ..configs import CHAIN, PENDULUM
from ..configs import LTI_TOML as LTI

CONFIGS = [
    (PENDULUM + "[solver]\nrtol = 0.1\n", "solver rtol must be a number in [1e-14, 0.001]"),
    (PENDULUM + "[solver]\natol = 1.0\n", "solver atol must be a number in"),
    (PENDULUM.replace("order = 2", "order = 25"), "must be <= 20"),
    (LTI.replace("[-1.0, -0.5]", "[true, -0.5]"), "plant.A[1][0]"),
    (
        PENDULUM.replace(
            'kind = "pendulum"', 'kind = "python"\nmodule = "builtins"\nrhs = "abs"\noutput = "abs"'
        ),
        "standard library",
    ),  # fmt: skip
]


@pytest.mark.parametrize(("text", "message"), CONFIGS, ids=lambda v: str(v)[-30:])
def test_a_config_that_cannot_give_a_number_is_refused(text, message, tmp_path, capsys):
    cfg = tmp_path / "c.toml"
    cfg.write_text(text)
    assert main(["run", str(cfg), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0], err


@pytest.mark.parametrize("order", [2.9, 21, 0, True])
def test_a_channel_order_is_an_integer_of_1_to_20(order):
    with pytest.raises(ValueError, match="order"):
        Channel(order=order, scheme="dob_adrc", beta=1.0, tuning=(1.0, 1.0, 0.2))
    assert Channel(order=2.0, scheme="dob_adrc", beta=1.0, tuning=(1.0, 1.0, 0.2)).order == 2


COMMANDS = [
    (
        [
            "export-c",
            "--scheme",
            "dob_adrc",
            *CHAIN,
            "--beta",
            "1",
            "--sample-time",
            "0.01",
            "--name",
            "_",
            "--out",
            "OUT",
        ],
        "starting with a letter",
    ),
    (
        [
            "export-c",
            "--scheme",
            "dob_adrc",
            *CHAIN,
            "--beta",
            "1",
            "--sample-time",
            "0.01",
            "--name",
            "_ctl",
            "--out",
            "OUT",
        ],
        "starting with a letter",
    ),
    (["robust", "--crane", "--spread", "0.1", "--samples", "100000000"], "limit 2,000,000"),
    (["tune", "--config", "CFG", "--out", "OUT", "--samples", "100000000"], "limit 2,000,000"),
]


@pytest.mark.parametrize(("argv", "message"), COMMANDS, ids=lambda v: " ".join(v)[-40:])
def test_a_command_that_cannot_give_a_number_is_refused(argv, message, tmp_path, capsys):
    cfg = tmp_path / "c.toml"
    cfg.write_text(PENDULUM)
    argv = [{"CFG": str(cfg), "OUT": str(tmp_path / "o")}.get(a, a) for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0], err
    assert not (tmp_path / "o").exists() or not list((tmp_path / "o").glob("*.c"))


def test_an_ise_is_never_negative_and_right_at_the_loosest_tolerance(tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text(PENDULUM)
    sc = load_config(str(cfg))
    ref = simulate(sc, "fast", False, rtol=1e-12, atol=1e-14).ISE("th")
    for engine in ("fast", "reference"):
        loose = simulate(sc, engine, False, rtol=1e-3, atol=1e-3).ISE("th")
        assert loose >= 0.0 and loose == pytest.approx(ref, rel=0.05)


def test_an_aborted_run_is_not_ranked(tmp_path, capsys):
    cfg = tmp_path / "c.toml"
    cfg.write_text(PENDULUM + "[solver]\nmax_steps = 5\n")  # every run stops after 5 steps
    argv = ["sweep", "--config", str(cfg), "--beta-scales", "1", "--out", str(tmp_path / "o"),
            "--workers", "1"]  # fmt: skip
    assert main(argv) == 0
    rows = list(csv.DictReader(open(tmp_path / "o" / "sweep.csv")))
    assert rows and all(r["status"] != "completed" for r in rows)
    assert all(float(r["ISE_th"]) >= 0 and r["tracked"] == "false" for r in rows)  # to t_end
    out = capsys.readouterr().out
    assert "median" not in out and "0 tracked, 0 linearly stable" in out  # nothing ranked
