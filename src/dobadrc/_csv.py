"""The one CSV dialect of every file dobadrc writes (``sweep.csv``, ``signals.csv``,
``results --csv``, the Bode tables, ``pareto.csv``).

RFC 4180: fields holding a comma, a quote or a line break are quoted (quotes doubled), so
that ``csv`` and pandas read back exactly the columns written, whatever a channel or
parameter is called.  Numbers are written exactly (the shortest ``repr`` of the double,
also for numpy scalars), booleans as ``true``/``false``, ``None`` as an empty cell.  A text
cell that a spreadsheet would run as a formula (starting with ``= + - @``, a tab or a
carriage return) gets a leading ``'``, as OWASP advises against CSV injection; numbers are
never text here, so a negative number is untouched.
"""

from __future__ import annotations

import csv
import io

import numpy as np

__all__ = ["cell", "line", "table"]

_FORMULA = ("=", "+", "-", "@", "\t", "\r")


def cell(v, nan: str = "nan") -> str:
    """One value as CSV text (before quoting); ``nan`` is how a NaN is written."""
    if v is None:
        return ""
    if isinstance(v, bool | np.bool_):
        return "true" if v else "false"
    if isinstance(v, int | np.integer):
        return str(int(v))
    if isinstance(v, float | np.floating):
        v = float(v)
        return nan if v != v else repr(v)
    s = str(v)
    return "'" + s if s.startswith(_FORMULA) else s


def line(values, nan: str = "nan") -> str:
    """One CSV record of ``values``, quoted where needed, with its ``\\n``."""
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerow([cell(v, nan) for v in values])
    return buf.getvalue()


def table(columns, rows, nan: str = "nan") -> str:
    """A header of ``columns`` and one record per row (a sequence of values)."""
    return line(columns) + "".join(line(r, nan) for r in rows)
