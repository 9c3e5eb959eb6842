"""The plant: one type that every engine understands.

A :class:`Plant` has named states, inputs, outputs and parameters, and two functions in
python-control's ``updfcn``/``outfcn`` convention with ``p`` a float array::

    dx/dt = f(t, x, u, p)        y = h(t, x, u, p)

plus bounds on ``|x|`` that count as divergence and, optionally, an equilibrium solver.  The
engines call the *in-place* forms ``f_into(t, x, u, p, out)`` / ``h_into(...)`` (written
into ``out``); when they compile with numba, as C callbacks taking pointers (``kernel_f``,
``kernel_h``), so that one compiled engine runs every plant through a typed function
argument.

Ways to make one: :meth:`Plant.from_functions` (Python functions, compiled when numba can),
:meth:`Plant.from_lti` (python-control ``StateSpace``/``TransferFunction`` or ``(A, B, C,
D)``), :meth:`Plant.from_nlsys` (python-control ``NonlinearIOSystem``), and the built-in
library (:mod:`dobadrc.plants`).
"""

from __future__ import annotations

import functools
import warnings
from dataclasses import dataclass, field

import numpy as np

from ._kernels import _cfunc, _compile_functions, as_pointer, kernel_signature

__all__ = ["Plant", "PlantCompileWarning", "PlantError", "as_pointer", "kernel_signature"]


class PlantCompileWarning(UserWarning):
    """A plant's functions do not compile with numba: the reference engine will run it."""


class PlantError(ValueError):
    """A plant's own function raised: its message and the time [s] it happened."""


def _names(kind, names, n):
    names = tuple(str(s) for s in names)
    if len(names) != n:
        raise ValueError(f"plant {kind}: {len(names)} names for {n} entries")
    if len(set(names)) != len(names):
        raise ValueError(f"plant {kind}: names must be unique (got {names})")
    return names


