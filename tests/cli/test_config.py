"""``dobadrc config show|upgrade``: the crane preset in the one config format, and old crane
scenario files rewritten into it (read for one release, with a note saying how to rewrite)."""

import pytest

from dobadrc._toml import read_toml
from dobadrc.cli import main
from dobadrc.config import load_config, preset_names, preset_path
from dobadrc.experiments.crane import CraneScenario, crane_config, load_scenario, simulate_crane
from dobadrc.simulation import simulate


def test_the_crane_preset_is_the_crane_experiment_as_a_config():
    # the shipped file against the experiment's own translation (no drift between them)
    assert preset_names() == ("crane",)
    assert read_toml(str(preset_path("crane"))) == crane_config(CraneScenario())


def test_running_the_preset_is_the_crane_experiment(capsys, tmp_path):
    # independent path: the experiment's own scenario object on the same engine (to the bit)
    assert main(["config", "show", "crane"]) == 0
    (tmp_path / "crane.toml").write_text(capsys.readouterr().out)
    got = simulate(load_config(str(tmp_path / "crane.toml")), record=False)
    want = simulate_crane(CraneScenario(), "dob_adrc", record=False)
    assert (got.ISE("y1"), got.ISE("y2")) == (want.ISE("y1"), want.ISE("y2"))
    assert f"{got.ISE('y1'):.6g}" == "0.0031831"  # docs/guide/crane.rst, force injection


def test_an_old_crane_file_upgrades_to_the_same_run(capsys, tmp_path):
    old = tmp_path / "old.toml"
    old.write_text('disturbance = "none"\n[y1]\nwn = 5.0\n[y2]\neps = 0.25\n')
    assert main(["config", "upgrade", str(old), "--scheme", "roeso_adrc"]) == 0
    new = tmp_path / "new.toml"
    new.write_text(capsys.readouterr().out)
    data = read_toml(str(new))
    assert data["plant"]["kind"] == "crane" and data["disturbance"] == []
    assert [c["wn"] for c in data["channel"]] == [5.0, 12.0]
    got = simulate(load_config(str(new)), record=False)
    want = simulate_crane(load_scenario(str(old)), "roeso_adrc", record=False)
    assert got.ISE("y1") == pytest.approx(want.ISE("y1"), rel=1e-12)
    assert got.ISE("y2") == pytest.approx(want.ISE("y2"), rel=1e-12)


@pytest.mark.parametrize(
    ("argv", "msg"),
    [
        (["config", "show", "nope"], "unknown preset 'nope' (known: crane)"),
        (["config", "upgrade", "NEW"], "is already in the config format"),
        (["config", "upgrade", "BAD"], "inductance"),
    ],
)
def test_config_refusals_are_one_line(capsys, tmp_path, argv, msg):
    (tmp_path / "new.toml").write_text(preset_path("crane").read_text())
    (tmp_path / "bad.toml").write_text("motor_inductance = 0.01\n")
    argv = [{"NEW": str(tmp_path / "new.toml"), "BAD": str(tmp_path / "bad.toml")}.get(a, a)
            for a in argv]  # fmt: skip
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and msg in err[0], err


def test_commands_reading_an_old_file_say_once_how_to_rewrite_it(capsys, tmp_path):
    old = tmp_path / "old.toml"
    old.write_text("[y1]\nwn = 5.0\n")
    out = tmp_path / "c"
    assert main(["export-c", "--config", str(old), "--channel", "y1", "--sample-time", "0.001",
                 "--out", str(out)]) == 0  # fmt: skip
    err = capsys.readouterr().err
    assert err.count("is a crane scenario file, the old format") == 1
    assert f"dobadrc config upgrade {old} > NEW.toml" in err


def test_reproduce_reads_the_crane_preset_and_an_edited_one(tmp_path):
    # the inverse of the experiment's translation: the preset is CraneScenario() itself, and an
    # edited one (another target, sampled, voltage limits, another tuning) is that scenario
    from dobadrc.experiments.crane import crane_scenario_from_config

    sc, scheme = crane_scenario_from_config(read_toml(str(preset_path("crane"))))
    assert (sc, scheme) == (CraneScenario(), "dob_adrc")
    from dobadrc.experiments.crane import ChannelTuning

    want = CraneScenario(target=(2.0, 2.2), disturbance="voltage", sample_time=0.002,
                         voltage_limit=(700.0, 9.0), y1=ChannelTuning(5.0, 1.0, 0.2))  # fmt: skip
    got, scheme = crane_scenario_from_config(crane_config(want, "roeso_adrc"))
    assert scheme == "roeso_adrc"
    assert got.target == pytest.approx(want.target, abs=1e-9)
    assert got.replace(target=want.target) == want


def test_reproduce_refuses_a_config_that_is_not_the_experiment(tmp_path, capsys):
    data = preset_path("crane").read_text().replace("t0 = 1.0", "t0 = 1.5", 1)  # y1 only
    (tmp_path / "odd.toml").write_text(data)
    assert main(["reproduce", "--config", str(tmp_path / "odd.toml"), "--out",
                 str(tmp_path / "o"), "--no-sweep"]) == 2  # fmt: skip
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not the crane experiment (it differs at channel[1]" in err[0], err
    assert not (tmp_path / "o").exists()
