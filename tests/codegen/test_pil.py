"""Processor-in-the-loop and the ``export-c`` command line (issue 15).

Reference: the same sampled loop with the Python controllers on the same (reference) engine;
the compiled double C does the same operations in the same order, so the ISE agrees to far
below the 1e-9 relative the issue asks."""

from __future__ import annotations

import json
import os
import shutil

import numpy as np
import pytest

from dobadrc.cli import main
from dobadrc.codegen import compare_pil, export_loop_controllers
from dobadrc.experiments.crane import CraneScenario

pytestmark = pytest.mark.skipif(shutil.which("cc") is None and shutil.which("gcc") is None,
                                reason="needs a C compiler")  # fmt: skip


def test_crane_with_compiled_c_controllers_matches_python(tmp_path):
    # 5 ms, voltage and slew limits acting (E2 saturates): the bounds reach the C code
    # through NAME_step_bounded every sample
    sc = CraneScenario(sample_time=5e-3, voltage_limit=(640.0, 8.0), rate_limit=(2e4, 400.0))
    pil, res = compare_pil(sc.to_scenario("dob_adrc"), str(tmp_path / "c"), record=True)
    assert pil["status_c"] == pil["status_python"] == "completed"
    assert pil["max_relative_ISE_difference"] <= 1e-9
    assert np.max(np.abs(res.signals()["E2"])) <= 8.0 + 1e-9
    names = sorted(os.listdir(tmp_path / "c"))
    assert "dobadrc_dob_adrc_y1.c" in names and "dobadrc_dob_adrc_y2.h" in names


def test_export_of_a_continuous_loop_is_refused():
    with pytest.raises(ValueError, match="sample time"):
        export_loop_controllers(CraneScenario().to_scenario("dob_adrc"), "/nonexistent")


def _flags(*extra):
    return ["export-c", "--scheme", "dob_adrc", "--order", "2", "--beta", "20", "--wn", "6",
            "--zeta", "1", "--eps", "0.2", *extra]  # fmt: skip


def test_export_c_command_writes_compilable_files(tmp_path, capsys):
    out = tmp_path / "fw"
    argv = _flags("--sample-time", "0.001", "--discretization", "zoh", "--limit=-12,12",
                  "--rate", "5000", "--name", "motor_ctrl", "--check",
                  "--out", str(out))  # fmt: skip
    assert main(argv) == 0
    msg = capsys.readouterr().out
    assert "compiles cleanly" in msg
    h = (out / "motor_ctrl.h").read_text()
    for text in ("motor_ctrl_step(motor_ctrl_state *s, double e)", "U_MIN = -12.0",
                 "Ts = 0.001 s", "discretisation zoh", "DOBADRC(n=2", "motor_ctrl_init",
                 "motor_ctrl_set_operating_point", "motor_ctrl_step_applied"):  # fmt: skip
        assert text in h, text
    assert main(_flags("--sample-time", "0.001", "--float", "--out", str(out))) == 0
    assert (
        "float dobadrc_ctrl_step(dobadrc_ctrl_state *s, float e)"
        in (out / "dobadrc_ctrl.h").read_text()
    )
    assert "expected float error <=" in capsys.readouterr().out


def test_export_c_of_a_config_channel(tmp_path, capsys):
    cfg = tmp_path / "loop.toml"
    cfg.write_text(
        't_final = 2.0\n[plant]\nkind = "pendulum"\n[[channel]]\nname = "theta"\n'
        'order = 2\nscheme = "leso_adrc"\nbeta = 20.0\nwc = 5.0\nwo = 25.0\n'
        'sample_time = 0.002\ndiscretization = "zoh"\nfeedforward = false\nlimit = 3.0\n'
    )
    out = tmp_path / "c"
    assert main(["export-c", "--config", str(cfg), "--channel", "theta", "--out", str(out)]) == 0
    h = (out / "dobadrc_ctrl.h").read_text()
    assert "LESOADRC(n=2" in h and "Ts = 0.002 s" in h and "U_MIN = -3.0" in h
    capsys.readouterr()
    # processor-in-the-loop through `run`
    assert main(["run", str(cfg), "--out", str(tmp_path / "r"), "--controller-c",
                 str(tmp_path / "pil")]) == 0  # fmt: skip
    summ = json.loads((tmp_path / "r" / "summary.json").read_text())
    assert summ["processor_in_the_loop"]["max_relative_ISE_difference"] <= 1e-9
    assert summ["engine"] == "reference"
    assert "compiled C (double) equals the Python controllers" in capsys.readouterr().out


@pytest.mark.parametrize(
    "argv,text",
    [
        (["export-c", "--scheme", "dob_adrc", "--order", "2", "--beta", "20",
          "--sample-time", "0.01"], "needs a tuning"),
        (_flags("--sample-time", "0"), "--sample-time must be"),
        (_flags("--sample-time=-1e-3"), "--sample-time must be"),
        (_flags(), "--sample-time is required"),
        (_flags("--sample-time", "0.01", "--name", "3motor"), "C identifier"),
        (_flags("--sample-time", "0.01", "--name", "int"), "keyword"),
        (_flags("--sample-time", "0.01", "--limit", "5,-5"), "LO < HI"),
        (_flags("--sample-time", "0.01", "--rate", "-1"), "--rate must be > 0"),
    ],
)  # fmt: skip
def test_export_c_bad_input_is_one_line_and_writes_nothing(tmp_path, capsys, argv, text):
    out = tmp_path / "fw"
    try:
        code = main([*argv, "--out", str(out)])
    except SystemExit as exc:  # argparse's own errors
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 or "usage" in err[0] and len(err) == 2
    assert text in err[-1]
    assert not out.exists()


def test_export_c_unwritable_folder(tmp_path, capsys):
    # a folder below a regular file cannot be created, root or not
    (tmp_path / "file").write_text("")
    assert main(_flags("--sample-time", "0.01", "--out", str(tmp_path / "file" / "x"))) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("dobadrc: error:")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]


def test_processor_in_the_loop_needs_a_sample_time(tmp_path, capsys):
    out = tmp_path / "r"
    assert main(["reproduce", "--out", str(out), "--controller-c", str(tmp_path / "c")]) == 2
    assert "--sample-time" in capsys.readouterr().err
    assert not out.exists() and not (tmp_path / "c").exists()
