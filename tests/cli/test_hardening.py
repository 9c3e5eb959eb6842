"""Hardening (issue 10): what used to crash, mislead or do nothing, through the CLI where the
user meets it: exit status, one line on stderr, nothing written or everything consistent (Ctrl-C:
test_interrupts.py)."""

import json
import os
import stat

import pytest

from dobadrc.cli import main
from dobadrc.experiments.crane import CraneScenario
from dobadrc.loop import SolverSettings
from dobadrc.simulation import simulate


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
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".dobadrc-tmp-")] == []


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
    _wait_for(lambda: any(p.name.startswith(".dobadrc-partial-") for p in out.iterdir()))
    a.send_signal(signal.SIGKILL)
    a.wait(timeout=60)
    assert any(p.name.startswith(".dobadrc-partial-") for p in out.iterdir())  # SIGKILL left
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
    from dobadrc.loop import allow_large, build
    from dobadrc.loop._budget import LIMITS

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
    import dobadrc.simulation._engines as engines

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
