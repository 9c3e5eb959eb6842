"""Reading a result store: rows as a pandas DataFrame, CSV / Parquet export, a summary.

The store is opened read-only (it is never modified by reading) and checked first: a file
that is not a dobadrc store raises :class:`~dobadrc.store.StoreError`.
"""

from __future__ import annotations

import json
import os
import sqlite3

import numpy as np

from .. import _csv
from ._sqlite import StoreError, _check_file, ro_uri

__all__ = ["columns", "iter_rows", "load", "summary", "write_csv"]


def _connect(path: str):
    if not os.path.isfile(path):
        raise StoreError(f"no result store at {path}")
    _check_file(path)
    if os.path.getsize(path) == 0:
        raise StoreError(f"{path} is empty: not a dobadrc result store")
    return sqlite3.connect(ro_uri(path), uri=True)


def columns(path: str) -> list:
    """The export columns: those of every stored sweep's ``sweep.csv`` (first sweep first,
    new ones appended in order), then ``run_key``."""
    con = _connect(path)
    try:
        out: list = []
        for (cols,) in con.execute("SELECT columns FROM sweeps ORDER BY id"):
            out += [c for c in json.loads(cols) if c not in out]
    finally:
        con.close()
    return out + ["run_key"]


def iter_rows(path: str):
    """Every stored run as a dict (with its ``run_key``), by sweep and point order."""
    con = _connect(path)
    try:
        q = "SELECT run_key, row FROM runs ORDER BY sweep_id, idx"
        for key, row in con.execute(q):
            try:
                yield {**json.loads(row), "run_key": key}
            except (json.JSONDecodeError, TypeError) as exc:
                raise StoreError(f"{path}: the stored row of run {key} is damaged ({exc}); "
                                 "the store was left as it is") from None  # fmt: skip
    finally:
        con.close()


def load(path: str):
    """The store's runs as a :class:`pandas.DataFrame` (columns as :func:`columns`; a column a
    run lacks is NaN)."""
    import pandas as pd

    cols = columns(path)
    return pd.DataFrame.from_records(list(iter_rows(path)), columns=cols)


def write_csv(path: str, out: str) -> int:
    """Write the runs as CSV in ``sweep.csv``'s format (``true``/``false``, floats exactly);
    returns the number of rows."""
    from .._files import atomic_write
    from ..studies._sweep import csv_line

    cols = columns(path)
    n = 0

    def write(tmp):
        nonlocal n
        with open(tmp, "w") as fh:
            fh.write(_csv.line(cols))
            for r in iter_rows(path):
                fh.write(csv_line(r, cols) + "\n")
                n += 1

    atomic_write(out, write)
    return n


def summary(path: str) -> dict:
    """Runs, sweeps (specification, planned and stored runs, start/end times, sessions) and,
    per scheme, the stable fraction and ISE quantiles of the stable runs."""
    con = _connect(path)
    try:
        sweeps = []
        q = "SELECT id, spec, runs, started, finished, version FROM sweeps ORDER BY id"
        for sid, spec, runs, t0, t1, ver in con.execute(q).fetchall():
            stored = con.execute("SELECT COUNT(*) FROM runs WHERE sweep_id = ?", (sid,))
            sessions = con.execute("SELECT COUNT(*) FROM sessions WHERE sweep_id = ?", (sid,))
            sweeps.append({"id": sid, "spec": json.loads(spec), "planned_runs": runs,
                           "computed_runs": stored.fetchone()[0], "started": t0,
                           "finished": t1, "sessions": sessions.fetchone()[0],
                           "version": ver})  # fmt: skip
    finally:
        con.close()
    per: dict = {}
    total = 0
    for row in iter_rows(path):
        total += 1
        e = per.setdefault(row.get("scheme") or "", {"runs": 0, "tracked": 0, "stable": 0,
                                                     "_ise": {}})  # fmt: skip
        e["runs"] += 1
        e["tracked"] += bool(row.get("tracked"))
        if row.get("stable"):
            e["stable"] += 1
            for k, v in row.items():
                if k.startswith("ISE_") and v is not None:
                    e["_ise"].setdefault(k, []).append(float(v))
    for e in per.values():
        e["stable_fraction"] = e["stable"] / e["runs"]
        for k, vals in e.pop("_ise").items():
            v = np.asarray(vals)
            e[k] = {name: float(np.percentile(v, q)) for name, q in
                    (("p05", 5), ("median", 50), ("p95", 95), ("max", 100))}  # fmt: skip
    return {"store": os.path.abspath(path), "runs": total, "sweeps": sweeps, "per_scheme": per}
