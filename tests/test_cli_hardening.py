"""Hardening (issue 10): what used to crash, mislead or do nothing, through the CLI where the
user meets it: exit status, one line on stderr, nothing written or everything consistent."""

import json
import os
import stat

import pytest

from dobadrc.cli import main
from dobadrc.experiments.crane import CraneScenario
from dobadrc.simulation import SolverSettings, simulate


def _one_line_error(capsys):
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    return err


@pytest.mark.parametrize(
    "extra, msg",
    [
        (["--order", "50", "--omega", "0.1,1,1000"], "cannot be evaluated in double precision"),
        (["--order", "2", "--omega", "1e308"], "cannot be evaluated in double precision"),
        (["--order", "2", "--wmin", "1e-300", "--wmax", "1e300", "--points", "5"],
         "cannot be evaluated"),
    ],
)  # fmt: skip
def test_bode_refuses_what_it_cannot_evaluate(tmp_path, capsys, extra, msg):
    # these used to exit 0 with NaN or -inf rows
    csv = tmp_path / "b.csv"
    argv = ["bode", "--wn", "1", "--zeta", "1", "--eps", "0.2", *extra, "--csv", str(csv)]
    assert main(argv) == 2
    assert msg in _one_line_error(capsys)
    assert not csv.exists()


def test_reference_engine_honours_max_steps():
    # the reference engine used to ignore max_steps and run for minutes
    sc = CraneScenario(solver=SolverSettings(max_steps=100)).to_scenario("dob_adrc")
    for engine in ("fast", "reference"):
        r = simulate(sc, engine, record=False)
        assert r.status == "too many integration steps" and not r.completed
        assert r.t_end < 12.0


def test_aborted_runs_do_not_poison_the_report(tmp_path, capsys):
    cfg = tmp_path / "c.toml"
    cfg.write_text("[solver]\nmax_steps = 300\n")
    out = tmp_path / "r"
    assert main(["reproduce", "--out", str(out), "--config", str(cfg), "--sweep-points", "3"]) == 0
    stdout = capsys.readouterr().out
    assert "not assessed" in stdout and "too many integration steps at t =" in stdout
    report = (out / "report.md").read_text()
    assert "No ISE ratio" in report and "lowers ISE_y1" not in report
    assert "No convergence claim" in report and "converged to" not in report
    assert "changed from the defaults" in report
    assert "(aborted: too many integration steps)" in report
    assert "side by side with the paper" not in report  # no trend from partial ISEs
    summary = json.loads((out / "summary.json").read_text())
    assert summary["convergence"]["max_relative_ISE_change"] is None
    assert summary["nominal"]["dob_adrc"]["status"] == "too many integration steps"


def test_a_run_that_stops_at_once_still_plots(tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text("[solver]\nmax_steps = 2\n")
    out = tmp_path / "r"
    assert main(["reproduce", "--out", str(out), "--config", str(cfg), "--no-sweep"]) == 0
    assert (out / "fig4_tracking.png").stat().st_size > 0


def test_plot_refuses_a_directory_and_writes_the_file_named(tmp_path, capsys):
    d = tmp_path / "figs"
    d.mkdir()
    assert main(["crane", "plot", "--out", str(d)]) == 2
    assert "is a directory" in _one_line_error(capsys)
    assert not (tmp_path / "figs.png").exists() and not list(d.iterdir())
    bare = tmp_path / "crane"  # no extension: written under exactly this name, as PNG
    assert main(["crane", "plot", "--out", str(bare)]) == 0
    assert bare.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not (tmp_path / "crane.png").exists()
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".tmp-")] == []


def test_outputs_get_the_umask_permissions(tmp_path):
    old = os.umask(0o022)
    try:
        png, csv = tmp_path / "b.png", tmp_path / "b.csv"
        argv = ["bode", "--order", "2", "--wn", "1", "--zeta", "1", "--eps", "0.2",
                "--points", "5", "--png", str(png), "--csv", str(csv)]  # fmt: skip
        assert main(argv) == 0
        for p in (png, csv):
            assert stat.S_IMODE(p.stat().st_mode) == 0o644, p  # mkstemp used to give 0600
    finally:
        os.umask(old)


