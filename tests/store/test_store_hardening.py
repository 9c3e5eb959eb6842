"""The store under the conditions of years of use: two sweeps at once, a damaged row, a
deleted row, a read-only file system.

Independent references: the rows written by the first sweep (compared with what is read
back), SQLite's own view of the file (``sqlite3`` directly), and the file's bytes."""

import json
import os
import sqlite3
import subprocess
import sys

import pytest

from dobadrc.cli import main
from dobadrc.store import StoreError, open_store
from dobadrc.store._tables import iter_rows

from ..configs import PENDULUM


@pytest.fixture
def stored(tmp_path):
    (tmp_path / "p.toml").write_text(PENDULUM)
    store = tmp_path / "s.sqlite"
    argv = ["sweep", "--config", str(tmp_path / "p.toml"), "--beta-scales", "0.8:1.2:3",
            "--out", str(tmp_path / "o"), "--store", str(store), "--workers", "1"]  # fmt: skip
    assert main(argv) == 0
    return store


def test_a_second_sweep_on_a_store_in_use_is_refused(stored):
    with open_store(str(stored), {}, append=True):  # a sweep holds it
        with pytest.raises(StoreError, match="in use by another dobadrc sweep"):
            open_store(str(stored), {}, append=True)
        p = subprocess.run([sys.executable, "-m", "dobadrc", "results", str(stored)],
                           capture_output=True, text=True)  # fmt: skip
        assert p.returncode == 0  # reading is never blocked
    open_store(str(stored), {}, append=True).close()  # released


def test_a_damaged_row_names_the_file_and_the_run(stored, capsys):
    con = sqlite3.connect(stored)
    key = con.execute("SELECT run_key FROM runs LIMIT 1").fetchone()[0]
    con.execute("UPDATE runs SET row = '{not json' WHERE run_key = ?", (key,))
    con.commit()
    con.close()
    before = stored.read_bytes()
    assert main(["results", str(stored), "--csv", str(stored.parent / "r.csv")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(stored) in err[0] and key in err[0] and "damaged" in err[0]
    assert stored.read_bytes() == before
    with pytest.raises(StoreError, match="damaged"):
        list(iter_rows(str(stored)))


def test_a_deleted_row_is_not_called_complete(stored, capsys):
    con = sqlite3.connect(stored)
    con.execute("DELETE FROM runs WHERE rowid = (SELECT MIN(rowid) FROM runs)")
    con.commit()
    con.close()
    assert main(["results", str(stored)]) == 0
    out = capsys.readouterr().out
    assert "5/6 runs" in out and "(complete" not in out and "1 of its runs not stored" in out


def test_a_healthy_store_in_a_read_only_folder_reads(stored, capsys, monkeypatch):
    # a read-only file system, as the store code sees it: its folder is not writable (root,
    # who runs CI, cannot be kept out of a folder by its mode, so the check is patched)
    from dobadrc.store import _sqlite as store_sqlite

    real = os.access
    folder = str(stored.parent)
    monkeypatch.setattr(
        store_sqlite.os,
        "access",
        lambda p, m: False if p == folder and m == os.W_OK else real(p, m),
    )
    assert store_sqlite.ro_uri(str(stored)).endswith("&immutable=1")
    assert main(["results", str(stored), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["runs"] == 6
