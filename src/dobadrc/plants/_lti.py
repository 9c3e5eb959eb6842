"""Continuous LTI plants ``x' = A x + B u``, ``y = C x`` in the engine's plant form.

The matrix entries are the parameters (``A[i,j]``, ``B[i,j]``, ``C[i,j]``, row-major), so one
compiled pair of functions serves every LTI plant of the same size and sweeps can vary any
entry by name.
"""

from __future__ import annotations

import functools

import numpy as np

__all__ = ["lti_plant", "lti_matrices"]


@functools.cache
def _lti_functions(nx: int, nu: int, ny: int):
    nA, nB = nx * nx, nx * nu

    def f_into(t, x, u, p, out):
        for i in range(nx):
            acc = 0.0
            for j in range(nx):
                acc += p[i * nx + j] * x[j]
            for j in range(nu):
                acc += p[nA + i * nu + j] * u[j]
            out[i] = acc

    def h_into(t, x, u, p, out):
        for i in range(ny):
            acc = 0.0
            for j in range(nx):
                acc += p[nA + nB + i * nx + j] * x[j]
            out[i] = acc

    return f_into, h_into


@functools.cache
def _lti_kernels(nx, nu, ny):
    from ._kernels import _cfunc

    f, h = _lti_functions(nx, nu, ny)
    return _cfunc(f), _cfunc(h)


def lti_matrices(plant, p=None):
    """``(A, B, C)`` of an LTI plant made by :func:`lti_plant` from its parameter array."""
    p = plant.params if p is None else np.asarray(p, float)
    nx, nu, ny = plant.nx, plant.nu, plant.ny
    A = p[: nx * nx].reshape(nx, nx)
    B = p[nx * nx : nx * nx + nx * nu].reshape(nx, nu)
    C = p[nx * nx + nx * nu :].reshape(ny, nx)
    return A, B, C


def _as_matrices(sys):
    import control

    if isinstance(sys, control.TransferFunction):
        sys = control.tf2ss(sys)
    if isinstance(sys, control.StateSpace):
        if not sys.isctime(strict=False) or (sys.dt not in (0, None)):
            raise ValueError("from_lti needs a continuous-time system (dt = 0)")
        names = (list(sys.state_labels), list(sys.input_labels), list(sys.output_labels))
        return (np.asarray(sys.A), np.asarray(sys.B), np.asarray(sys.C), np.asarray(sys.D)), names
    if isinstance(sys, (tuple, list)) and len(sys) == 4:
        A, B, C, D = (np.atleast_2d(np.asarray(m, dtype=float)) for m in sys)
        return (A, B, C, D), None
    raise ValueError(
        "from_lti needs a control.StateSpace, control.TransferFunction or (A, B, C, D)"
    )


def lti_plant(cls, sys, x0=None, name=None, *, bounds=None):
    """Build the :class:`~dobadrc.plants.Plant` of an LTI system (see ``Plant.from_lti``)."""
    (A, B, C, D), names = _as_matrices(sys)
    nx = A.shape[0]
    if A.shape != (nx, nx) or nx == 0:
        raise ValueError(f"A must be square and non-empty (got shape {A.shape})")
    if B.ndim != 2 or B.shape[0] != nx:
        raise ValueError(f"B must have {nx} rows (got shape {B.shape})")
    if C.ndim != 2 or C.shape[1] != nx:
        raise ValueError(f"C must have {nx} columns (got shape {C.shape})")
    nu, ny = B.shape[1], C.shape[0]
    if D.size and D.shape != (ny, nu):
        raise ValueError(f"D must have shape ({ny}, {nu}) (got {D.shape})")
    if D.size and np.any(D != 0):
        raise ValueError("D must be zero: direct feedthrough closes an algebraic loop")
    for M, nm in ((A, "A"), (B, "B"), (C, "C")):
        if not np.all(np.isfinite(M)):
            raise ValueError(f"{nm} must be finite")
    states, inputs, outputs = names or (
        [f"x{i}" for i in range(nx)],
        [f"u{i}" for i in range(nu)],
        [f"y{i}" for i in range(ny)],
    )
    pn = [f"A[{i},{j}]" for i in range(nx) for j in range(nx)]
    pn += [f"B[{i},{j}]" for i in range(nx) for j in range(nu)]
    pn += [f"C[{i},{j}]" for i in range(ny) for j in range(nx)]
    p = np.concatenate([A.ravel(), B.ravel(), C.ravel()])
    f_into, h_into = _lti_functions(nx, nu, ny)

    def equilibrium(y_target, pp, driven):
        Ap, Bp, Cp = _split(pp, nx, nu, ny)
        return linear_equilibrium(Ap, Bp, Cp, y_target, driven)

    return cls(
        name or "lti",
        tuple(states),
        tuple(inputs),
        tuple(outputs),
        tuple(pn),
        p,
        f_into,
        h_into,
        x0=x0,
        bounds=bounds,
        equilibrium=equilibrium,
        description="x' = A x + B u, y = C x",
        _factory=lambda: _lti_kernels(nx, nu, ny),
    )


def _split(p, nx, nu, ny):
    p = np.asarray(p, float)
    return (
        p[: nx * nx].reshape(nx, nx),
        p[nx * nx : nx * nx + nx * nu].reshape(nx, nu),
        p[nx * nx + nx * nu :].reshape(ny, nx),
    )


def linear_equilibrium(A, B, C, y_target, driven):
    """Rest state of ``x' = A x + B u`` with ``C x = y_target`` (NaN entries free), the
    inputs ``driven`` free and the others zero; ``None`` when there is none."""
    y_target = np.asarray(y_target, float)
    sel = np.nonzero(np.isfinite(y_target))[0]
    driven = list(driven)
    nx = A.shape[0]
    M = np.block([[A, B[:, driven]], [C[sel], np.zeros((sel.size, len(driven)))]])
    rhs = np.concatenate([np.zeros(nx), y_target[sel]])
    sol, *_ = np.linalg.lstsq(M, rhs, rcond=None)
    if np.linalg.norm(M @ sol - rhs) > 1e-9 * max(1.0, np.linalg.norm(rhs)):
        return None
    u = np.zeros(B.shape[1])
    u[driven] = sol[nx:]
    return sol[:nx], u
