"""Reading result stores (``dobadrc sweep --store PATH``).

>>> import dobadrc.results
>>> df = dobadrc.results.load("study.sqlite")          # doctest: +SKIP
>>> df.groupby("scheme")["stable"].mean()               # doctest: +SKIP

:func:`load` returns the runs as a pandas DataFrame (the columns of ``sweep.csv`` plus
``run_key``); :func:`summary` the stable fraction and ISE quantiles per scheme and every
sweep's specification and times; :func:`write_csv` the ``sweep.csv`` format.
"""

from .store._tables import columns, iter_rows, load, summary, write_csv

__all__ = ["columns", "iter_rows", "load", "summary", "write_csv"]
