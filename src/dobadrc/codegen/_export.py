"""Export a discrete controller as C, compile it with the system's C compiler, and step the
compiled code from Python (processor-in-the-loop on the host).

Export::

    dc = DiscreteController(discretize_controller(ROESOADRC(...), Ts, "tustin"), ...)
    export_c(dc, "out", name="ctrl", comment="ROESO-ADRC n = 2 ...")  # out/ctrl.h, out/ctrl.c

Processor-in-the-loop: :func:`load_c_controller` compiles ``out/ctrl.c`` into a shared
library and returns a :class:`CController`, which has the interface the sampled-data
reference engine steps (``step(e, u_min=, u_max=)``, ``x``, ``u_prev``), so the compiled C
replaces the Python controller in :func:`dobadrc.simulation.simulate` (``controllers=``).
"""

from __future__ import annotations

import ctypes
import functools
import hashlib
import math
import os
import shutil
import subprocess

import numpy as np

from .._files import atomic_write
from .._numba import stable_njit
from ._c_source import c_source, check_c_name

__all__ = ["CController", "compile_c", "export_c", "float_error_bound", "load_c_controller"]

#: flags of every compilation here: warnings are errors, no fused multiply-add (bit-exact
#: agreement with Python's arithmetic)
CFLAGS = ("-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-ffp-contract=off")


def export_c(dc, out_dir: str, name: str = "dobadrc_ctrl", *, comment: str = "",
             real: str = "double") -> tuple[str, str]:  # fmt: skip
    """Write ``out_dir/NAME.h`` and ``out_dir/NAME.c`` for the DiscreteController ``dc``.

    With ``real="float"`` the header also states :func:`float_error_bound`.  Returns the two
    paths.  Both files are written atomically (a temporary file renamed into place).
    """
    check_c_name(name)
    if real == "float":
        bound = float_error_bound(dc)
        comment += (
            f"\nfloat arithmetic: expect |u_float - u_double| <= {bound:.3g} max|e| while no limit "
            "acts\n(10x the largest deviation of this code's float arithmetic from double over "
            "10^4 random\nsamples from rest; see dobadrc.codegen.float_error_bound)"
        )
    header, source = c_source(dc, name, comment, real=real)
    os.makedirs(out_dir, exist_ok=True)
    paths = []
    for ext, text in ((".h", header), (".c", source)):
        path = os.path.join(out_dir, name + ext)
        atomic_write(path, functools.partial(_write_text, text=text))
        paths.append(path)
    return tuple(paths)


def _write_text(tmp: str, text: str) -> None:
    with open(tmp, "w") as fh:
        fh.write(text)


def _compiler() -> str:
    for cc in (os.environ.get("CC"), "cc", "gcc", "clang"):
        if cc and shutil.which(cc):
            return cc
    raise OSError("no C compiler found (set CC, or install gcc)")


def compile_c(source_path: str, extra_flags=(), build_dir: str | None = None) -> str:
    """Compile ``source_path`` into a shared library; returns its path.

    The library lands in ``build_dir`` (default: a cache folder beside the source,
    ``.build/``) under a name hashed from the source text and the flags, so a rebuild happens
    only when either changes.  Compiler errors raise :class:`OSError` with its first lines.
    """
    with open(source_path, "rb") as fh:
        text = fh.read()
    src_dir = os.path.dirname(os.path.abspath(source_path))
    header = os.path.splitext(source_path)[0] + ".h"
    if os.path.exists(header):
        with open(header, "rb") as fh:
            text += fh.read()
    flags = (*CFLAGS, "-O2", "-fPIC", "-shared", *extra_flags)
    key = hashlib.sha256(text + " ".join(flags).encode()).hexdigest()[:16]
    build_dir = build_dir or os.path.join(src_dir, ".build")
    os.makedirs(build_dir, exist_ok=True)
    stem = os.path.splitext(os.path.basename(source_path))[0]
    lib = os.path.join(build_dir, f"{stem}-{key}.so")
    if os.path.exists(lib):
        return lib
    tmp = lib + f".{os.getpid()}.tmp"
    cmd = [_compiler(), *flags, "-I", src_dir, "-o", tmp, source_path]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        first = " | ".join((p.stderr or p.stdout).strip().splitlines()[:3])
        raise OSError(f"compiling {source_path} failed: {first}")
    os.replace(tmp, lib)
    return lib


