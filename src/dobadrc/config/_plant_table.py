"""The ``[plant]`` table of a config: a Python file or module, an LTI system, or a built-in
plant with its parameters (a config is code where it names a Python file: see
:mod:`dobadrc.config._parser`)."""

from __future__ import annotations

import importlib
import importlib.util
import os
import sys

import numpy as np

from .._files import protect
from ..plants import BUILTIN, Plant
from ._fields import as_index, as_kind, as_number, as_table, as_vector, check_unknown, field_error
from ._schema import table

__all__ = ["plant_from_table"]


def _load_module(pl, base_dir):
    if "file" in pl:
        path = pl["file"]
        if not isinstance(path, str):
            raise field_error("plant.file", "must be a path")
        path = os.path.join(base_dir, path)
        if not os.path.isfile(path):
            raise field_error("plant.file", f"{path} does not exist")
        protect(path)  # an input of the running command: no writer replaces it
        name = "dobadrc_user_" + os.path.splitext(os.path.basename(path))[0]
        spec = importlib.util.spec_from_file_location(name, path)
        mod = importlib.util.module_from_spec(spec)
        sys.modules[name] = mod
        try:
            # the file's code run directly, not through importlib's loader: Ctrl-C during a
            # slow plant import is then raised at once (the console script holds an
            # interrupt back only inside the import machinery, where raising is unsafe)
            with open(path, "rb") as fh:
                code = compile(fh.read(), path, "exec")
            exec(code, mod.__dict__)  # noqa: S102 - a config's plant file is code (module doc)
        except SystemExit as exc:  # a plant file's sys.exit() ends no dobadrc command
            raise field_error("plant.file", f"{path} called sys.exit({exc.code!r}) while it was "
                       "imported") from None  # fmt: skip
        except Exception as exc:
            raise field_error("plant.file", f"{path} failed to import: {exc}") from None
        return mod
    if "module" in pl:
        if not isinstance(pl["module"], str):
            raise field_error("plant.module", "must be a module name")
        if pl["module"].split(".")[0] in sys.stdlib_module_names:
            raise field_error("plant.module", f"{pl['module']!r} is a module of Python's standard "
                       "library, not a plant (a config's module is imported and run)")  # fmt: skip
        try:
            return importlib.import_module(pl["module"])
        except SystemExit as exc:
            msg = f"{pl['module']!r} called sys.exit({exc.code!r}) while it was imported"
            raise field_error("plant.module", msg) from None
        except Exception as exc:
            raise field_error("plant.module", f"cannot import {pl['module']!r}: {exc}") from None
    raise field_error("plant", 'kind "python" needs file or module')


