"""Every CSV the project writes reads back through ``csv`` and pandas to the columns it wrote,
whatever the channels and parameters are called; text a spreadsheet would run is defused.

Independent references: Python's ``csv`` reader and ``pandas.read_csv`` (RFC 4180 readers),
the field counts of every record, and the header the writer was given."""

import csv
import io
import json

import numpy as np
import pandas as pd
import pytest

from dobadrc import _csv
from dobadrc.cli import main

from ..configs import LTI_TOML as LTI

AWKWARD = ["y", "a,b", 'say "hi"', "two\nlines", "=cmd|calc", "@sum", "+1", "-x"]


def _read_back(path):
    text = path.read_text()
    records = list(csv.reader(io.StringIO(text)))
    assert len({len(r) for r in records}) == 1, "every record has the header's field count"
    df = pd.read_csv(path, keep_default_na=False)
    assert list(df.columns) == records[0]
    assert len(df) == len(records) - 1
    return records, df


@pytest.mark.parametrize(
    "value",
    [
        1.0,
        -2.5e-300,
        np.float64(0.1),
        3,
        np.int64(7),
        True,
        None,
        np.nan,
        "plain",
        "a,b",
        "=1+1",
        "-",
        'q"q',
        "x\ny",
    ],
)
def test_a_cell_round_trips_through_csv(value):
    (back,) = list(csv.reader(io.StringIO(_csv.line([value]))))
    text = _csv.cell(value)
    assert back == [text]
    if isinstance(value, float | np.floating) and value == value:
        assert float(back[0]) == value  # exact
    if isinstance(value, str) and value[:1] in "=+-@":
        assert back[0] == "'" + value  # not a formula for a spreadsheet


@pytest.mark.parametrize("name", AWKWARD)
def test_run_and_sweep_csv_of_an_lti_plant_with_an_awkward_channel_name(tmp_path, name):
    cfg = tmp_path / "lti.toml"
    cfg.write_text(LTI.replace('"NAME"', json.dumps(name)))
    out = tmp_path / "run"
    assert main(["run", str(cfg), "--out", str(out)]) == 0
    records, df = _read_back(out / "signals.csv")
    assert records[0][0] == "t" and any(h.startswith(_csv.cell(name)) for h in records[0])
    sw = tmp_path / "sweep"
    store = tmp_path / "s.sqlite"
    argv = ["sweep", "--config", str(cfg), "--beta-scales", "1", "--monte-carlo", "2",
            "--scheme", "dob_adrc", "--out", str(sw), "--store", str(store),
            "--workers", "1"]  # fmt: skip
    assert main(argv) == 0
    records, df = _read_back(sw / "sweep.csv")
    header = records[0]
    assert "A[0,0]" in header and "B[1,0]" in header  # the LTI plant's parameters, quoted
    a10 = df["A[1,0]"].astype(float)
    assert np.all((a10 > -1.1) & (a10 < -0.9)) and a10.nunique() == 2  # +-10 % of -1
    assert df["beta_scale"].astype(float).tolist() == [1.0, 1.0]
    assert [r[header.index("stable")] for r in records[1:]] == ["true", "true"]
    assert f"ISE_{name}" in header
    exported = tmp_path / "export.csv"
    assert main(["results", str(store), "--csv", str(exported)]) == 0
    records2, df2 = _read_back(exported)
    assert records2[0][:-1] == header and records2[0][-1] == "run_key"
    assert df2["A[1,0]"].astype(float).tolist() == a10.tolist()


@pytest.mark.parametrize(
    "param", ["scheme", "stable", "status", "beta_scale", "sample", "t_end", "ISE_y", "run_key"]
)
def test_a_parameter_named_like_a_result_column_is_refused(tmp_path, capsys, param):
    plant = tmp_path / "p.py"
    plant.write_text(
        "def f(t, x, u, p):\n    return [x[1], p[0] * u[0] - x[1]]\n"
        "def h(t, x, u, p):\n    return [x[0]]\n"
    )
    cfg = tmp_path / "c.toml"
    cfg.write_text(LTI.replace('kind = "lti"\nA = [[0.0, 1.0], [-1.0, -0.5]]\nB = [[0.0], '
                               '[2.0]]\nC = [[1.0, 0.0]]',
                               f'kind = "python"\nfile = "p.py"\nrhs = "f"\noutput = "h"\n'
                               f'x0 = [0.0, 0.0]\n[plant.params]\n"{param}" = 2.0'
                               ).replace('"NAME"', '"y"'))  # fmt: skip
    argv = ["sweep", "--config", str(cfg), "--beta-scales", "1:1:1",
            "--out", str(tmp_path / "o"), "--workers", "1"]  # fmt: skip
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"plant parameter {param!r}" in err[0] and "rename" in err[0]
