"""numba dispatchers whose disk cache survives the process: :func:`stable_njit`.

numba keys the cache of a *closure* (a function made inside a factory: the loop's right-hand
side over its reference and disturbance helpers, the crane's dynamics over its mass-matrix
helpers, the adapter around a user's plant function) on the pickled closure variables, and a
dispatcher pickles with its ``uuid``, random per process.  So every closure over a compiled
function missed the cache in every new process and was compiled again: 7.3 s before the
first crane run of each ``dobadrc`` command, measured, against 0.03 s for the run itself.
A uuid derived from what the dispatcher compiles (module, name, line, bytecode, closure
contents, options) is the same in every process and differs between different functions.
"""

from __future__ import annotations

import hashlib

import numpy as np

__all__ = ["stable_njit", "stable_uuid"]


def _digest(value) -> str:
    """A text naming ``value`` the same way in every process (for closure contents)."""
    if hasattr(value, "py_func") and hasattr(value, "_uuid"):  # a dispatcher
        return value._uuid
    if isinstance(value, np.ndarray):
        return hashlib.sha256(value.tobytes()).hexdigest() + str(value.dtype) + str(value.shape)
    if isinstance(value, (int, float, str, bool, bytes, type(None))):
        return repr(value)
    if isinstance(value, tuple):
        return "(" + ",".join(_digest(v) for v in value) + ")"
    code = getattr(value, "__code__", None)
    if code is not None:  # a plain function: its name and bytecode
        return f"{value.__module__}.{value.__qualname__}:{hashlib.sha256(code.co_code).hexdigest()}"
    return type(value).__qualname__


def stable_uuid(fn, options: dict, extra: str = "") -> str:
    """The uuid :func:`stable_njit` gives the dispatcher of ``fn`` compiled with ``options``."""
    code = fn.__code__
    parts = [
        getattr(fn, "__module__", ""),
        fn.__qualname__,
        str(code.co_firstlineno),
        hashlib.sha256(code.co_code).hexdigest(),
        repr(sorted(options.items())),
        extra,
    ]
    parts += [_digest(c.cell_contents) for c in fn.__closure__ or ()]
    return "dobadrc-" + hashlib.sha256("|".join(parts).encode()).hexdigest()[:32]


def stable_njit(extra: str = "", **options):
    """``numba.njit(**options)`` with the uuid of :func:`stable_uuid` (``extra``: more text
    to tell apart functions whose code and closure alone do not, such as a source hash)."""
    import numba

    def wrap(fn):
        disp = numba.njit(**options)(fn)
        disp._set_uuid(stable_uuid(fn, options, extra))
        return disp

    return wrap