def plant_from_table(pl, base_dir, need_inputs=1) -> Plant:
    """The :class:`~dobadrc.Plant` of a config's ``[plant]`` table ``pl`` (files relative to
    ``base_dir``; ``need_inputs``: the inputs the channels and disturbances address)."""
    pl = as_table(pl, "plant")
    kind = as_kind(pl, "plant")
    params = as_table(pl.get("params", {}), "plant.params")
    for k, v in params.items():
        as_number(v, f"plant.params.{k}")
    x0 = pl.get("x0")
    if x0 is not None:
        x0 = as_vector(x0, "plant.x0")
    if not isinstance(pl.get("name", ""), str):
        raise field_error("plant.name", f"must be a string (got {pl['name']!r})")
    if kind == "python":
        check_unknown(pl, table("plant_python").names(), "plant")
        mod = _load_module(pl, base_dir)
        fns = []
        for key in ("rhs", "output"):
            if key not in pl:
                raise field_error(f"plant.{key}", "missing (name of a function in the plant file)")
            fn = getattr(mod, str(pl[key]), None)
            if not callable(fn):
                raise field_error(f"plant.{key}", f"no function {pl[key]!r} in the plant file")
            fns.append(fn)
        if x0 is None and isinstance(pl.get("states"), list):  # named: at rest at 0
            x0 = np.zeros(len(pl["states"]))
        if x0 is None:
            raise field_error("plant.x0", "missing (the initial state, or the states' names, "
                              "fixes the number of states)")  # fmt: skip
        x0 = np.asarray(x0, dtype=float)
        p = np.array(list(params.values()), dtype=float)
        try:
            y = np.asarray(fns[1](0.0, x0.copy(), np.zeros(64), p), dtype=float)
            nu = _count_inputs(fns[0], x0, p)
        except ValueError:
            raise
        except Exception as exc:
            raise field_error("plant.output", f"failed at x0: {exc}") from None
        stem = os.path.splitext(os.path.basename(pl.get("file", pl.get("module", "plant"))))[0]
        names = {
            "states": _names(pl, "states", x0.size, exact=True),
            "inputs": _names(pl, "inputs", max(nu, need_inputs), exact=False),
            "outputs": _names(pl, "outputs", max(y.size, 1), exact=True),
        }
        kw = dict(names, params=params, x0=x0, name=pl.get("name", stem))
        try:
            if "sample_time" in pl:  # a discrete-time plant: rhs gives x_{k+1}
                Ts = as_number(pl["sample_time"], "plant.sample_time", positive=True)
                plant = Plant.from_difference(fns[0], fns[1], sample_time=Ts, **kw)
            else:
                plant = Plant.from_functions(fns[0], fns[1], **kw)
        except ValueError as exc:
            raise field_error("plant", str(exc)) from None
        if "operating_point" in pl:
            plant.equilibrium = _operating_point(pl["operating_point"], plant)
        return plant
    if kind == "lti":
        check_unknown(pl, table("plant_lti").names(), "plant")
        mats = []
        for key in ("A", "B", "C"):
            if key not in pl:
                raise field_error(f"plant.{key}", "missing (a list of rows)")
            mats.append(pl[key])
        mats.append(pl.get("D", []))
        if "params" in pl:  # entries are numbers and expressions of the named parameters
            return _expression_lti(pl, mats, params, x0)
        for key, m in zip("ABCD", mats, strict=True):  # numbers only: TOML true is not 1.0
            for i, row in enumerate(m if isinstance(m, list) else [m]):
                for j, v in enumerate(row if isinstance(row, list) else [row]):
                    as_number(v, f"plant.{key}[{i}][{j}]")
        try:
            return Plant.from_lti(tuple(mats), x0=x0, name=pl.get("name", "lti"))
        except (ValueError, TypeError) as exc:
            raise field_error("plant", str(exc)) from None
    if kind == "tf":
        return _tf_plant(pl, x0)
    if kind in BUILTIN:
        check_unknown(pl, table("plant_builtin").names(), "plant")
        if kind == "crane":
            from ..plants.crane import CraneParams, crane_plant

            try:
                return crane_plant(CraneParams().replace(**params))
            except ValueError as exc:
                raise field_error("plant.params", str(exc)) from None
        kw = {} if x0 is None else {"x0": x0}
        if kind == "chain":
            kw["n"] = as_index(
                pl.get("order", table("plant_builtin").default("order")), "plant.order"
            )
        try:
            plant = BUILTIN[kind](**kw)
        except ValueError as exc:
            raise field_error("plant", str(exc)) from None
        try:
            plant.params = plant.with_params(**params)
        except ValueError as exc:
            raise field_error("plant.params", str(exc)) from None
        return plant
    known = ", ".join(BUILTIN)
    raise field_error("plant.kind", f"must be python, lti, tf or one of {known} (got {kind!r})")


def _operating_point(table, plant):
    """``[plant.operating_point]``: the rest state ``(x, u)`` the loop is linearised at (a
    plant with gravity or a preload, whose holding input the file states), checked to be
    one: ``|f(0, x, u)|`` below 1e-9 of the state's and input's scale.  At other parameter
    values (a sweep, a robust set) the rest state is solved for, as without the key."""
    op = as_table(table, "plant.operating_point")
    check_unknown(op, ("x", "u"), "plant.operating_point")
    vectors = []
    for key, n in (("x", plant.nx), ("u", plant.nu)):
        if key not in op:
            raise field_error(f"plant.operating_point.{key}", "missing")
        v = as_vector(op[key], f"plant.operating_point.{key}")
        if v.size != n:
            raise field_error(f"plant.operating_point.{key}", f"needs {n} numbers (got {v.size})")
        vectors.append(v)
    x, u = vectors
    r = float(np.max(np.abs(plant.f(0.0, x, u, plant.params))))
    scale = 1.0 + float(np.max(np.abs(x))) + float(np.max(np.abs(u)))
    if not (r <= 1e-9 * scale):
        raise field_error("plant.operating_point", f"is not a rest state: max |f(x, u)| = "
                          f"{r:.3g} (the plant's f must vanish there)")  # fmt: skip

    nominal = np.asarray(plant.params, dtype=float).copy()

    def equilibrium(y_target, p, driven=()):
        # the point holds at the parameters it was checked at; a sweep or robust set that
        # changes them (another mass: another hover thrust) gets the rest state solved for
        if np.array_equal(np.asarray(p, dtype=float), nominal):
            return x.copy(), u.copy()
        from ..loop._stability import holding_rest

        return holding_rest(plant, y_target, p, driven=driven)

    return equilibrium


