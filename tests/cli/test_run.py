"""`dobadrc run`: bad configs give one line naming the field, exit 2, and write nothing."""

import pytest

from dobadrc.cli import main
from tests.configs import PENDULUM

GOOD = PENDULUM  # tests/configs.py


def test_builtin_plant_config_runs(tmp_path, capsys):
    cfg = tmp_path / "c.toml"
    cfg.write_text(GOOD)
    assert main(["run", str(cfg), "--out", str(tmp_path / "o"), "--scheme", "roeso_adrc"]) == 0
    assert "engine fast" in capsys.readouterr().out


@pytest.mark.parametrize(
    "edit, field",
    [
        (("order = 2", "order = 2\ncolour = 1"), "channel[0].colour"),
        (("wn = 4.0", 'wn = "fast"'), "channel[0].wn"),
        (("eps = 0.25", "eps = 1.5"), "channel[0]"),
        (("input = 0", "input = 7"), "input 7 out of range"),
        (("output = 0", "output = 3"), "output 3 out of range"),
        (('kind = "pendulum"', 'kind = "rocket"'), "plant.kind"),
        (('kind = "pendulum"', 'kind = "pendulum"\n[plant.params]\nmass = 1.0'), "plant.params"),
        (('kind = "constant"', 'kind = "ramp"'), "channel[0].reference.kind"),
        (("t_final = 2.0", "t_final = -1.0"), "t_final"),
        (("t_final = 2.0", "t_final = 2.0\nsolver = 3"), "solver"),
        (('kind = "pendulum"', 'kind = "python"\nfile = "nope.py"\nrhs = "f"\noutput = "h"'),
         "plant.file"),
        (("order = 2", "order = 2\nsample_time = 0.01\nlimit = -1.0"), "channel[0].limit"),
        (("eps = 0.25", "eps = 0.25\nwc = 3.0\nwo = 9.0"), "not both"),
        (("wn = 4.0\nzeta = 1.0\neps = 0.25", "wc = 3.0"), "channel[0].wo: missing"),
        (("wn = 4.0\nzeta = 1.0\neps = 0.25", 'wc = 3.0\nwo = 0.0\nscheme = "leso_adrc"'),
         "channel[0].wo"),
        (("order = 2", 'order = 2\nscheme = "mpc"'), "channel[0]"),
    ],
)  # fmt: skip
def test_bad_config_one_line_exit_2_nothing_written(tmp_path, capsys, edit, field):
    cfg = tmp_path / "c.toml"
    cfg.write_text(GOOD.replace(*edit, 1))
    out = tmp_path / "o"
    assert main(["run", str(cfg), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert field in err
    assert not out.exists()


def test_user_function_with_wrong_shape(tmp_path, capsys):
    (tmp_path / "p.py").write_text(
        "import numpy as np\n"
        "def f(t, x, u, p):\n    return np.zeros(3)\n"
        "def h(t, x, u, p):\n    return np.array([x[0]])\n"
    )
    cfg = tmp_path / "c.toml"
    cfg.write_text(
        GOOD.replace(
            'kind = "pendulum"',
            'kind = "python"\nfile = "p.py"\nrhs = "f"\noutput = "h"\nx0 = [0.0, 0.0]',
        )  # fmt: skip
    )
    assert main(["run", str(cfg), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "plant.rhs" in err and "shape" in err and not (tmp_path / "o").exists()


def test_leso_with_gao_bandwidths_runs_the_design_it_names(tmp_path):
    import json

    from dobadrc import (
        LESOADRC,
        Channel,
        ConstantReference,
        LESOTuning,
        Scenario,
        pendulum,
        simulate,
    )

    cfg = tmp_path / "c.toml"
    cfg.write_text(GOOD.replace("wn = 4.0\nzeta = 1.0\neps = 0.25",
                                'wc = 3.0\nwo = 12.0\nscheme = "leso_adrc"'))  # fmt: skip
    assert main(["run", str(cfg), "--out", str(tmp_path / "o")]) == 0
    got = json.loads((tmp_path / "o" / "summary.json").read_text())
    # the same loop built in Python from the documented meaning of wc, wo
    c = LESOADRC(2, 4.0, LESOTuning.from_bandwidths(2, 3.0, 12.0))
    ch = Channel(0, 0, controller=c, reference=ConstantReference(0.2))
    ref = simulate(Scenario(pendulum(), [ch], t_final=2.0))
    assert got["channels"]["th"]["ISE"] == pytest.approx(ref.ISE(0), rel=1e-12)


def test_the_run_folder_holds_the_complete_config_that_repeats_it(tmp_path, capsys, monkeypatch):
    # a Python-file plant (relative path), a sampled channel with a default discretisation and
    # --scheme: DIR/config.toml, run from another folder, is the same run to the last bit
    import json
    import os

    from dobadrc._toml import read_toml

    src = tmp_path / "src"
    src.mkdir()
    (src / "plant.py").write_text(
        "import numpy as np\n"
        "def f(t, x, u, p):\n    return np.array([x[1], (u[0] - p[1] * x[1]) / p[0]])\n"
        "def h(t, x, u, p):\n    return np.array([x[0]])\n"
    )
    (src / "loop.toml").write_text(
        't_final = 2.0\n[plant]\nkind = "python"\nfile = "plant.py"\nrhs = "f"\noutput = "h"\n'
        "x0 = [0.0, 0.0]\n[plant.params]\nJ = 0.2\nb = 0.05\n[[channel]]\noutput = 0\n"
        "input = 0\norder = 2\nbeta = 5.0\nwn = 4.0\nzeta = 1.0\neps = 0.25\n"
        'sample_time = 0.01\n[channel.reference]\nkind = "constant"\nvalue = 0.3\n'
    )
    first, again = tmp_path / "first", tmp_path / "again"
    assert main(["run", str(src / "loop.toml"), "--out", str(first), "--scheme", "roeso_adrc"]) == 0
    summary = json.loads((first / "summary.json").read_text())
    written = read_toml(str(first / "config.toml"))
    assert summary["config"] == written
    ch = written["channel"][0]
    assert (ch["scheme"], ch["sample_time"], ch["discretization"]) == ("roeso_adrc", 0.01, "tustin")
    assert written["solver"]["rtol"] == 1e-8 and os.path.isabs(written["plant"]["file"])
    monkeypatch.chdir(tmp_path)  # another working folder: the rerun must not depend on it
    assert main(["run", str(first / "config.toml"), "--out", str(again)]) == 0
    assert (again / "signals.csv").read_bytes() == (first / "signals.csv").read_bytes()
    capsys.readouterr()


def test_a_sweep_summary_holds_the_complete_config_of_its_base(tmp_path, capsys):
    # sweep --config on summary.json's resolved_config (written back as TOML) is the same
    # sweep: sweep.csv identical but for the wall-clock column
    import csv
    import json

    from dobadrc._toml import dumps

    (tmp_path / "loop.toml").write_text(
        't_final = 1.0\n[plant]\nkind = "chain"\norder = 2\n[plant.params]\nbeta = 2.0\n'
        "[[channel]]\norder = 2\nbeta = 2.0\nwn = 4.0\nzeta = 1.0\neps = 0.25\n"
        'sample_time = 0.01\n[channel.reference]\nkind = "constant"\nvalue = 0.3\n'
    )
    sweep = ["--scheme", "dob_adrc", "--beta-scales", "0.5:2:4"]
    assert main(["sweep", "--config", str(tmp_path / "loop.toml"), *sweep,
                 "--out", str(tmp_path / "a")]) == 0  # fmt: skip
    resolved = json.loads((tmp_path / "a" / "summary.json").read_text())["resolved_config"]
    assert resolved["channel"][0]["discretization"] == "tustin"  # a default, written out
    (tmp_path / "again.toml").write_text(dumps(resolved))
    assert main(["sweep", "--config", str(tmp_path / "again.toml"), *sweep,
                 "--out", str(tmp_path / "b")]) == 0  # fmt: skip

    def rows(d):
        with open(tmp_path / d / "sweep.csv", newline="") as fh:
            return [{k: v for k, v in r.items() if "time" not in k} for r in csv.DictReader(fh)]

    assert rows("a") == rows("b") and len(rows("a")) == 4
    capsys.readouterr()


def test_no_plot_imports_no_plotting_library_and_leaves_no_old_figure(tmp_path):
    # a child process, so that nothing this test session imported counts; the control is the
    # same run with its figure, which does import matplotlib
    import subprocess
    import sys

    cfg = tmp_path / "crane.toml"
    show = [sys.executable, "-m", "dobadrc", "config", "show", "crane"]
    cfg.write_text(subprocess.run(show, capture_output=True, text=True, check=True).stdout)
    out = tmp_path / "out"
    out.mkdir()
    (out / "run.png").write_bytes(b"an earlier run's figure")
    probe = ("import sys\nfrom dobadrc.cli import main\n"
             "assert main(sys.argv[1:]) == 0\nprint('matplotlib' in sys.modules)\n")  # fmt: skip
    for flags, plots in (["--no-plot"], False), ([], True):
        r = subprocess.run([sys.executable, "-c", probe, "run", str(cfg), "--out", str(out),
                            *flags], capture_output=True, text=True)  # fmt: skip
        assert r.returncode == 0, r.stderr
        assert r.stdout.strip().splitlines()[-1] == str(plots)
        assert (out / "run.png").exists() is plots


@pytest.mark.parametrize(
    "argv",
    [
        ["design", "--order", "2", "--wn", "1", "--zeta", "1", "--eps", "0.2", "--scheme",
         "dob_adrc", "--beta", "2"],
        ["sweep", "--scheme", "dob_adrc", "--beta-scales", "0.5:2:3", "--out", "{tmp}/s"],
    ],
)  # fmt: skip
def test_commands_that_draw_nothing_import_no_plotting_library(tmp_path, argv):
    import subprocess
    import sys

    probe = ("import sys\nfrom dobadrc.cli import main\nassert main(sys.argv[1:]) == 0\n"
             "print(sorted(m for m in ('matplotlib', 'panel', 'bokeh')\n"
             "             if m in sys.modules))\n")  # fmt: skip
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    r = subprocess.run([sys.executable, "-c", probe, *argv], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip().splitlines()[-1] == "[]"


def test_a_one_sided_limit_is_written_with_inf(tmp_path):
    """``limit = [-inf, hi]`` (TOML's inf, as the tuning page exports a limit with one side
    empty) limits only the top: the applied input never exceeds ``hi`` and goes far below
    ``-hi`` when the move decelerates (the chain's rest-to-rest move needs about 2.9 either
    way, u = r'' / beta); NaN is refused."""
    import math

    import numpy as np

    from dobadrc.config import load_config
    from dobadrc.simulation import simulate

    text = (
        't_final = 2.0\n[plant]\nkind = "chain"\norder = 2\n[plant.params]\nbeta = 2.0\n'
        "[[channel]]\norder = 2\nbeta = 2.0\nwn = 8.0\nzeta = 1.0\neps = 0.25\n"
        "sample_time = 0.002\nlimit = LIMIT\n"
        '[channel.reference]\nkind = "bezier"\ninitial = 0.0\nfinal = 1.0\nt0 = 0.1\ntf = 1.1\n'
    )
    path = tmp_path / "one_sided.toml"
    path.write_text(text.replace("LIMIT", "[-inf, 0.5]"))
    sc = load_config(str(path))
    assert sc.channels[0].limits == (-math.inf, 0.5)
    u = simulate(sc).signals()["y.input"]
    assert np.max(u) <= 0.5 + 1e-12 and np.min(u) < -1.5
    path.write_text(text.replace("LIMIT", "[nan, 0.5]"))
    with pytest.raises(ValueError, match="limit: must be a finite number"):
        load_config(str(path))
