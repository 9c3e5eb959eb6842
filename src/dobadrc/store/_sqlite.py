"""The result store: one SQLite database (standard library) holding every finished run.

Tables (``schema`` 1)::

    store_info(key, value)          format = dobadrc-results, schema, created, dobadrc version
    sweeps(id, spec_hash, spec, columns, runs, started, finished, version)
    sessions(id, sweep_id, started, finished, computed, skipped)   one row per invocation
    runs(run_key PRIMARY KEY, sweep_id, idx, scheme, beta_scale, sample, stable, row, created)

A run's key (:mod:`dobadrc.store._keys`) is a hash of its complete specification, so the same
run is never computed or stored twice (``INSERT OR IGNORE`` on the primary key).  ``row`` is
the sweep row as JSON (floats exactly, by ``repr``).  A sweep's ``spec_hash`` is the hash of
its sorted run keys: rerunning the same sweep finds its own row and resumes.

Durability: WAL journal, one transaction per finished chunk.  A process killed at any instant
(SIGKILL included) leaves the database consistent with every committed chunk (SQLite's atomic
commit); ``synchronous = NORMAL`` may lose the last commits on a power cut, never consistency.
WAL needs a local file system (not NFS): keep the store on the machine of the client, the only
writer, and let the workers compute (:class:`~dobadrc.store.DaskExecutor`).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import sqlite3
import time

import numpy as np

from ._keys import base_digest, point_key

__all__ = ["ResultStore", "StoreError", "open_store"]

FORMAT = "dobadrc-results"
SCHEMA = "1"
_HEADER = b"SQLite format 3\x00"
_TABLES = """
CREATE TABLE IF NOT EXISTS store_info(key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS sweeps(
    id INTEGER PRIMARY KEY, spec_hash TEXT NOT NULL, spec TEXT NOT NULL, columns TEXT NOT NULL,
    runs INTEGER NOT NULL, started REAL NOT NULL, finished REAL, version TEXT NOT NULL);
CREATE INDEX IF NOT EXISTS sweeps_spec ON sweeps(spec_hash);
CREATE TABLE IF NOT EXISTS sessions(
    id INTEGER PRIMARY KEY, sweep_id INTEGER NOT NULL REFERENCES sweeps(id),
    started REAL NOT NULL, finished REAL, computed INTEGER NOT NULL DEFAULT 0,
    skipped INTEGER NOT NULL);
CREATE TABLE IF NOT EXISTS runs(
    run_key TEXT PRIMARY KEY, sweep_id INTEGER NOT NULL REFERENCES sweeps(id),
    idx INTEGER NOT NULL, scheme TEXT, beta_scale REAL, sample INTEGER, stable INTEGER,
    row TEXT NOT NULL, created REAL NOT NULL);
CREATE INDEX IF NOT EXISTS runs_order ON runs(sweep_id, idx);
"""


class StoreError(ValueError):
    """A store that cannot be used as asked (one line, for the command line)."""


def _plain(v):
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return float(v)
    return v


def ro_uri(path: str) -> str:
    """The read-only URI of a store: ``immutable`` where its folder cannot be written (a
    read-only file system: SQLite could not create the WAL's shared-memory file, and a
    healthy store would read as damaged)."""
    folder = os.path.dirname(os.path.abspath(path))
    return f"file:{path}?mode=ro" + ("" if os.access(folder, os.W_OK) else "&immutable=1")


def _check_file(path: str) -> None:
    """Refuse, without touching it, a path that is not a dobadrc store (or an empty file)."""
    if os.path.isdir(path):
        raise StoreError(f"--store {path} is a folder; give a file name")
    if not os.path.exists(path) or os.path.getsize(path) == 0:
        return
    try:
        with open(path, "rb") as fh:
            head = fh.read(len(_HEADER))
    except OSError as exc:
        raise StoreError(f"cannot read --store {path}: {exc.strerror}") from None
    if head != _HEADER:
        raise StoreError(f"--store {path} is not a dobadrc result store (not an SQLite file)")
    try:
        con = sqlite3.connect(ro_uri(path), uri=True)
        try:
            check = con.execute("PRAGMA quick_check").fetchone()[0]
            if not con.execute("SELECT COUNT(*) FROM sqlite_master").fetchone()[0]:
                return  # no table yet: a store whose creation was interrupted, still empty
            info = dict(con.execute("SELECT key, value FROM store_info").fetchall())
        finally:
            con.close()
    except sqlite3.DatabaseError as exc:
        if "no such table" in str(exc):
            raise StoreError(
                f"--store {path} is an SQLite database but not a dobadrc result store"
            ) from None
        raise StoreError(f"--store {path} is damaged ({exc}); it was left as it is") from None
    if check != "ok":
        raise StoreError(f"--store {path} is damaged ({check}); it was left as it is")
    if info.get("format") != FORMAT:
        raise StoreError(f"--store {path} is an SQLite database but not a dobadrc result store")
    if info.get("schema") != SCHEMA:
        raise StoreError(f"--store {path} has store schema {info.get('schema')} (this dobadrc "
                         f"reads {SCHEMA})")  # fmt: skip


def _lock_store(path: str) -> int:
    """An exclusive ``flock`` on the store file for the sweep's lifetime (released by the
    kernel however the process ends), so two sweeps never compute into one store at once."""
    import fcntl

    try:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as exc:
        raise StoreError(f"cannot open --store {path}: {exc.strerror}") from None
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(fd)
        raise StoreError(f"--store {path} is in use by another dobadrc sweep; wait for it "
                         "(a rerun then computes only what is missing) or give another "
                         "store") from None  # fmt: skip
    return fd


def open_store(path: str, description: dict | None = None, append: bool = False,
               *, resume: bool = False) -> ResultStore:  # fmt: skip
    """Open (or create) the store at ``path`` for one sweep; see :class:`ResultStore`."""
    return ResultStore(path, description, append, resume)


class ResultStore:
    """An SQLite result store, used by :func:`~dobadrc.studies.run_sweep` (``store=``).

    Parameters
    ----------
    path : str
        The database file (created if missing).  A file that is not a dobadrc store, or a
        damaged one, raises :class:`StoreError` and is not modified.
    description : dict, optional
        Readable specification of the sweep (the command line's settings), kept in ``sweeps``.
    append : bool
        Accept a store that holds another sweep; this sweep's runs are added under their own
        keys (runs it shares with the stored ones are not computed again).
    resume : bool
        Require the store to hold this very sweep already.

    Notes
    -----
    The sweep protocol (called by ``run_sweep``): :meth:`begin` (which runs are stored),
    :meth:`key_of`, :meth:`add` (one transaction per chunk), :meth:`row_of`, :meth:`finish`.
    """

    def __init__(self, path, description=None, append=False, resume=False):
        _check_file(path)
        self._lock = _lock_store(path)  # one sweep at a time writes a store
        self.path, self.description = path, dict(description or {})
        self.append, self.resume = append, resume
        self.skipped = self.computed = 0
        self.sweep_id = self._session = None
        try:
            self.con = sqlite3.connect(path, timeout=60.0, isolation_level=None)
            self.con.execute("PRAGMA journal_mode=WAL")
            self.con.execute("PRAGMA synchronous=NORMAL")
            with self._tx():
                for stmt in filter(str.strip, _TABLES.split(";")):
                    self.con.execute(stmt)
                self.con.execute("INSERT OR IGNORE INTO store_info VALUES ('format', ?)", (FORMAT,))
                self.con.execute("INSERT OR IGNORE INTO store_info VALUES ('schema', ?)", (SCHEMA,))
                self.con.execute("INSERT OR IGNORE INTO store_info VALUES ('created', ?)",
                                 (repr(time.time()),))  # fmt: skip
        except sqlite3.Error as exc:
            os.close(self._lock)
            raise StoreError(f"cannot open --store {path}: {exc}") from None

    # -------------------------------------------------------------------------- plumbing
    @contextlib.contextmanager
    def _tx(self):
        """One transaction (the connection runs in autocommit mode otherwise); a write that
        fails (a full disk, a file system gone read-only) is one line, and every chunk
        committed before it is kept."""
        try:
            self.con.execute("BEGIN IMMEDIATE")
            try:
                yield
            except BaseException:
                self.con.execute("ROLLBACK")
                raise
            self.con.execute("COMMIT")
        except sqlite3.Error as exc:
            with contextlib.suppress(sqlite3.Error):
                self.con.execute("ROLLBACK")
            raise StoreError(f"--store {self.path}: cannot write ({exc}); every chunk "
                             "committed before is kept (rerun to resume)") from None  # fmt: skip

    def close(self) -> None:
        """Close the connection (every commit is already on disk) and release the lock."""
        self.con.close()
        os.close(self._lock)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # -------------------------------------------------------------------------- protocol
    def begin(self, job, points) -> dict:
        """Key every point, find or create this sweep, and return ``{index: row}`` of the
        points whose runs are stored already (their point columns taken from the point)."""
        base = base_digest(job)
        self._keys = [point_key(base, p) for p in points]
        self._index = {k: i for i, k in enumerate(self._keys)}
        spec_hash = hashlib.sha256("\n".join(sorted(set(self._keys))).encode()).hexdigest()
        row = self.con.execute("SELECT id FROM sweeps WHERE spec_hash = ? ORDER BY id LIMIT 1",
                               (spec_hash,)).fetchone()  # fmt: skip
        others = self.con.execute("SELECT COUNT(*), SUM(runs) FROM sweeps WHERE spec_hash != ?",
                                  (spec_hash,)).fetchone()  # fmt: skip
        if row is None and self.resume:
            raise StoreError(f"--resume: {self.path} does not hold this sweep")
        if row is None and others[0] and not self.append:
            raise StoreError(
                f"--store {self.path} holds another sweep ({others[0]} sweep(s), {others[1]} "
                "runs planned); give another --store, or --append to add these runs to it"
            )
        from .._version import __version__

        cols = job.columns(any(p.sample >= 0 for p in points))
        now = time.time()
        with self._tx():
            if row is None:
                cur = self.con.execute(
                    "INSERT INTO sweeps(spec_hash, spec, columns, runs, started, version) "
                    "VALUES (?, ?, ?, ?, ?, ?)",
                    (spec_hash, json.dumps(self.description, default=str), json.dumps(cols),
                     len(set(self._keys)), now, __version__),
                )  # fmt: skip
                self.sweep_id = cur.lastrowid
            else:
                self.sweep_id = row[0]
        stored = self._stored(self._keys)
        found = {i: self._with_point(stored[k], points[i]) for i, k in enumerate(self._keys)
                 if k in stored}  # fmt: skip
        self.skipped = len(found)
        with self._tx():
            cur = self.con.execute("INSERT INTO sessions(sweep_id, started, skipped) VALUES "
                                   "(?, ?, ?)", (self.sweep_id, now, self.skipped))  # fmt: skip
            self._session = cur.lastrowid
        self._stored_rows = stored
        return found

    def _stored(self, keys) -> dict:
        out = {}
        uniq = list(dict.fromkeys(keys))
        for k in range(0, len(uniq), 500):
            part = uniq[k : k + 500]
            q = f"SELECT run_key, row FROM runs WHERE run_key IN ({','.join('?' * len(part))})"
            out.update((key, json.loads(r)) for key, r in self.con.execute(q, part))
        return out

    @staticmethod
    def _with_point(row: dict, point) -> dict:
        row = dict(row)
        row.update(scheme=point.scheme or "", beta_scale=point.beta_scale, **point.params)
        if point.sample >= 0:
            row["sample"] = point.sample
        return row

    def key_of(self, i: int) -> str:
        """The run key of point ``i`` of the sweep begun."""
        return self._keys[i]

    def add(self, items) -> None:
        """Commit ``(key, point, row)`` items in one transaction."""
        now = time.time()
        index = self._index
        values = []
        for key, point, row in items:
            row = {k: _plain(v) for k, v in row.items()}
            self._stored_rows[key] = row
            values.append((key, self.sweep_id, index[key], point.scheme or "",
                           point.beta_scale, point.sample, int(bool(row.get("stable"))),
                           json.dumps(row), now))  # fmt: skip
        with self._tx():
            self.con.executemany("INSERT OR IGNORE INTO runs VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
                                 values)  # fmt: skip
            self.con.execute("UPDATE sessions SET computed = computed + ? WHERE id = ?",
                             (len(values), self._session))  # fmt: skip
        self.computed += len(values)

    def row_of(self, i: int, point) -> dict:
        """The stored row of point ``i`` (a run computed under another index of the sweep)."""
        return self._with_point(self._stored_rows[self._keys[i]], point)

    def finish(self) -> None:
        """Record the end of the session and, once every run is stored, of the sweep."""
        now = time.time()
        missing = len(set(self._keys) - set(self._stored_rows))
        with self._tx():
            self.con.execute("UPDATE sessions SET finished = ? WHERE id = ?",
                             (now, self._session))  # fmt: skip
            if not missing:
                self.con.execute("UPDATE sweeps SET finished = ? WHERE id = ? AND finished IS "
                                 "NULL", (now, self.sweep_id))  # fmt: skip

    # -------------------------------------------------------------------------- reading
    def count(self) -> int:
        """Number of stored runs."""
        return self.con.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