def test_help_shows_defaults_and_discrete_needs_no_flag(capsys):
    for argv, text in ((["bode", "--help"], "(default: 0.01)"),
                       (["sweep", "--help"], "(default: 0.5:1.5:21)")):  # fmt: skip
        with pytest.raises(SystemExit):
            main(argv)
        assert text in " ".join(capsys.readouterr().out.split())
    # --max-stable-ts is the command's only action: it runs without the flag
    argv = ["discrete", "--order", "2", "--wn", "1", "--zeta", "1", "--eps", "0.5",
            "--scheme", "roeso_adrc", "--discretization", "zoh", "--json"]  # fmt: skip
    assert main(argv) == 0
    assert json.loads(capsys.readouterr().out)["max_stable_sample_time"] > 0


def _sigint_default():
    import signal

    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _sigint_ignored():
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _interpreter_start_up(err: str) -> bool:
    """An interrupt inside CPython's own start-up (site, runpy, its standard streams), before
    any dobadrc code: "Could not import runpy module" or "init_import_site", a traceback
    without a frame in a dobadrc file (runpy's search for ``dobadrc.__main__`` may name the
    package's folder in a ``KeyError``), or "Fatal Python error: init_sys_streams ...
    KeyboardInterrupt" (both seen under a loaded suite).  No program can handle those
    (dobadrc._entry holds Ctrl-C back from its first statement on)."""
    import re

    fatal = "Fatal Python error" in err and "KeyboardInterrupt" in err
    own_frame = re.search(r'File "[^"]*dobadrc[/\\][^"]*\.py"', err)
    return ("Traceback" in err or fatal) and own_frame is None


@pytest.mark.parametrize("delay", [0.025, 0.05, 0.3, 0.55, 0.8, 2.0])
def test_ctrl_c_at_any_moment_exits_130_with_one_line(tmp_path, delay):
    import signal
    import subprocess
    import sys
    import time

    out = tmp_path / "r"
    for attempt in range(6):  # a loaded machine may still be starting the interpreter
        # Ctrl-C as a terminal delivers it: the child starts with SIGINT's default action,
        # whatever this test process inherited (a background job ignores SIGINT, and so
        # would the child: dobadrc obeys an inherited "ignore", see the test below)
        p = subprocess.Popen([sys.executable, "-m", "dobadrc", "reproduce", "--out", str(out)],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             preexec_fn=_sigint_default)  # fmt: skip
        time.sleep(delay + 0.05 * attempt)  # imports, numba compilation or the runs
        p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=120)
        err = err.decode()
        if not _interpreter_start_up(err):
            break
    else:
        pytest.fail(f"every attempt interrupted the interpreter's own start-up: {err[-500:]}")
    # 130, or killed by SIGINT itself after the message (Python re-raises it at exit when an
    # interrupt reaches a library thread): a shell reports 130 in both cases
    assert p.returncode in (130, -signal.SIGINT), err[-2000:]
    lines = err.strip().splitlines()
    # before the interpreter has installed its handler (the first ms) the kernel's default
    # action ends it silently: status 130, nothing printed
    assert lines == [] and p.returncode == -signal.SIGINT or lines[-1] == "dobadrc: interrupted"
    assert "Traceback" not in err
    # nothing half-written is left: no partial folder, no result beside it
    assert not out.exists() or not [q for q in out.iterdir() if q.name.startswith(".partial")]


def test_an_inherited_ignore_of_sigint_is_obeyed():
    import signal
    import subprocess
    import sys
    import time

    # nohup-like parent: SIGINT ignored; dobadrc must not install its own handler over it
    p = subprocess.Popen([sys.executable, "-m", "dobadrc", "--version"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE,
                         preexec_fn=_sigint_ignored)  # fmt: skip
    time.sleep(0.05)
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=60)
    assert p.returncode == 0 and out.decode().startswith("dobadrc ") and err == b""


def test_interrupt_turned_into_a_library_error_is_an_interrupt(monkeypatch, capsys):
    # numba, interrupted inside a compilation, raises RuntimeError("no compiled object yet")
    # while handling the KeyboardInterrupt (seen in CI): still "interrupted", status 130
    import argparse
    import importlib

    cli_main = importlib.import_module("dobadrc.cli.main")  # the module (cli re-exports main)

    def compile_interrupted(args):
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt:
            raise RuntimeError("no compiled object yet") from None

    def fails(args):
        raise RuntimeError("a real bug")

    class Parser:
        func = None

        def parse_args(self, argv):
            return argparse.Namespace(func=self.func)

    monkeypatch.setattr(cli_main, "build_parser", Parser)
    Parser.func = staticmethod(compile_interrupted)
    assert cli_main.main([]) == 130
    assert capsys.readouterr().err.strip() == "dobadrc: interrupted"
    Parser.func = staticmethod(fails)
    with pytest.raises(RuntimeError, match="a real bug"):  # bugs are not hidden
        cli_main.main([])


