"""Plant functions as compiled C callbacks: the typed signature every compiled plant has,
the pointer view the engines index, and the compilation of a user's Python ``f``/``h``
(jitted, keyed by everything their code depends on, wrapped in an adapter that turns an
exception into NaN: a C callback cannot raise)."""

from __future__ import annotations

import numpy as np

__all__ = ["as_pointer", "kernel_signature"]


def _signature():
    from numba import types

    P = types.CPointer(types.float64)
    return types.void(types.float64, P, P, P, P)


_SIGNATURE = []


def kernel_signature():
    """``void(t, x*, u*, p*, out*)``: the numba signature of compiled plant functions (built
    on first use, so that importing dobadrc.plants does not import numba's typing)."""
    if not _SIGNATURE:
        _SIGNATURE.append(_signature())
    return _SIGNATURE[0]


def as_pointer(a):
    """In Python: ``a`` as a flat view (indexing ``a[i]`` as compiled code indexes the
    pointer); in compiled code: the data pointer of the (C-contiguous) array ``a``."""
    return np.ravel(a)


def _register_pointer_overload():
    from numba.extending import intrinsic, overload

    @intrinsic
    def _data_ptr(typingctx, a):
        from numba import types

        def codegen(context, builder, signature, args):
            return context.make_array(signature.args[0])(context, builder, args[0]).data

        return types.CPointer(a.dtype)(a), codegen

    @overload(as_pointer)
    def _ol(a):
        def impl(a):
            return _data_ptr(a)

        return impl


_register_pointer_overload()


def _cfunc(fn):
    import numba

    from .._numba import tolerate_stale_cache

    compiled = numba.cfunc(kernel_signature(), cache=True, error_model="numpy")(fn)
    return tolerate_stale_cache(compiled)


def _adapter(fn, nx, nu, npar, nout, key):
    """C callback around a jitted ``fn(t, x, u, p) -> array`` (``key``: its source hash)."""
    from numba import carray

    def adapted(t, xp, up, pp, outp):
        if len(key) == 0:  # keeps the source hash in the cache key of this closure
            return
        try:
            r = fn(t, carray(xp, nx), carray(up, nu), carray(pp, npar))
            for i in range(nout):
                outp[i] = r[i]
        except Exception:  # noqa: BLE001 - a C callback cannot raise: NaN stops the run,
            for i in range(nout):  # and the engine names the plant's error (PlantError)
                outp[i] = np.nan

    return _cfunc(adapted)


def _njit_cached(fn, key):
    """``fn`` jitted with numba's disk cache, or without it where numba cannot locate a cache
    for its source (a function pickled by value onto a Dask worker, typed at a prompt)."""
    from .._numba import stable_njit

    try:
        return stable_njit(extra=key, cache=True)(fn)
    except RuntimeError:  # "cannot cache function ...: no locator available"
        return stable_njit(extra=key)(fn)


def _compile_functions(f, h, nx, nu, npar, ny):
    import numba

    from .._numba import dependency_digest

    out = []
    for fn, n in ((f, nx), (h, ny)):
        is_disp = isinstance(fn, numba.core.dispatcher.Dispatcher)
        # the source of fn, of every function it calls and the module globals it reads
        # (compiled in as constants), so that an edit anywhere in them is a new cache entry
        key = dependency_digest(fn)
        # a dispatcher made here gets a uuid that is the same in every process, so that the
        # adapter closing over it hits numba's disk cache (dobadrc._numba); a dispatcher the
        # user made keeps its own (random) one: its adapter compiles once per process
        jf = fn if is_disp else _njit_cached(fn, key)
        out.append(_adapter(jf, nx, nu, npar, n, key))
    return tuple(out)
