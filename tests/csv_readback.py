"""Every CSV the project writes reads back to the same columns with the csv module and pandas."""

import csv


def assert_reads_back(path) -> list:
    """Check ``path`` with both readers (same header, every row as wide as the header, the same
    cells); return the rows as dicts."""
    import pandas as pd

    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    header, body = rows[0], rows[1:]
    assert len(set(header)) == len(header), header  # no repeated column name
    assert all(len(r) == len(header) for r in body), [len(r) for r in body][:5]
    frame = pd.read_csv(path, dtype=str, keep_default_na=False)
    assert list(frame.columns) == header
    assert frame.values.tolist() == body
    return [dict(zip(header, r, strict=True)) for r in body]