def test_closed_pipe_ends_quietly():
    import subprocess
    import sys

    # 5000 rows (~450 kB) outgrow the pipe buffer, so the writer meets the closed pipe
    cmd = (f"{sys.executable} -m dobadrc bode --order 2 --wn 1 --zeta 1 --eps 0.2 "
           "--points 5000 | head -n 1")  # fmt: skip
    p = subprocess.run(["bash", "-o", "pipefail", "-c", cmd], capture_output=True, text=True)
    assert p.stdout.startswith("magnitudes in dB")
    assert p.stderr == ""  # no "Broken pipe" error
    assert p.returncode == 141  # the status of SIGPIPE, as coreutils give


def _wait_for(pred, timeout=120.0):
    import time

    t0 = time.monotonic()
    while not pred():
        if time.monotonic() - t0 > timeout:
            raise AssertionError("timed out")
        time.sleep(0.02)


def test_two_sweeps_into_one_folder_one_is_refused(tmp_path, capsys):
    import csv
    import subprocess
    import sys

    out = tmp_path / "s"
    argv = ["sweep", "--beta-scales", "0.5:1.5:121", "--out", str(out)]  # 242 runs: seconds
    a = subprocess.Popen([sys.executable, "-m", "dobadrc", *argv, "--workers", "1"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE)  # fmt: skip
    lock = out / ".dobadrc.lock"
    _wait_for(lambda: lock.exists() and lock.read_text().strip() == str(a.pid))
    assert main(argv) == 2  # the second run, while the first holds the folder
    err = _one_line_error(capsys)
    assert "in use by another dobadrc run" in err and str(a.pid) in err
    a.communicate(timeout=600)
    assert a.returncode == 0
    rows = list(csv.DictReader((out / "sweep.csv").open()))
    summary = json.loads((out / "summary.json").read_text())
    assert len(rows) == summary["runs"] == 242  # one consistent result
    assert sorted(p.name for p in out.iterdir()) == [".dobadrc.lock", "summary.json", "sweep.csv"]


def test_sigkill_then_rerun_leaves_no_partial_or_stale_files(tmp_path):
    import signal
    import subprocess
    import sys

    out = tmp_path / "r"
    # an earlier complete run with a sweep: its sweep.csv and fig5 must not survive a rerun
    # that writes no sweep
    assert main(["reproduce", "--out", str(out), "--sweep-points", "3"]) == 0
    a = subprocess.Popen([sys.executable, "-m", "dobadrc", "reproduce", "--out", str(out)],
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)  # fmt: skip
    _wait_for(lambda: any(p.name.startswith(".partial-") for p in out.iterdir()))
    a.send_signal(signal.SIGKILL)
    a.wait(timeout=60)
    assert any(p.name.startswith(".partial-") for p in out.iterdir())  # what SIGKILL leaves
    assert main(["reproduce", "--out", str(out), "--no-sweep"]) == 0
    names = sorted(p.name for p in out.iterdir())
    assert names == [".dobadrc.lock", "fig2_bode.png", "fig2_noise.png", "fig4_tracking.png",
                     "report.md", "summary.json"]  # fmt: skip


@pytest.mark.parametrize(
    "text, field",
    [
        ("target = 2.5\n", "scenario field target"),  # used to be a TypeError traceback
        ("sine_amplitude = 3\n", "scenario field sine_amplitude"),
        ("voltage_limit = 640\n", "scenario field voltage_limit"),
        ("[crane]\nm2 = 1e308\n", "crane parameter m2"),  # used to be a page of warnings
        ("[solver]\nmax_steps = 1.5\n", "max_steps"),
        ("[solver]\nmax_steps = -5\n", "max_steps"),
    ],
)
def test_crane_config_values_of_the_wrong_shape(tmp_path, capsys, text, field):
    cfg = tmp_path / "c.toml"
    cfg.write_text(text)
    out = tmp_path / "r"
    assert main(["reproduce", "--out", str(out), "--config", str(cfg), "--no-sweep"]) == 2
    assert field in _one_line_error(capsys)
    assert not out.exists()


@pytest.mark.parametrize(
    "argv, msg",
    [
        (["reproduce", "--sample-time", "1e-12"], "controller samples per run"),
        (["reproduce", "--sample-time", "1e-8", "--no-sweep"], "controller samples per run"),
        (["sweep", "--monte-carlo", "2000000"], "84,000,000 runs"),  # 2 schemes x 21 betas
        (["sweep", "--beta-scales", "0.5:1.5:2000000"], "4,000,000 runs"),
        (["bode", "--order", "2", "--wn", "1", "--zeta", "1", "--eps", "0.2", "--points",
          "100000000"], "exceeds 1,000,000 frequencies"),
    ],
)  # fmt: skip
def test_sizes_that_cannot_fit_are_refused_up_front(tmp_path, capsys, argv, msg):
    out = tmp_path / "o"
    full = [*argv, "--out", str(out)] if argv[0] != "bode" else [*argv, "--csv", str(out)]
    assert main(full) == 2
    err = _one_line_error(capsys)
    assert msg in err and ("--allow-large" in err or argv[0] == "bode")
    assert not out.exists()


def test_tiny_output_dt_refused_and_allow_large_lifts_the_limit(tmp_path, capsys):
    from dobadrc.simulation import allow_large, build
    from dobadrc.simulation.budget import LIMITS

    cfg = tmp_path / "c.toml"
    cfg.write_text("[solver]\noutput_dt = 1e-9\n")
    assert main(["reproduce", "--out", str(tmp_path / "o"), "--config", str(cfg)]) == 2
    assert "records 1.2e+10 samples" in _one_line_error(capsys)
    # the estimate is that of the arrays build() allocates: 1201 samples x (ns + 1) x 8 B x 2
    sc = CraneScenario().to_scenario("dob_adrc")
    ns = build(sc).run.ns
    old = LIMITS["memory_bytes"]
    try:
        LIMITS["memory_bytes"] = 1201 * (ns + 1) * 16 - 1
        with pytest.raises(ValueError, match=f"records 1.2e\\+03 samples of {ns} states"):
            build(sc)
        with allow_large():
            assert build(sc).t_out.size == 1201
    finally:
        LIMITS["memory_bytes"] = old


def test_stability_limit_at_small_eps_is_found_and_the_marginal_range_said(capsys):
    # used to claim 2.5e-9 s; the loop is stable up to ~4.8e-5 s (60-digit scan in
    # tests/design/test_discrete.py::test_max_stable_ts_agrees_with_a_high_precision_scan)
    argv = ["discrete", "--order", "2", "--wn", "4", "--zeta", "1", "--eps", "1e-4",
            "--scheme", "dob_adrc", "--discretization", "tustin", "--max-stable-ts"]  # fmt: skip
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "marginal within double precision" in out
    assert "stable for every Ts < 4.81" in out


def test_a_cold_engine_cache_is_announced(tmp_path, capsys, monkeypatch):
    import dobadrc.simulation.engines as engines

    simulate(CraneScenario().to_scenario("dob_adrc"), record=False)
    assert engines.engine_is_compiled() is True  # numba wrote its index file by the engine
    assert engines.compile_notice("fast") is None
    monkeypatch.setattr(engines, "engine_is_compiled", lambda: False)  # as on a fresh install
    assert engines.compile_notice("reference") is None  # the reference engine compiles nothing
    for argv in (["reproduce", "--out", str(tmp_path / "r"), "--no-sweep"],
                 ["sweep", "--scheme", "dob_adrc", "--beta-scales", "1", "--out",
                  str(tmp_path / "s")]):  # fmt: skip
        assert main(argv) == 0
        assert "compiling the simulation engine (once" in capsys.readouterr().err


_SLOW_IMPORT = """
import os, signal, time
os.kill(os.getpid(), signal.SIGINT)  # Ctrl-C lands inside this module's initialisation
time.sleep(0.2)
DONE = True
"""

#: the child scripts' start: the command line's handler ("shield") or Python's own
_PROLOGUE = """
import ctypes, signal, sys, time
sys.path.insert(0, sys.argv[1])
if sys.argv[2] == "shield":
    from dobadrc._entry import shield_imports
    shield_imports()
else:
    signal.signal(signal.SIGINT, signal.default_int_handler)
"""
#: ... and their end: two seconds in which a pending interrupt must arrive
_AWAIT = """
    t = time.time()
    while time.time() - t < 2.0:
        time.sleep(0.005)
    state += ", never interrupted"
except KeyboardInterrupt:
    state += ", interrupted"
"""

_IMPORTER = (
    _PROLOGUE
    + """
state = "importing"
try:
    import slow_module
    state = "imported"
"""
    + _AWAIT
    + """print(state, getattr(sys.modules.get("slow_module"), "DONE", False))
"""
)


@pytest.mark.parametrize("mode", ["shield", "python"])
def test_ctrl_c_inside_an_import_is_raised_after_it(tmp_path, mode):
    # the command line's handler (dobadrc._entry.shield_imports) lets an import that Ctrl-C
    # interrupts finish, then raises the interrupt; Python's own raises it inside the module
    # (a C extension interrupted so is left half built and aborts the interpreter at exit)
    import subprocess
    import sys

    (tmp_path / "slow_module.py").write_text(_SLOW_IMPORT)
    out = subprocess.run([sys.executable, "-c", _IMPORTER, str(tmp_path), mode],
                         capture_output=True, text=True, timeout=60,
                         preexec_fn=_sigint_default)  # fmt: skip
    if mode == "shield":
        assert out.stdout.strip() == "imported, interrupted True"
    else:  # the control: without the shield the interrupt lands in the module
        assert out.stdout.strip() == "importing, interrupted False"


_CALLBACK = """
import ctypes, os, signal, time

@ctypes.CFUNCTYPE(None)
def notify():  # as llvmlite's object-cache callback, called from C while numba loads code
    os.kill(os.getpid(), signal.SIGINT)
    time.sleep(0.05)

def call(hook):  # as an llvmlite binding calling C, which calls back numba's buffer hook
    ctypes.CFUNCTYPE(None)(ctypes.cast(hook, ctypes.c_void_p).value)()
"""

_CALLER = (
    _PROLOGUE
    + """
from llvmlite_like.llvmlite import cb

@ctypes.CFUNCTYPE(None)
def hook():  # a callback outside llvmlite, called from C by llvmlite
    import os
    os.kill(os.getpid(), signal.SIGINT)
    time.sleep(0.05)

state = "calling"
try:
    if sys.argv[3] == "own":
        ctypes.CFUNCTYPE(None)(ctypes.cast(cb.notify, ctypes.c_void_p).value)()
    else:
        cb.call(hook)
    state = "returned"
"""
    + _AWAIT
    + """print(state)
"""
)


@pytest.mark.parametrize("where", ["own", "hook"])
@pytest.mark.parametrize("mode", ["shield", "python"])
def test_ctrl_c_inside_a_ctypes_callback_of_llvmlite_is_not_lost(tmp_path, mode, where):
    # a KeyboardInterrupt raised inside a ctypes callback is printed and dropped by ctypes;
    # the command line's handler waits until the callback has returned (a CI run lost a
    # Ctrl-C so and finished with status 0). "own": llvmlite's own callback (its object
    # cache); "hook": a callback elsewhere that an llvmlite call runs from C (numba's buffer
    # hook, also seen); the folder named llvmlite stands in for llvmlite
    import subprocess
    import sys

    pkg = tmp_path / "llvmlite_like" / "llvmlite"
    pkg.mkdir(parents=True)
    (tmp_path / "llvmlite_like" / "__init__.py").write_text("")
    (pkg / "__init__.py").write_text("")
    (pkg / "cb.py").write_text(_CALLBACK)
    out = subprocess.run([sys.executable, "-c", _CALLER, str(tmp_path), mode, where],
                         capture_output=True, text=True, timeout=60,
                         preexec_fn=_sigint_default)  # fmt: skip
    if mode == "shield":
        assert out.stdout.strip() == "returned, interrupted"
    else:  # the control: Python's handler raises inside the callback, and ctypes drops it
        assert out.stdout.strip() == "returned, never interrupted"
        assert "Exception ignored on calling ctypes callback" in out.stderr
