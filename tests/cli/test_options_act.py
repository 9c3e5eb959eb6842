"""Every command-line option either acts on the plant it is given or is refused in one line.

Independent reference for the acting cases: the same sweep with the option written into
the config instead (two forms of one run give the same rows)."""

import csv

import pytest

from dobadrc.cli import main

from ..configs import CHAIN as TUNING
from ..configs import PENDULUM

CHAIN = [*TUNING, "--scheme", "dob_adrc"]


@pytest.fixture
def cfg(tmp_path):
    p = tmp_path / "pend.toml"
    p.write_text(PENDULUM)
    return str(p)


REFUSED = [
    (["sweep", "--config", "CFG", "--voltage-limit", "1,1"], "--voltage-limit acts on the crane"),
    (["sweep", "--config", "CFG", "--rate-limit", "1,1"], "--rate-limit acts on the crane"),
    (["sweep", "--config", "CFG", "--disturbance", "none"], "--disturbance acts on the crane"),
    (["sweep", "--config", "CFG", "--delay"], "--delay acts on sampled channels"),
    (["sweep", "--config", "CFG", "--discretization", "zoh"], "acts on sampled channels"),
    (["sweep", "--config", "CFG", "--observer-input", "command"], "acts on sampled channels"),
    (["robust", *CHAIN, "--discretization", "zoh"], "--discretization acts on --sample-time"),
    (["robust", *CHAIN, "--spread", "0.1"], "--spread acts on a plant"),
    (["robust", *CHAIN, "--samples", "10"], "--samples acts on a plant"),
    (["robust", "--crane", "--samples", "100"], "--samples acts on the robust set"),
    (["robust", "--config", "CFG", "--sample-time", "0.01"], "acts on the nominal chain"),
    (["robust", "--config", "CFG", "--wn", "3"], "--wn acts on the nominal chain"),
    (["bode", *CHAIN[:-2], "--discretization", "zoh"], "--discretization acts on --sample-time"),
    (["run", "CFG", "--c-float"], "--c-float acts on --controller-c"),
    (["robust", *CHAIN, "--beta", "1", "--beta", "2"], "--beta given twice"),
    (
        ["sweep", "--config", "CFG", "--sample-time", "0.01", "--sample-time", "0.02"],
        "--sample-time given twice",
    ),
]


@pytest.mark.parametrize(("argv", "message"), REFUSED, ids=lambda a: " ".join(a)[:60])
def test_an_option_that_would_not_act_is_refused_in_one_line(argv, message, cfg, tmp_path,
                                                              capsys):  # fmt: skip
    argv = [cfg if a == "CFG" else a for a in argv]
    if argv[0] in ("sweep", "run"):
        argv += ["--out", str(tmp_path / "o")]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0], err
    assert not (tmp_path / "o" / "sweep.csv").exists()


def _ise(path):
    return [r["ISE_th"] for r in csv.DictReader(open(path))]


def test_sampling_options_act_on_every_channel_of_a_config(tmp_path, cfg):
    def sweep(config, extra, out):
        argv = ["sweep", "--config", config, "--beta-scales", "0.9:1.1:2", "--workers", "1",
                "--out", str(tmp_path / out), *extra]  # fmt: skip
        assert main(argv) == 0
        return _ise(tmp_path / out / "sweep.csv")

    cont = sweep(cfg, [], "c")
    flags = sweep(cfg, ["--sample-time", "0.02", "--discretization", "zoh", "--delay"], "f")
    inline = tmp_path / "sampled.toml"
    inline.write_text(PENDULUM.replace("eps = 0.25", 'eps = 0.25\nsample_time = 0.02\n'
                                       'discretization = "zoh"\ndelay = true'))  # fmt: skip
    assert flags == sweep(str(inline), [], "i")  # the flag and the config: one run
    assert flags != cont