@dataclass(eq=False)
class Plant:
    """A continuous-time plant ``dx/dt = f(t, x, u, p)``, ``y = h(t, x, u, p)``.

    Attributes
    ----------
    name : str
    states, inputs, outputs : tuple of str
        Signal names (their order is the order of ``x``, ``u``, ``y``).
    param_names : tuple of str
        Names of the entries of ``params`` (what sweeps and ``--param`` use).
    params : numpy.ndarray
        Default parameter values.
    x0 : numpy.ndarray
        Default initial state.
    bounds : numpy.ndarray
        ``|x_i| > bounds[i]`` counts as divergence (``inf``: no bound).
    f_into, h_into : callable
        ``(t, x, u, p, out) -> None``; they read ``x[:nx]``, ``u[:nu]``, ``p`` and write
        ``out[:nx]`` / ``out[:ny]``.  Plain arithmetic on indexable arguments, so that the
        same function runs on arrays (reference engine) and on pointers (compiled engine).
    equilibrium : callable or None
        ``equilibrium(y_target, p) -> (x, u)`` or ``None``: a rest state where the outputs
        equal ``y_target`` (``NaN`` entries are free).  Stability is judged there.
    compiled : bool
        Whether ``f``/``h`` compile with numba (the fast engine can run this plant).
    why_not_compiled : str
        The reason when they do not.
    sample_time : float or None
        ``None``: continuous time (``f`` is ``dx/dt``).  A number ``Ts`` [s]: a discrete-time
        plant whose ``f`` is the next state, ``x_{k+1} = f(k Ts, x_k, u_k, p)``
        (:meth:`from_difference`).
    """

    name: str
    states: tuple
    inputs: tuple
    outputs: tuple
    param_names: tuple
    params: np.ndarray
    f_into: object
    h_into: object
    x0: np.ndarray = None
    bounds: np.ndarray = None
    equilibrium: object = None
    compiled: bool = True
    why_not_compiled: str = ""
    description: str = ""
    sample_time: float | None = None
    _kernels: tuple = field(default=None, repr=False)
    _factory: object = field(default=None, repr=False)
    _python: bool = field(default=False, repr=False)

    def __post_init__(self):
        self.states = _names("states", self.states, len(self.states))
        self.inputs = _names("inputs", self.inputs, len(self.inputs))
        self.outputs = _names("outputs", self.outputs, len(self.outputs))
        self.param_names = _names("params", self.param_names, len(self.param_names))
        if not self.states or not self.inputs or not self.outputs:
            raise ValueError("a plant needs at least one state, one input and one output")
        p = np.atleast_1d(np.asarray(self.params, dtype=float)).ravel()
        if p.size != len(self.param_names):
            raise ValueError(f"plant params: {p.size} values for {len(self.param_names)} names")
        if not np.all(np.isfinite(p)):
            raise ValueError("plant params must be finite")
        self.params = p if p.size else np.zeros(0)
        nx = len(self.states)
        self.x0 = np.zeros(nx) if self.x0 is None else np.asarray(self.x0, dtype=float).ravel()
        if self.x0.shape != (nx,) or not np.all(np.isfinite(self.x0)):
            raise ValueError(f"plant x0 must be {nx} finite numbers (got {self.x0.tolist()})")
        b = np.full(nx, np.inf) if self.bounds is None else np.asarray(self.bounds, float)
        if b.shape != (nx,) or np.any(b <= 0) or np.any(np.isnan(b)):
            raise ValueError(f"plant bounds must be {nx} numbers > 0 (inf: none)")
        self.bounds = b
        Ts = self.sample_time
        if Ts is not None and (isinstance(Ts, bool) or not isinstance(Ts, (int, float))
                               or not 0 < Ts < np.inf):  # fmt: skip
            raise ValueError(f"plant sample_time must be a number > 0 (got {Ts!r})")

    @property
    def discrete(self) -> bool:
        """Whether this is a discrete-time plant (``f`` gives the next state)."""
        return self.sample_time is not None

    def __getstate__(self):
        """Pickled without the compiled callbacks (a cache, rebuilt on first use where the
        plant lands: a Dask worker, another process)."""
        state = self.__dict__.copy()
        state["_kernels"] = None
        return state

    # ------------------------------------------------------------------ sizes and lookup
    @property
    def python_code(self) -> bool:
        """Whether ``f``/``h`` are a user's Python functions (:meth:`from_functions`): a
        run the compiled form stops early is rerun in Python to name their error."""
        return self._python

    @property
    def nx(self) -> int:
        """Number of states."""
        return len(self.states)

    @property
    def nu(self) -> int:
        """Number of inputs."""
        return len(self.inputs)

    @property
    def ny(self) -> int:
        """Number of outputs."""
        return len(self.outputs)

    def param_index(self, name: str) -> int:
        """Position of a parameter by name (``ValueError`` listing the known names)."""
        try:
            return self.param_names.index(name)
        except ValueError:
            known = ", ".join(self.param_names) or "(none)"
            raise ValueError(f"unknown plant parameter {name!r}; known: {known}") from None

    def with_params(self, **values) -> np.ndarray:
        """The parameter array with some entries changed by name."""
        p = self.params.copy()
        for k, v in values.items():
            p[self.param_index(k)] = float(v)
        return p

    # ------------------------------------------------------------------ evaluation
    def f(self, t, x, u, p=None) -> np.ndarray:
        """``dx/dt`` [state units/s] (python-control ``updfcn`` convention)."""
        out = np.zeros(self.nx)
        self.f_into(t, np.asarray(x, float), np.asarray(u, float), self._p(p), out)
        return out

    def h(self, t, x, u, p=None) -> np.ndarray:
        """Outputs ``y`` (python-control ``outfcn`` convention)."""
        out = np.zeros(self.ny)
        self.h_into(t, np.asarray(x, float), np.asarray(u, float), self._p(p), out)
        return out

    def _p(self, p):
        return self.params if p is None else np.asarray(p, dtype=float)

    def kernels(self):
        """``(f, h)`` as compiled C callbacks (numba cfuncs, disk-cached), or ``None``."""
        if not self.compiled:
            return None
        if self._kernels is None:
            if self._factory is not None:
                self._kernels = self._factory()
            else:
                self._kernels = (_cfunc(self.f_into), _cfunc(self.h_into))
        return self._kernels

    def to_nlsys(self, name=None):
        """As a :class:`control.NonlinearIOSystem` (parameters as an array in ``params``)."""
        import control

        p0 = self.params

        def upd(t, x, u, params):
            return self.f(t, x, u, params.get("p", p0) if params else p0)

        def out(t, x, u, params):
            return self.h(t, x, u, params.get("p", p0) if params else p0)

        return control.nlsys(
            upd,
            out,
            inputs=list(self.inputs),
            outputs=list(self.outputs),
            states=list(self.states),
            name=name or self.name,
        )

    # ------------------------------------------------------------------ constructors
    @classmethod
    def from_functions(
        cls,
        f,
        h,
        *,
        states,
        inputs,
        outputs,
        params=None,
        x0=None,
        bounds=None,
        equilibrium=None,
        name="plant",
        compile=True,
    ) -> Plant:
        """A plant from ``f(t, x, u, p) -> dx/dt`` and ``h(t, x, u, p) -> y``.

        ``states``, ``inputs``, ``outputs`` are name lists (or counts); ``params`` a dict
        ``name -> value`` (its order is the order of ``p``).  Both functions are called once
        here to check the shapes they return.  If they compile with numba (plain arithmetic
        on arrays), the fast engine runs the plant, compiled once and cached on disk;
        otherwise a :class:`PlantCompileWarning` says why and the reference engine runs it.
        """
        states, inputs, outputs = (
            tuple(f"{k}{i}" for i in range(v)) if isinstance(v, int) else tuple(v)
            for k, v in (("x", states), ("u", inputs), ("y", outputs))
        )
        params = dict(params or {})
        p = np.array([float(v) for v in params.values()], dtype=float)
        nx, nu, ny = len(states), len(inputs), len(outputs)
        xt = np.zeros(nx) if x0 is None else np.asarray(x0, dtype=float)
        for fn, what, n in ((f, "f", nx), (h, "h", ny)):
            if not callable(fn):
                raise ValueError(f"plant {what} must be callable (t, x, u, p) -> array")
            try:
                v = np.asarray(fn(0.0, xt.copy(), np.zeros(nu), p.copy()), dtype=float)
            except (Exception, SystemExit) as exc:
                raise ValueError(f"plant {what}(t, x, u, p) failed at x0: {exc}") from exc
            if v.shape != (n,):
                raise ValueError(
                    f"plant {what}(t, x, u, p) must return shape ({n},) (got {v.shape})"
                )

        def f_into(t, x, u, pp, out):
            try:
                out[:nx] = f(t, np.asarray(x[:nx]), np.asarray(u[:nu]), pp)
            except (Exception, SystemExit) as exc:  # sys.exit() in a plant ends no command
                raise PlantError(f"plant {name!r}: f raised {type(exc).__name__}: {exc} "
                                 f"(at t = {float(t):.6g} s)") from exc  # fmt: skip

        def h_into(t, x, u, pp, out):
            try:
                out[:ny] = h(t, np.asarray(x[:nx]), np.asarray(u[:nu]), pp)
            except (Exception, SystemExit) as exc:
                raise PlantError(f"plant {name!r}: h raised {type(exc).__name__}: {exc} "
                                 f"(at t = {float(t):.6g} s)") from exc  # fmt: skip

        plant = cls(
            name,
            states,
            inputs,
            outputs,
            tuple(params),
            p,
            f_into,
            h_into,
            x0=x0,
            bounds=bounds,
            equilibrium=equilibrium,
            compiled=False,
        )
        plant._python = True
        if compile:
            try:
                ks = _compile_functions(f, h, nx, nu, p.size, ny)
            except Exception as exc:  # numba's typing errors are long: keep the first line
                why = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
                plant.why_not_compiled = f"{type(exc).__name__}: {why}"
                warnings.warn(
                    f"plant {name!r} does not compile with numba ({plant.why_not_compiled}); "
                    "it runs on the reference engine (scipy)",
                    PlantCompileWarning,
                    stacklevel=2,
                )
            else:
                plant.compiled = True
                plant._kernels = ks
                # where the plant is unpickled (a Dask worker), the kernels are rebuilt from
                # f and h, not from the adapters made here
                plant._factory = functools.partial(_compile_functions, f, h, nx, nu, p.size, ny)
        else:
            plant.why_not_compiled = "compile=False"
        return plant

    @classmethod
    def from_difference(cls, f, h, *, sample_time, **kw) -> Plant:
        """A nonlinear discrete-time plant ``x_{k+1} = f(t_k, x_k, u_k, p)``, ``y_k = h(t_k,
        x_k, u_k, p)`` with ``t_k = k sample_time`` [s]; the keywords of
        :meth:`from_functions` (``states``, ``inputs``, ``outputs``, ``params``, ...).

        Closed by the channels' discrete controllers at the plant's rate (every channel is
        sampled at ``sample_time``); compiled like a continuous plant when numba can.

        Examples
        --------
        >>> import numpy as np
        >>> pl = Plant.from_difference(lambda t, x, u, p: np.array([0.9 * x[0] + u[0]]),
        ...                            lambda t, x, u, p: np.array([x[0]]), sample_time=0.1,
        ...                            states=1, inputs=1, outputs=1, compile=False)
        >>> pl.discrete, pl.f(0.0, [1.0], [0.5])
        (True, array([1.4]))
        """
        plant = cls.from_functions(f, h, **kw)
        plant.sample_time = sample_time
        plant.__post_init__()
        return plant

    @classmethod
    def from_lti(cls, sys, x0=None, name=None, bounds=None) -> Plant:
        """A continuous LTI plant from a python-control ``StateSpace``/``TransferFunction``
        or a tuple ``(A, B, C, D)``.

        The matrix entries become parameters named ``A[i,j]``, ``B[i,j]``, ``C[i,j]`` (so a
        sweep can vary any of them); ``D`` must be zero (direct feedthrough would close an
        algebraic loop through the controllers).
        """
        from ._lti import lti_plant

        return lti_plant(cls, sys, x0=x0, name=name, bounds=bounds)

    @classmethod
    def from_nlsys(cls, sys, params=None, x0=None, name=None, compile=True) -> Plant:
        """A plant from a python-control :class:`~control.NonlinearIOSystem`.

        Its ``updfcn``/``outfcn`` are called as ``fn(t, x, u, p)`` with ``p`` the array of
        ``params`` (a dict ``name -> value``); they run compiled when numba can compile them.
        """
        import control

        if not isinstance(sys, control.NonlinearIOSystem):
            raise ValueError("from_nlsys needs a control.NonlinearIOSystem")
        upd, out = sys.updfcn, sys.outfcn
        return cls.from_functions(
            upd,
            out,
            states=list(sys.state_labels),
            inputs=list(sys.input_labels),
            outputs=list(sys.output_labels),
            params=params,
            x0=x0,
            name=name or sys.name,
            compile=compile,
        )
