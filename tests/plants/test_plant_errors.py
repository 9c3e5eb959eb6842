"""A plant whose own code fails ends the run with one line: the plant's message once and the
time it happened; never thousands of "Exception ignored" lines and a "completed" run, never
a silent exit.

Independent reference: the plant's code itself (it raises at the first time ``x[0] > 0.5``,
which this loop reaches after about 0.05 s; a hand-written Euler loop is not needed: the
message must simply name the plant's exception)."""

import subprocess
import sys

import pytest

PLANT = """
import sys
import numpy as np

def f(t, x, u, p):
    if x[0] > 0.05:
        BODY
    return np.array([x[1], (u[0] - 0.8 * x[1] - 3.0 * x[0]) / 2.0])

def h(t, x, u, p):
    return np.array([x[0]])
"""

CONFIG = """
t_final = 6.0
[plant]
kind = "python"
file = "plant.py"
rhs = "f"
output = "h"
x0 = [0.0, 0.0]
[[channel]]
name = "y"
output = 0
input = 0
order = 2
beta = 0.5
wn = 3.0
zeta = 1.0
eps = 0.2
[channel.reference]
kind = "constant"
value = 1.0
"""


@pytest.mark.parametrize(
    ("body", "message"),
    [
        ('raise ValueError("the spring broke")', "f raised ValueError: the spring broke"),
        ("return np.array([1.0 / 0.0, 0.0])", "f raised ZeroDivisionError"),
        ("sys.exit(0)", "f raised SystemExit"),
    ],  # fmt: skip
)
@pytest.mark.parametrize("engine", ["fast", "reference"])
def test_a_plant_that_raises_fails_the_run_in_one_line(tmp_path, body, message, engine):
    (tmp_path / "plant.py").write_text(PLANT.replace("BODY", body))
    (tmp_path / "c.toml").write_text(CONFIG)
    p = subprocess.run([sys.executable, "-m", "dobadrc", "run", "c.toml", "--out", "o",
                        "--engine", engine], cwd=tmp_path, capture_output=True, text=True,
                       timeout=300)  # fmt: skip
    # (sys.exit does not compile with numba: a plant warning says so first)
    lines = [x for x in p.stderr.strip().splitlines() if not x.startswith("dobadrc: warning")]
    assert p.returncode == 2, p.stderr[-2000:]
    assert len(lines) == 1 and message in lines[0] and "(at t = " in lines[0], lines[:5]
    t = float(lines[0].split("(at t = ")[1].split(" s)")[0])
    assert 0.0 < t < 1.0  # the loop leaves x[0] <= 0.05 within its first second
    assert not (tmp_path / "o" / "summary.json").exists()


def test_a_plant_file_that_exits_at_import_is_refused(tmp_path):
    (tmp_path / "plant.py").write_text("import sys\nsys.exit(0)\n")
    (tmp_path / "c.toml").write_text(CONFIG)
    p = subprocess.run([sys.executable, "-m", "dobadrc", "run", "c.toml", "--out", "o"],
                       cwd=tmp_path, capture_output=True, text=True, timeout=300)  # fmt: skip
    assert p.returncode == 2
    assert "called sys.exit(0) while it was imported" in p.stderr


def test_ctrl_c_during_a_slow_plant_import_ends_the_command_at_once(tmp_path):
    # the plant file announces its import (a marker file), then works for 10 s; Ctrl-C then
    # must end the command with status 130 and one line within 2 s, not after the import
    import signal
    import time

    (tmp_path / "plant.py").write_text(
        "import pathlib, time\npathlib.Path('started').touch()\ntime.sleep(10)\n"
        + PLANT.replace("BODY", "pass")
    )
    (tmp_path / "c.toml").write_text(CONFIG)
    p = subprocess.Popen([sys.executable, "-m", "dobadrc", "run", "c.toml", "--out", "o"],
                         cwd=tmp_path, stderr=subprocess.PIPE, text=True)  # fmt: skip
    t0 = time.time()
    while not (tmp_path / "started").exists() and time.time() - t0 < 120:
        time.sleep(0.02)
    assert (tmp_path / "started").exists()
    time.sleep(0.5)
    p.send_signal(signal.SIGINT)
    t_int = time.time()
    _, err = p.communicate(timeout=60)
    assert time.time() - t_int < 2.0, "Ctrl-C waited for the plant's import"
    assert p.returncode == 130 and err.strip().splitlines() == ["dobadrc: interrupted"], err


def test_a_plant_that_raises_ends_a_sweep_with_its_error(tmp_path):
    (tmp_path / "plant.py").write_text(PLANT.replace("BODY", 'raise ValueError("broke")'))
    (tmp_path / "c.toml").write_text(CONFIG)
    p = subprocess.run([sys.executable, "-m", "dobadrc", "sweep", "--config", "c.toml",
                        "--beta-scales", "0.9:1.1:2", "--out", "o", "--workers", "1"],
                       cwd=tmp_path, capture_output=True, text=True, timeout=300)  # fmt: skip
    assert p.returncode == 2, p.stderr[-2000:]
    last = p.stderr.strip().splitlines()[-1]
    assert "f raised ValueError: broke" in last and "(at t = " in last
    assert "Traceback" not in p.stderr and not (tmp_path / "o" / "sweep.csv").exists()
