"""Run keys: a hash of everything that determines one run's result.

A run is fixed by its base scenario (plant with its parameters and functions, channels with
their tuning, references, disturbances, sampled-data settings, solver settings), the engine
and tolerances, the extra columns, the package version, and its sweep point (scheme, beta
scale, plant-parameter overrides).  :func:`canonical` turns such objects into plain JSON
(floats exactly, as ``float.hex``; functions by their code, constants, closures and the
globals they read), and :func:`digest` hashes that with SHA-256.  The same run gets the same
key in every process and on every machine with the same dobadrc and Python versions (a
function is keyed by its bytecode); any change of definition gives another key, so a store
never mixes two definitions under one key.

The Monte Carlo sample index is not part of the key: two points with the same parameters are
the same run (a sweep extended from N to 2N samples with the same seed reuses the first N).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import types

import numpy as np

__all__ = ["canonical", "digest", "point_key", "base_digest"]

_PLAIN = (types.ModuleType, type)
_CODE = (types.FunctionType, types.BuiltinFunctionType, np.ufunc)
#: packages whose functions are keyed by name: their code is fixed by the installed version
#: (dobadrc's own is in every key)
_VERSIONED = {"dobadrc", "numpy", "scipy", "numba", "control", "math", "builtins"}


def _code(co: types.CodeType) -> list:
    consts = [_code(c) if isinstance(c, types.CodeType) else canonical(c) for c in co.co_consts]
    return [co.co_name, co.co_code.hex(), consts, list(co.co_names), list(co.co_varnames)]


def _function(fn, seen) -> dict:
    if id(fn) in seen:  # recursion (a function reading itself through its globals)
        return {"function": fn.__qualname__, "recursive": True}
    seen = seen | {id(fn)}
    cells = [_value(c.cell_contents, seen) for c in (fn.__closure__ or ()) if _has(c)]
    name = f"{fn.__module__}.{fn.__qualname__}"
    if (fn.__module__ or "").split(".")[0] in _VERSIONED:  # code fixed by the version; what
        return {"function": name, "closure": cells}  # it wraps (a user's function) is not
    g = fn.__globals__
    names = [n for n in fn.__code__.co_names if n in g]
    read = {n: _value(g[n], seen) for n in sorted(names) if not isinstance(g[n], _PLAIN)}
    return {
        "function": name,
        "code": _code(fn.__code__),
        "defaults": canonical(fn.__defaults__ or ()),
        "closure": cells,
        "globals": read,
    }


def _has(cell) -> bool:
    try:
        cell.cell_contents  # noqa: B018
    except ValueError:  # an empty cell
        return False
    return True


def _value(obj, seen):
    if isinstance(obj, types.FunctionType):
        return _function(obj, seen)
    if hasattr(obj, "py_func") and callable(obj):  # a numba dispatcher: its Python source
        return _function(obj.py_func, seen)
    if isinstance(obj, _CODE[1:]):
        return {"builtin": getattr(obj, "__qualname__", getattr(obj, "__name__", repr(obj)))}
    return canonical(obj, seen)


def canonical(obj, seen=frozenset()):
    """``obj`` as plain JSON data that determines it: floats as ``"f" + float.hex()`` (exact,
    NaN and inf included), arrays with shape and dtype, dataclasses and objects by type and
    public fields (names starting with ``_`` are caches), functions by their code.

    Raises ``TypeError`` for an object it cannot describe (rather than keying it by its
    ``id``, which would change from process to process).
    """
    if obj is None or isinstance(obj, (bool, str)):
        return obj
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return "f" + float(obj).hex()
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, np.ndarray):
        return {"ndarray": [list(obj.shape), obj.dtype.str, [canonical(v) for v in obj.ravel()]]}
    if isinstance(obj, (list, tuple)):
        return [canonical(v, seen) for v in obj]
    if isinstance(obj, (set, frozenset)):
        return {"set": sorted(json.dumps(canonical(v, seen)) for v in obj)}
    if isinstance(obj, complex):
        return {"complex": [canonical(obj.real), canonical(obj.imag)]}
    if isinstance(obj, bytes):
        return {"bytes": obj.hex()}
    if obj is Ellipsis:
        return {"ellipsis": True}
    if isinstance(obj, dict):
        items = sorted((json.dumps(canonical(k, seen)), canonical(v, seen)) for k, v in obj.items())
        return {"dict": items}
    if isinstance(obj, _CODE) or (hasattr(obj, "py_func") and callable(obj)):
        return _value(obj, seen)  # functions, builtins, numba dispatchers
    kind = f"{type(obj).__module__}.{type(obj).__qualname__}"
    if dataclasses.is_dataclass(obj):
        fields = {f.name: getattr(obj, f.name) for f in dataclasses.fields(obj)}
    elif hasattr(obj, "__dict__"):
        fields = dict(vars(obj))
    else:
        raise TypeError(f"cannot describe a {kind} for a run key")
    public = {k: v for k, v in fields.items() if not k.startswith("_")}
    return {"type": kind, "fields": canonical(public, seen)}


def digest(obj) -> str:
    """SHA-256 (hex) of :func:`canonical` ``(obj)``."""
    text = json.dumps(canonical(obj), separators=(",", ":"), sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


def base_digest(job) -> str:
    """Digest of what every run of a sweep shares (a :class:`~dobadrc.studies.SweepJob`
    without its thread count, which does not change a result): scenario, engine, tolerances,
    extra columns and their function, and the dobadrc version."""
    from .._version import __version__

    return digest(
        {
            "scenario": job.scenario,
            "engine": job.engine,
            "rtol": job.rtol,
            "atol": job.atol,
            "extra": job.extra,
            "columns_extra": list(job.columns_extra),
            "version": __version__,
        }
    )


def point_key(base: str, point) -> str:
    """The run key of ``point`` (a :class:`~dobadrc.studies.SweepPoint`) in a sweep whose
    shared part has digest ``base``."""
    spec = {"base": base, "scheme": point.scheme, "beta_scale": point.beta_scale,
            "params": point.params}  # fmt: skip
    return digest(spec)
