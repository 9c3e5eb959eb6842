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

__all__ = [
    "dependency_digest",
    "stable_njit",
    "stable_uuid",
    "stamp_with_dependencies",
    "tolerate_stale_cache",
]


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


def _code_text(code) -> str:
    """What a code object computes: its bytecode, the names and constants it reads, its
    nested code objects (comprehensions, inner functions) likewise; no line numbers, so an
    edited comment or docstring elsewhere in the file changes nothing."""
    parts = [code.co_code.hex(), repr(code.co_names), repr(code.co_varnames)]
    for c in code.co_consts:
        parts.append(_code_text(c) if hasattr(c, "co_code") else repr(c))
    return "|".join(parts)


def _names_read(code) -> set:
    names = set(code.co_names)
    for c in code.co_consts:
        if hasattr(c, "co_names"):  # nested functions, comprehensions
            names |= _names_read(c)
    return names


def dependency_digest(fn) -> str:
    """A hash of everything the compiled code of ``fn`` depends on: its code (bytecode, names
    and constants), the module globals it reads (values of numbers, strings, arrays and
    tuples; the code of the functions and numba dispatchers it calls, followed recursively;
    a module's name and version), the contents of its closure, and the numba and dobadrc versions.

    numba compiles a global's value into the code as a constant, so a plant whose cache key
    held the source of ``f`` alone kept returning the old result after ``GAIN = 1.0`` became
    ``5.0`` in its file, or a helper's body changed.
    """
    import numba

    from ._version import __version__

    parts = [f"numba {numba.__version__}", f"dobadrc {__version__}"]
    seen: set = set()

    def visit(f):
        f = getattr(f, "py_func", f)  # a dispatcher: its Python function
        if id(f) in seen or getattr(f, "__code__", None) is None:
            return
        seen.add(id(f))
        parts.append(f"{getattr(f, '__module__', '')}.{f.__qualname__}:{_code_text(f.__code__)}")
        for c in f.__closure__ or ():
            try:
                v = c.cell_contents
            except ValueError:  # an empty cell
                continue
            value(v)
        g = getattr(f, "__globals__", {})
        for name in sorted(_names_read(f.__code__)):
            if name in g:
                parts.append(f"global {name}")
                value(g[name])

    def value(v):
        if hasattr(v, "__code__") or hasattr(v, "py_func"):
            visit(v)
        elif isinstance(v, type(numba)):  # a module: its name and version
            parts.append(f"module {v.__name__} {getattr(v, '__version__', '')}")
        elif isinstance(v, tuple | list):
            parts.append(f"{type(v).__name__}[{len(v)}]")
            for x in v:
                value(x)
        else:
            parts.append(_digest(v) if not isinstance(v, type) else v.__qualname__)

    visit(fn)
    return hashlib.sha256("\n".join(parts).encode()).hexdigest()


def stable_uuid(fn, options: dict, extra: str = "") -> str:
    """The uuid :func:`stable_njit` gives the dispatcher of ``fn`` compiled with ``options``."""
    code = fn.__code__
    parts = [
        getattr(fn, "__module__", "") or "",
        fn.__qualname__,
        str(code.co_firstlineno),
        hashlib.sha256(code.co_code).hexdigest(),
        repr(sorted(options.items())),
        extra,
    ]
    parts += [_digest(c.cell_contents) for c in fn.__closure__ or ()]
    return "dobadrc-" + hashlib.sha256("|".join(parts).encode()).hexdigest()[:32]


def tolerate_stale_cache(compiled):
    """Make a cache index that cannot be read a cache miss (``compiled``: a numba dispatcher
    or cfunc with ``cache=True``; returned).

    numba unpickles a function's index before it compares the source's stamp, so an index
    written by an older dobadrc, whose types lived in a module since moved or renamed, raised
    ``ModuleNotFoundError`` in the first run after an upgrade (seen when ``dobadrc.simulation``
    was split).  Such an index is now treated as empty: the function compiles and the index is
    written anew.
    """
    import pickle

    cache_file = getattr(getattr(compiled, "_cache", None), "_cache_file", None)
    load = getattr(cache_file, "_load_index", None)
    if load is None:
        return compiled

    def load_index():
        try:
            return load()
        except (ImportError, AttributeError, EOFError, pickle.UnpicklingError):
            return {}

    cache_file._load_index = load_index
    return compiled


def stamp_with_dependencies(compiled, fn):
    """Make the disk cache of ``compiled`` (a numba dispatcher with ``cache=True``) stale
    when anything ``fn`` depends on changes (returned).

    numba's cache index is stamped with the modification time and size of the file that
    defines the function, and of no other: an engine kernel whose callee in another module
    was edited (a changed stepper, right-hand side or tableau) kept loading the old machine
    code, seen when a new integrator's step was changed and the runs did not move.  The
    stamp is now that file stamp and :func:`dependency_digest` of ``fn`` (about 1 ms),
    computed when the index is first read or written.
    """
    cache_file = getattr(getattr(compiled, "_cache", None), "_cache_file", None)
    if cache_file is None or "_source_stamp" not in vars(cache_file):
        return compiled
    base = type(cache_file)

    class Stamped(base):
        @property
        def _source_stamp(self):
            d = vars(self)
            if "_dobadrc_stamp" not in d:
                d["_dobadrc_stamp"] = (d["_file_stamp"], dependency_digest(fn))
            return d["_dobadrc_stamp"]

    Stamped.__name__ = Stamped.__qualname__ = base.__name__
    vars(cache_file)["_file_stamp"] = vars(cache_file).pop("_source_stamp")
    cache_file.__class__ = Stamped
    return compiled


def stable_njit(extra: str = "", **options):
    """``numba.njit(**options)`` with the uuid of :func:`stable_uuid` (``extra``: more text
    to tell apart functions whose code and closure alone do not, such as a source hash);
    a disk cache (``cache=True``) is stamped with every dependency
    (:func:`stamp_with_dependencies`)."""
    import numba

    def wrap(fn):
        disp = numba.njit(**options)(fn)
        disp._set_uuid(stable_uuid(fn, options, extra))
        if options.get("cache"):
            stamp_with_dependencies(disp, fn)
        return tolerate_stale_cache(disp)

    return wrap
