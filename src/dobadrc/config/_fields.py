"""Checked reading of one TOML value: each error names the field (``channel[0].wn: ...``)."""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "as_index",
    "as_kind",
    "as_number",
    "as_table",
    "as_vector",
    "check_unknown",
    "field_error",
]


def field_error(field, msg):
    """The error naming ``field`` (``config channel[0].wn: ...``), to raise."""
    return ValueError(f"config {field}: {msg}")


def as_table(v, field):
    """``v`` if it is a TOML table (a dict)."""
    if not isinstance(v, dict):
        raise field_error(field, "must be a table")
    return v


def check_unknown(d, allowed, field):
    """Refuse a key of ``d`` that is not in ``allowed``, naming the known ones."""
    for k in d:
        if k not in allowed:
            raise field_error(
                f"{field}.{k}" if field else k, f"unknown key (known: {', '.join(sorted(allowed))})"
            )


def as_number(v, field, positive=False, *, infinite=False):
    """``v`` as a finite float (``positive``: also > 0; ``infinite``: ``inf`` and ``-inf``
    allowed too, never NaN); booleans are not numbers."""
    if isinstance(v, bool) or not isinstance(v, (int, float)) or math.isnan(v):
        raise field_error(field, f"must be a finite number (got {v!r})")
    if not infinite and not math.isfinite(v):
        raise field_error(field, f"must be a finite number (got {v!r})")
    if positive and v <= 0:
        raise field_error(field, f"must be > 0 (got {v!r})")
    return float(v)


def as_kind(d, field, default=None):
    """``d["kind"]`` as a string (``default`` when absent)."""
    v = d.get("kind", default)
    if not isinstance(v, str):
        raise field_error(f"{field}.kind" if field else "kind", f"must be a string (got {v!r})")
    return v


def as_vector(v, field):
    """A non-empty list of finite numbers, as a float array."""
    if not isinstance(v, list) or not v:
        raise field_error(field, f"must be a non-empty list of numbers (got {v!r})")
    return np.array([as_number(x, field) for x in v])


def as_index(v, field):
    """``v`` as an index: an integer >= 0 (not a boolean)."""
    if isinstance(v, bool) or not isinstance(v, int) or v < 0:
        raise field_error(field, f"must be an index >= 0 (got {v!r})")
    return v