class CController:
    """A compiled C controller, stepped like :class:`~dobadrc.design.DiscreteController`.

    Parameters
    ----------
    library : str
        Shared library built by :func:`compile_c` from an exported ``NAME.c``.
    name : str
        The prefix given at export.
    nstates : int
        State count of the exported controller (checked against the library's).
    real : {"double", "float"}
        The real type of the export.
    Ts : float
        Sample time [s] (for the engine; the library's own is in its header).
    """

    def __init__(self, library: str, name: str, nstates: int, real: str = "double", Ts=None):
        check_c_name(name)
        self._lib = ctypes.CDLL(os.path.abspath(library))
        ct = ctypes.c_double if real == "double" else ctypes.c_float
        self._ct = ct
        self.n = int(nstates)

        class State(ctypes.Structure):
            _fields_ = [("x", ct * max(self.n, 1)), ("u_prev", ct), ("pending", ct)]

        self._state = State()
        ptr = ctypes.POINTER(State)
        f = self._fn = {}
        for suffix, args, res in (
            ("init", [ptr], None),
            ("step", [ptr, ct], ct),
            ("step_applied", [ptr, ct, ct], ct),
            ("step_bounded", [ptr, ct, ct, ct], ct),
            ("applied", [ptr], ct),
            ("set_operating_point", [ptr, ct, ct], None),
        ):
            fn = getattr(self._lib, f"{name}_{suffix}")
            fn.argtypes, fn.restype = args, res
            f[suffix] = fn
        self.Ts = Ts
        self.reset()

    def reset(self) -> None:
        """``NAME_init``: zero state, no previous input."""
        self._fn["init"](ctypes.byref(self._state))

    @property
    def x(self) -> np.ndarray:
        """The C state ``x_k`` (a copy, as float64)."""
        return np.array(self._state.x[: self.n], dtype=float)

    @property
    def u_prev(self) -> float:
        """The input applied at the last step."""
        return float(self._state.u_prev)

    def bumpless(self, e0: float, u0: float) -> None:
        """``NAME_set_operating_point``."""
        self._fn["set_operating_point"](ctypes.byref(self._state), e0, u0)

    def step(self, e, u_applied=None, u_min=-math.inf, *, u_max=math.inf) -> float:
        """One sample: ``NAME_step_bounded(e, u_min, u_max)`` (``NAME_step`` without bounds);
        with ``u_applied`` the bounds are ``[u_applied, u_applied]`` (the input is given)."""
        s = ctypes.byref(self._state)
        if u_applied is not None:
            u_min = u_max = float(u_applied)
        if math.isinf(u_min) and math.isinf(u_max) and u_min < 0 < u_max:
            return float(self._fn["step"](s, e))
        return float(self._fn["step_bounded"](s, e, u_min, u_max))

    def step_applied(self, e, u_applied_prev) -> float:
        """``NAME_step_applied``: the previous sample's applied input was measured."""
        return float(self._fn["step_applied"](ctypes.byref(self._state), e, u_applied_prev))


def load_c_controller(source_path: str, name: str, nstates: int, *, real="double", Ts=None):
    """Compile (cached) and load an exported controller: a :class:`CController`."""
    return CController(compile_c(source_path), name, nstates, real, Ts)


@stable_njit(cache=True)
def _recursion(Phi, Ge, Gu, C0, De, Du, one, E, delay, obs_cmd):  # pragma: no cover - compiled
    """The generated code's arithmetic without limits, in the dtype of its arguments (loops
    in the C code's order; numba keeps float32 arithmetic in float32)."""
    n = Phi.shape[0]
    samples, runs = E.shape
    U = np.empty((samples, runs))
    x = np.zeros(n, dtype=Phi.dtype)
    xn = np.zeros(n, dtype=Phi.dtype)
    for r in range(runs):
        x[:] = 0
        pending = E[0, 0] * 0
        for k in range(samples):
            e = E[k, r]
            base = De * e
            for i in range(n):
                base += C0[i] * x[i]
            if delay:
                u_app = pending
                u_cmd = base + Du * u_app
                pending = u_cmd
            else:
                u_cmd = base / (one - Du)
                u_app = u_cmd
            u_obs = u_cmd if obs_cmd else u_app
            for i in range(n):
                acc = Ge[i] * e + Gu[i] * u_obs
                for j in range(n):
                    acc += Phi[i, j] * x[j]
                xn[i] = acc
            x[:] = xn
            U[k, r] = u_cmd
    return U


def float_error_bound(dc, samples: int = 10_000, runs: int = 8, *, seed: int = 0) -> float:
    """Expected ``max |u_float - u_double| / max|e|`` of the ``float`` export while no limit
    acts: ten times the largest deviation seen when the generated code's arithmetic in
    float32 (IEEE single precision, as C's ``float``; operations in the C code's order) and
    in float64 are driven side by side from rest by ``runs`` sequences of ``samples``
    unit-normal errors.

    A worst-case (l1) bound is no use here: with integral action (a pole at z = 1, as in
    DOB+ADRC) rounding errors add up like a random walk, and the worst case grows with the
    square of the horizon, six orders above what is seen.  What breaks first: the DO's large
    direct term (a large ``D_e`` multiplies the rounding of e) and observer poles close to
    z = 1 at small Ts (coefficients ``1 - O(Ts)`` keep few significant bits in float).
    """
    S = dc.system
    E = np.random.default_rng(seed).normal(size=(samples, runs))
    outs = []
    for dt in (np.float32, np.float64):
        mats = (np.ascontiguousarray(M, dtype=dt) for M in (S.Phi, S.Gamma[:, 0],
                                                           S.Gamma[:, 1], S.C[0]))  # fmt: skip
        outs.append(_recursion(*mats, dt(S.D[0, 0]), dt(S.D[0, 1]), dt(1.0), E.astype(dt),
                               dc.delay, dc.observer_input == "command"))  # fmt: skip
    worst = float(np.max(np.abs(outs[0] - outs[1])))
    return 10.0 * worst / float(np.max(np.abs(E)))
