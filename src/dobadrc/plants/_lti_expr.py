"""An LTI plant whose matrix entries are expressions of named physical parameters::

    A = [[0, 1], ["-k/m", "-c/m"]]     B = [[0], ["1/m"]]     params = {m, k, c}

so that a sweep or a Monte Carlo varies ``m``, ``k``, ``c`` (what is uncertain), not the
structural zeros and ones of the realisation, which :meth:`Plant.from_lti` would make
parameters too.  An entry is a number or an arithmetic expression of the parameters
(``+ - * / **``, parentheses, ``sqrt exp log sin cos tan``, ``pi``); anything else (an
attribute, a call of another function, a name that is not a parameter) is refused, naming
the entry.  The plant's ``f``/``h`` are generated as straight-line Python (the zero entries
left out) and compiled by numba like any user plant.
"""

from __future__ import annotations

import ast
import hashlib
import math
import sys
import types

import numpy as np

__all__ = ["lti_expression_plant"]

_FUNCS = ("sqrt", "exp", "log", "sin", "cos", "tan")
_OPS = (ast.Add, ast.Sub, ast.Mult, ast.Div, ast.Pow, ast.USub, ast.UAdd)


def _entry(v, where: str, names) -> str | None:
    """Python source of one entry (``None`` for a zero), checked to be arithmetic of the
    parameter ``names``."""
    if isinstance(v, bool):
        raise ValueError(f"{where}: a number or an expression of the parameters (got {v!r})")
    if isinstance(v, (int, float)):
        if not math.isfinite(v):
            raise ValueError(f"{where}: must be finite (got {v!r})")
        return None if v == 0 else repr(float(v))
    if not isinstance(v, str):
        raise ValueError(f"{where}: a number or an expression of the parameters (got {v!r})")
    try:
        tree = ast.parse(v, mode="eval")
    except SyntaxError:
        raise ValueError(f"{where}: {v!r} is not an expression") from None
    for node in ast.walk(tree):
        if isinstance(node, (ast.Expression, ast.Load, *_OPS)):
            continue
        if isinstance(node, (ast.BinOp, ast.UnaryOp)):
            continue
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) and not \
                isinstance(node.value, bool):  # fmt: skip
            continue
        if isinstance(node, ast.Name) and (node.id in names or node.id in _FUNCS
                                           or node.id == "pi"):  # fmt: skip
            continue
        if (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
                and node.func.id in _FUNCS and len(node.args) == 1
                and not node.keywords):  # fmt: skip
            continue
        what = ast.unparse(node) if hasattr(ast, "unparse") else type(node).__name__
        raise ValueError(
            f"{where}: {v!r}: {what!r} is not allowed (numbers, the parameters "
            f"{', '.join(names) or '(none)'}, + - * / **, {', '.join(_FUNCS)}, pi)"
        )
    return f"({v})"


def _rows(mat, key, names, shape):
    m = [list(r) if isinstance(r, (list, tuple)) else [r] for r in mat]
    if len(m) != shape[0] or any(len(r) != shape[1] for r in m):
        got = f"{len(m)} rows of {sorted({len(r) for r in m})}"
        raise ValueError(f"plant.{key}: must be {shape[0]} x {shape[1]} (got {got})")
    return [[_entry(v, f"plant.{key}[{i}][{j}]", names) for j, v in enumerate(r)]
            for i, r in enumerate(m)]  # fmt: skip


def _products(row, var):
    terms = [f"{e} * {var}[{j}]" for j, e in enumerate(row) if e is not None]
    return " + ".join(terms) or "0.0"


def lti_expression_plant(cls, A, B, C, *, params: dict, x0=None, names=None, name="lti"):
    """The plant ``x' = A(p) x + B(p) u``, ``y = C(p) x`` (module docstring); ``cls`` is
    :class:`~dobadrc.Plant`, ``names`` optional ``{"states", "inputs", "outputs"}``."""
    params = {str(k): float(v) for k, v in params.items()}
    pn = tuple(params)
    nx = len(A)
    if nx == 0:
        raise ValueError("plant.A: at least one state")
    nu = len(B[0]) if B and isinstance(B[0], (list, tuple)) else 1
    ny = len(C)
    a = _rows(A, "A", pn, (nx, nx))
    b = _rows(B, "B", pn, (nx, nu))
    c = _rows(C, "C", pn, (ny, nx))
    head = "".join(f"    {n} = p[{i}]\n" for i, n in enumerate(pn))
    f_rows = ", ".join(
        " + ".join(t for t in (_products(a[i], "x"), _products(b[i], "u")) if t != "0.0") or "0.0"
        for i in range(nx)
    )
    h_rows = ", ".join(_products(c[i], "x") for i in range(ny))
    src = (
        "def f(t, x, u, p):\n" + head + f"    return np.array([{f_rows}])\n\n"
        "def h(t, x, u, p):\n" + head + f"    return np.array([{h_rows}])\n"
    )
    # a module named by the source's digest, registered as imported: numba's disk cache of a
    # compiled plant refers to its functions by module, and the next process that reads the
    # same config makes the same module before it loads that cache
    mod_name = "dobadrc_lti_" + hashlib.sha256(src.encode()).hexdigest()[:16]
    mod = sys.modules.get(mod_name)
    if mod is None:
        mod = types.ModuleType(mod_name)
        mod.__dict__.update(np=np, pi=math.pi, **{fn: getattr(math, fn) for fn in _FUNCS})
        code = compile(src, f"<{mod_name}>", "exec")
        exec(code, mod.__dict__)  # noqa: S102 - arithmetic of the parameters only, checked
        sys.modules[mod_name] = mod
    space = mod.__dict__
    f, h = space["f"], space["h"]
    names = names or {}
    return cls.from_functions(
        f, h, states=names.get("states", nx), inputs=names.get("inputs", nu),
        outputs=names.get("outputs", ny), params=params,
        x0=np.zeros(nx) if x0 is None else x0, name=name,
    )  # fmt: skip
