"""Reading TOML files with errors that name the file and say what is wrong (one line), and
writing the simple TOML dobadrc produces (standard-library ``tomllib`` only reads)."""

from __future__ import annotations

import json
import math
import tomllib

import numpy as np

__all__ = ["dumps", "read_toml"]


def read_toml(path: str) -> dict:
    """The parsed file; ``ValueError`` if it is missing, unreadable or not valid TOML."""
    try:
        with open(path, "rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        raise ValueError(f"config file {path} not found") from None
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"config file {path} is not valid TOML: {exc}") from None
    except OSError as exc:
        raise ValueError(f"cannot read config file {path}: {exc.strerror}") from None


def dumps(data: dict) -> str:
    """``data`` as TOML (tables, arrays of tables, numbers, strings, booleans, arrays of
    those): what :func:`read_toml` gives back, for the configs dobadrc writes (``tune``)."""
    out: list = []
    _table(data, "", out)
    return "\n".join(out).lstrip("\n") + "\n"


def _value(v) -> str:
    if isinstance(v, (bool, np.bool_)):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        v = float(v)  # numpy's repr names its type
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)  # a TOML basic string (JSON's escapes are TOML's)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def _key(k: str) -> str:
    return k if k.replace("_", "").replace("-", "").isalnum() else json.dumps(k)


def _is_tables(v) -> bool:
    return isinstance(v, list) and bool(v) and all(isinstance(x, dict) for x in v)


def _table(d: dict, path: str, out: list) -> None:
    for k, v in d.items():
        if not isinstance(v, dict) and not _is_tables(v):
            out.append(f"{_key(k)} = {_value(v)}")
    for k, v in d.items():
        if isinstance(v, dict):
            out.append(f"\n[{path}{_key(k)}]")
            _table(v, f"{path}{_key(k)}.", out)
        elif _is_tables(v):
            for item in v:
                out.append(f"\n[[{path}{_key(k)}]]")
                _table(item, f"{path}{_key(k)}.", out)
