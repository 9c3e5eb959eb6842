"""Result store and scale-out of sweeps: an SQLite store keyed by run (resume, nothing
computed twice), a Dask executor, and export to pandas / CSV / Parquet.

::

    from dobadrc.store import open_store, DaskExecutor
    with open_store("study.sqlite") as store, DaskExecutor("local:2") as dask:
        run_sweep(scenario, points, store=store, executor=dask)
"""

from ._dask import DaskExecutor, parse_dask_address
from ._keys import canonical, digest, point_key
from ._sqlite import ResultStore, StoreError, open_store
from ._tables import load, summary

__all__ = [
    "DaskExecutor",
    "ResultStore",
    "StoreError",
    "canonical",
    "digest",
    "load",
    "open_store",
    "parse_dask_address",
    "point_key",
    "summary",
]
