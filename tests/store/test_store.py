"""The SQLite result store behind ``dobadrc sweep --store`` (issue 13).

Reference for every value: an uninterrupted sweep of the same specification (its rows, and
its ``sweep.csv``); the store must hold exactly those runs, each once, after any sequence of
SIGKILLs and resumes."""

import json
import os
import random
import signal
import sqlite3
import subprocess
import sys
import time

import numpy as np
import pytest

from dobadrc.cli import main
from dobadrc.results import load

SWEEP = ["sweep", "--scheme", "roeso_adrc,dob_adrc", "--param", "m=0.8:1.2:5"]


def _argv(cfg, store, out, betas="0.5:1.5:10", *extra):
    return [*SWEEP, "--config", str(cfg), "--beta-scales", betas, "--store", str(store),
            "--out", str(out), *extra]  # fmt: skip


def _rows(store):
    con = sqlite3.connect(f"file:{store}?mode=ro", uri=True)
    try:
        assert con.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
        if not con.execute("SELECT COUNT(*) FROM sqlite_master").fetchone()[0]:
            return {}  # killed while the store was being created: empty, and resumable
        n, distinct = con.execute("SELECT COUNT(*), COUNT(DISTINCT run_key) FROM runs").fetchone()
        assert n == distinct  # no run stored twice
        return {k: json.loads(r) for k, r in con.execute("SELECT run_key, row FROM runs")}
    finally:
        con.close()


def _same_row(a, b):
    assert a.keys() == b.keys()
    for k, v in a.items():
        if isinstance(v, float) and not isinstance(v, bool):
            assert v == pytest.approx(b[k], rel=1e-12, nan_ok=True), k
        else:
            assert v == b[k], k


def _count(store):
    try:
        con = sqlite3.connect(f"file:{store}?mode=ro", uri=True, timeout=5)
        try:
            return con.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
        finally:
            con.close()
    except sqlite3.Error:  # not created yet
        return 0


def test_sigkill_at_random_moments_then_resume_gives_the_uninterrupted_store(
    tmp_path, pendulum_config, capsys
):
    # 2 schemes x 5 masses x 300 beta scales: long enough on a fast machine (600 runs took
    # 0.3 s in-process, and the whole command ended inside the 1.2 s kill window of its start)
    betas, total = "0.5:1.5:300", 3000
    assert main(_argv(pendulum_config, tmp_path / "ref.sqlite", tmp_path / "ref", betas,
                      "--chunk", "4")) == 0  # fmt: skip
    ref = _rows(tmp_path / "ref.sqlite")
    assert len(ref) == total
    store, rng, kills, history = tmp_path / "killed.sqlite", random.Random(13), 0, []
    cmd = [sys.executable, "-m", "dobadrc", *_argv(pendulum_config, store, tmp_path / "o", betas,
                                                   "--chunk", "4", "--workers", "1")]  # fmt: skip
    while kills < 5:
        before = _count(store)
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        t0 = time.monotonic()
        if kills < 2:  # a random moment of the start (imports, store creation, compilation)
            time.sleep(rng.uniform(0.1, 1.2))
        else:  # a random moment while chunks are being committed
            while _count(store) == before and proc.poll() is None and time.monotonic() - t0 < 60:
                time.sleep(0.01)
            time.sleep(rng.uniform(0.0, 0.15))
        if proc.poll() is not None:
            pytest.fail("the sweep finished before it could be killed; make it longer")
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        kills += 1
        rows = _rows(store) if store.exists() and store.stat().st_size else {}
        assert set(rows) <= set(ref)  # only runs of this sweep, each whole
        for k, r in rows.items():
            _same_row(r, ref[k])
        history.append(len(rows))
    assert history[-1] < total and len(set(history[1:])) >= 3  # three landed mid-sweep
    # the resume (in this process, whose engine is loaded already: the same command)
    capsys.readouterr()
    assert main(cmd[3:]) == 0
    done = f"{history[-1]} runs already stored (skipped), {total - history[-1]} computed"
    assert done in capsys.readouterr().out
    rows = _rows(store)
    assert set(rows) == set(ref)
    for k in ref:
        _same_row(rows[k], ref[k])
    # and the sweep.csv of the resumed sweep is the uninterrupted one, row by row
    a = (tmp_path / "ref" / "sweep.csv").read_text().splitlines()
    b = (tmp_path / "o" / "sweep.csv").read_text().splitlines()
    assert a == b