def _expression_lti(pl, mats, params, x0) -> Plant:
    """``kind = "lti"`` with ``[plant.params]``: :mod:`dobadrc.plants._lti_expr`."""
    from ..plants._lti_expr import lti_expression_plant

    A, B, C, D = mats
    for i, row in enumerate(D if isinstance(D, list) else [D]):
        for j, v in enumerate(row if isinstance(row, list) else [row]):
            if as_number(v, f"plant.D[{i}][{j}]") != 0:
                raise field_error(f"plant.D[{i}][{j}]", "must be 0 (direct feedthrough would "
                                  "close an algebraic loop through the controllers)")  # fmt: skip
    for key, m in (("A", A), ("B", B), ("C", C)):
        if not isinstance(m, list) or not all(isinstance(r, list) for r in m):
            raise field_error(f"plant.{key}", "must be a list of rows")
    nx, nu, ny = len(A), len(B[0]) if B else 0, len(C)
    names = {k: _names(pl, k, n, exact=True) for k, n in
             (("states", nx), ("inputs", nu), ("outputs", ny)) if k in pl}  # fmt: skip
    try:
        return lti_expression_plant(Plant, A, B, C, params=params, x0=x0, names=names,
                                    name=pl.get("name", "lti"))  # fmt: skip
    except ValueError as exc:
        msg = str(exc)
        where, _, rest = msg.partition(": ")
        if where.startswith("plant.") and rest:
            raise field_error(where, rest) from None
        raise field_error("plant", msg) from None


def _tf_plant(pl, x0) -> Plant:
    """A SISO transfer function ``num(s) / den(s)`` (coefficients, highest power first),
    realised by python-control's ``tf2ss``; strictly proper (a feedthrough would close an
    algebraic loop) and without delay (not supported yet)."""
    import control

    if "delay" in pl:
        raise field_error("plant.delay", "a transfer function with a delay is not supported yet")
    check_unknown(pl, table("plant_tf").names(), "plant")
    num, den = (np.trim_zeros(as_vector(pl.get(k), f"plant.{k}"), "f") for k in ("num", "den"))
    if den.size == 0:
        raise field_error("plant.den", "must have a nonzero coefficient")
    if num.size == 0:
        raise field_error("plant.num", "must have a nonzero coefficient")
    if num.size >= den.size:
        raise field_error("plant.num", f"degree {num.size - 1} must be below den's "
                          f"({den.size - 1}): a strictly proper plant")  # fmt: skip
    try:
        return Plant.from_lti(control.tf(num, den), x0=x0, name=pl.get("name", "tf"))
    except (ValueError, TypeError) as exc:
        raise field_error("plant", str(exc)) from None


def _names(pl, key, n, *, exact):
    """``plant.<key>``: a list of distinct names, as many as the plant has (``exact``) or at
    least as many as it needs (inputs: the function may read fewer than the loop drives);
    absent: the count ``n`` (names ``x0``, ``u0``, ``y0`` ...)."""
    if key not in pl:
        return n
    v = pl[key]
    if not isinstance(v, list) or not v or not all(isinstance(x, str) and x for x in v):
        raise field_error(f"plant.{key}", f"must be a list of names (got {v!r})")
    if len(set(v)) != len(v):
        raise field_error(f"plant.{key}", f"names must be distinct (got {v!r})")
    if (len(v) != n) if exact else (len(v) < n):
        need = f"{n}" if exact else f"at least {n}"
        raise field_error(f"plant.{key}", f"{len(v)} names for {need} {key} (got {v!r})")
    return list(v)


def _count_inputs(f, x0, p):
    """Smallest number of inputs ``f`` accepts and returns the right shape for."""
    last = None
    for nu in range(1, 17):
        try:
            v = np.asarray(f(0.0, x0.copy(), np.zeros(nu), p), dtype=float)
        except IndexError as exc:
            last = exc
            continue
        except Exception as exc:
            raise field_error("plant.rhs", f"failed at x0: {exc}") from None
        if v.shape != x0.shape:
            raise field_error("plant.rhs", f"must return shape {x0.shape} (got {v.shape})")
        return nu
    raise field_error("plant.rhs", f"failed at x0 for every input count: {last}")
