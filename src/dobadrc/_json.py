"""Strict JSON for results: non-finite floats become ``null``."""

from __future__ import annotations

import math

__all__ = ["json_safe"]


def json_safe(obj):
    """Replace non-finite floats by ``None`` (strict JSON), recursively in dicts and lists."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(v) for v in obj]
    return obj