def test_rerun_skips_everything_and_another_spec_is_refused_unless_appended(
    tmp_path, pendulum_config, capsys
):
    store = tmp_path / "s.sqlite"
    assert main(_argv(pendulum_config, store, tmp_path / "a")) == 0
    capsys.readouterr()
    assert main(_argv(pendulum_config, store, tmp_path / "b")) == 0
    assert "100 runs already stored (skipped), 0 computed" in capsys.readouterr().out
    assert (tmp_path / "a" / "sweep.csv").read_bytes() == (
        tmp_path / "b" / "sweep.csv"
    ).read_bytes()
    before = store.read_bytes()
    assert main(_argv(pendulum_config, store, tmp_path / "c", "0.5:2.0:16")) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "holds another sweep" in err[0] and "--append" in err[0]
    assert _count(store) == 100 and store.read_bytes()[:100] == before[:100]
    # --append: the runs it shares (beta 0.5, 1.5 on the grid of both) are not recomputed
    assert main(_argv(pendulum_config, store, tmp_path / "d", "0.5:1.5:3", "--append")) == 0
    out = capsys.readouterr().out
    assert "20 runs already stored (skipped), 10 computed" in out
    assert _count(store) == 110
    # --resume of a sweep the store does not hold
    assert main(_argv(pendulum_config, store, tmp_path / "e", "0.7:0.9:2", "--resume")) == 2
    assert "does not hold this sweep" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("content", "msg"),
    [
        (b"not a database at all\n" * 50, "not an SQLite file"),
        (b"SQLite format 3\x00" + b"\xff" * 4000, "damaged"),
        (None, "not a dobadrc result store"),  # a valid SQLite file of someone else
    ],
)
def test_a_file_that_is_not_a_store_is_refused_and_left_untouched(
    tmp_path, pendulum_config, capsys, content, msg
):
    path = tmp_path / "x.sqlite"
    if content is None:
        con = sqlite3.connect(path)
        con.execute("CREATE TABLE t(a)")
        con.commit()
        con.close()
    else:
        path.write_bytes(content)
    before, mtime = path.read_bytes(), os.stat(path).st_mtime_ns
    for argv in (_argv(pendulum_config, path, tmp_path / "o"), ["results", str(path)]):
        assert main(argv) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and msg in err[0], err
        assert path.read_bytes() == before and os.stat(path).st_mtime_ns == mtime
    assert not (tmp_path / "o").exists()


def test_results_export_and_summary_agree_with_sweep_csv(tmp_path, pendulum_config, capsys):
    store = tmp_path / "s.sqlite"
    assert main(_argv(pendulum_config, store, tmp_path / "a")) == 0
    assert main(["results", str(store), "--csv", str(tmp_path / "r.csv"), "--parquet",
                 str(tmp_path / "r.parquet")]) == 0  # fmt: skip
    capsys.readouterr()
    sweep = (tmp_path / "a" / "sweep.csv").read_text().splitlines()
    export = (tmp_path / "r.csv").read_text().splitlines()
    assert export[0] == sweep[0] + ",run_key"  # sweep.csv's columns (with m), then the key
    assert [line.rsplit(",", 1)[0] for line in export] == sweep  # same rows, same order
    import pandas as pd

    df, pq = load(str(store)), pd.read_parquet(tmp_path / "r.parquet")
    csv = pd.read_csv(tmp_path / "a" / "sweep.csv")
    assert list(df.columns) == list(csv.columns) + ["run_key"] and len(df) == 100
    np.testing.assert_array_equal(df["ISE_th"].to_numpy(), csv["ISE_th"].to_numpy())
    pd.testing.assert_frame_equal(df, pq)
    assert main(["results", str(store), "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    for scheme in ("roeso_adrc", "dob_adrc"):
        part = csv[csv.scheme == scheme]
        e = s["per_scheme"][scheme]
        assert e["runs"] == len(part) and e["stable"] == int(part.stable.sum())
        ok = part[part.stable]["ISE_th"]
        assert e["ISE_th"]["median"] == pytest.approx(float(np.median(ok)), rel=1e-15)
    (w,) = s["sweeps"]
    assert w["planned_runs"] == w["computed_runs"] == 100 and w["finished"] >= w["started"]
    assert w["spec"]["beta_scales"][0] == 0.5 and w["spec"]["params"] == {
        "m": [0.8, 0.9, 1.0, 1.1, 1.2]
    }


@pytest.mark.parametrize(
    ("extra", "msg"),
    [
        (["--append"], "--append acts on --store"),
        (["--resume"], "--resume acts on --store"),
        (["--chunk", "0"], "--chunk must be >= 1"),
        (["--dask", "local:0"], "N >= 1"),
        (["--dask", "somewhere"], "--dask must be"),
    ],
)
def test_store_and_dask_flags_are_checked(pendulum_config, tmp_path, capsys, extra, msg):
    argv = [*SWEEP, "--config", str(pendulum_config), "--out", str(tmp_path / "o"), *extra]
    assert main(argv) == 2
    assert msg in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_a_store_killed_while_being_created_is_resumed(tmp_path, pendulum_config):
    # the state a SIGKILL between the file's creation and the tables' commit leaves: an
    # SQLite file without tables (WAL mode set); it must be taken as a new store
    path = tmp_path / "s.sqlite"
    con = sqlite3.connect(path)
    con.execute("PRAGMA journal_mode=WAL")
    con.close()
    assert main(_argv(pendulum_config, path, tmp_path / "o", "1.0")) == 0
    assert len(_rows(path)) == 10
