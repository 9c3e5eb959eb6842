"""Local stability of a closed loop at its operating point.

The operating point is the plant's equilibrium with the outputs at the references' final
values (``Plant.equilibrium``; the controllers in the steady state that produces the holding
inputs), or, for a plant without an equilibrium solver, the run's final state.  Both kinds
of loop are assembled from the plant linearised for held inputs (central differences of the
engine's own plant evaluation, disturbances off, references settled)::

    dx' = A dx + B du,    dy = C dx      (du: the channels' inputs, dy: their outputs)

and the controllers' own matrices, which are exact (the controllers are linear).
Continuous loops: ``u_c = C_c x_c + D_c e_c``, ``x_c' = A_c x_c + b_e e_c + b_u u_c`` closed
around ``(A, B, C)``; the abscissa is the largest real part of its eigenvalues.  Sampled-data
loops: the plant discretised exactly (ZOH), closed with the discrete controllers, the
optional delay and the algebraic loop through ``D``; the abscissa is
``log(spectral radius) / Ts``.

Why not difference the whole loop: the controllers' rows of the loop Jacobian reach 4.6e10 on
the crane (observer gains ``l_i ~ omega_o^i``), and a central difference of a row that large
carries rounding noise of order one into its small entries; the eigenvalues then moved by up
to 4e-4 1/s between two BLAS kernels.  Assembled, the plant's rows alone are differenced.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "holding_rest",
    "linearised_loop",
    "operating_point",
    "plant_linearisation",
    "operating_point_summary",
    "spectral_abscissa",
]


def _quiet(sh):
    """The shared arrays with every disturbance removed."""
    return sh._replace(
        d_kind=sh.d_kind[:0], d_in=sh.d_in[:0], d_par=sh.d_par[:0], d_tab=sh.d_tab[:0]
    )


_EQ_CACHE: dict = {}


def _equilibrium(pl, y, p, driven):
    """``pl.equilibrium``, remembered per (plant, targets, parameters): a beta sweep asks for
    the same rest state at every point."""
    key = (id(pl), y.tobytes(), np.asarray(p, float).tobytes(), driven)
    if key not in _EQ_CACHE:
        if len(_EQ_CACHE) > 4096:
            _EQ_CACHE.clear()
        _EQ_CACHE[key] = (pl, pl.equilibrium(y, p, list(driven)))
    return _EQ_CACHE[key][1]


def holding_rest(pl, y, p, *, driven, t=0.0):
    """A rest state of a plant without an equilibrium solver: ``(x, u)`` with ``f(t, x, u) =
    0`` (``= x`` for a discrete-time plant) and the channels' outputs at ``y`` (``NaN``
    entries free), solving for the states and the holding inputs of the ``driven`` inputs
    together (``scipy.optimize.root`` from ``x0`` and ``u = 0``; the other inputs at 0), or
    ``None`` where no such point is found (residual above 1e-9 of the equations' scale)."""
    from scipy import optimize

    outs = [i for i in range(pl.ny) if np.isfinite(y[i])]
    driven = list(dict.fromkeys(driven))
    nx = pl.nx
    if len(outs) != len(driven):
        return None

    def split(z):
        u = np.zeros(pl.nu)
        u[driven] = z[nx:]
        return z[:nx], u

    def residual(z):  # continuous: dx/dt = 0; discrete-time: x_{k+1} = x_k
        x, u = split(z)
        dx = pl.f(t, x, u, p) - (x if pl.discrete else 0.0)
        return np.concatenate([dx, pl.h(t, x, u, p)[outs] - y[outs]])

    z0 = np.concatenate([pl.x0, np.zeros(len(driven))])
    with np.errstate(all="ignore"):
        sol = optimize.root(residual, z0, method="hybr", options={"xtol": 1e-13})
        r = residual(sol.x)
    scale = 1.0 + float(np.max(np.abs(y[outs]), initial=0.0)) + float(np.max(np.abs(sol.x)))
    if not np.all(np.isfinite(r)) or float(np.max(np.abs(r))) > 1e-9 * scale:
        return None
    return split(sol.x)


def _t_settled(setup) -> float:
    ends = [max(ch.reference.breaks(), default=0.0) for ch in setup.scenario.channels]
    return float(max(ends)) + 1.0


def _controllers_at(setup, s, x, u):
    """``(s, holds)`` with the plant at ``x`` and each controller in the steady state that
    gives its channel's holding input ``u[input]``."""
    sc = setup.scenario
    off = setup.run.off
    s[: sc.plant.nx] = x
    holds = []
    for c, (lin, ch) in enumerate(zip(setup.systems, sc.channels, strict=True)):
        iu = lin.index("u")
        cr = lin.C[iu]
        M = np.vstack([lin.A + np.outer(lin.B[:, 1], cr), cr[None, :]])
        rhs = np.zeros(lin.nstates + 1)
        rhs[-1] = u[ch.input]
        s[off[c] : off[c + 1]] = np.linalg.lstsq(M, rhs, rcond=None)[0]
        holds.append(float(cr @ s[off[c] : off[c + 1]]))
    return s, np.array(holds)


def operating_point(setup, result=None):
    """``(s_op, holds)``: the loop's rest state and the channels' steady inputs, or ``None``.

    ``holds[c]`` is channel ``c``'s controller output there (the feedforward is zero).  The
    plant's rest state is its ``equilibrium``; without one, the run's final state (given a
    ``result``) or, without a run, the rest state with the holding inputs solved for
    (:func:`holding_rest`: gravity, a preloaded spring).
    """
    sc = setup.scenario
    pl = sc.plant
    run = setup.run
    off = run.off
    s = np.zeros(run.ns)
    finals = [getattr(ch.reference, "final", np.nan) for ch in sc.channels]
    if np.all(np.isfinite(finals)) and (pl.equilibrium is not None or result is None):
        y = np.full(pl.ny, np.nan)
        for ch, v in zip(sc.channels, finals, strict=True):
            y[ch.output] = v
        driven = tuple(ch.input for ch in sc.channels)
        # the plant's equilibrium; without one and no run to take the final state of, the
        # rest state with the holding inputs solved for
        eq = (_equilibrium(pl, y, run.p, driven) if pl.equilibrium is not None
              else holding_rest(pl, y, run.p, driven=driven))  # fmt: skip
        if eq is None:
            return None
        return _controllers_at(setup, s, *eq)
    if result is None or not result.completed:
        return None
    s = result.final_state.copy()
    holds = []
    for c, lin in enumerate(setup.systems):
        holds.append(float(lin.C[lin.index("u")] @ s[off[c] : off[c + 1]]))
    return s, np.array(holds)


def plant_linearisation(setup, result=None):
    """``(A, B, C)`` of the plant linearised at the loop's operating point
    (:func:`operating_point`), inputs the channels' (``B`` per channel), or ``None``
    without an operating point."""
    from ._rhs import make_work, plant_matrices_callable

    op = operating_point(setup, result)
    if op is None:
        return None
    s, holds = op
    sh = _quiet(setup.shared)._replace(sampled=1)  # the plant's inputs held at ``holds``
    w = make_work(sh, setup.run.ns)
    return plant_matrices_callable(setup)(_t_settled(setup), s, holds, sh, setup.run, w)


def linearised_loop(setup, result=None):
    """``(A, Ts)``: the loop linearised at its operating point (disturbances off, references
    settled), ``Ts = None`` for a continuous loop (``A`` its Jacobian) or the sample time of a
    sampled one (``A`` the closed loop's transition matrix); ``None`` without an operating
    point."""
    plant = plant_linearisation(setup, result)
    if plant is None:
        return None
    if setup.sampled:
        return _sampled_matrix(setup, plant), setup.scenario.sample_time
    return _continuous_matrix(setup, plant), None


def spectral_abscissa(setup, result=None) -> float:
    """Largest real part of the linearised closed loop's eigenvalues (``inf`` when no
    operating point exists; ``log(rho)/Ts`` for sampled-data loops)."""
    lin = linearised_loop(setup, result)
    if lin is None:
        return float("inf")
    A, Ts = lin
    if not np.all(np.isfinite(A)):
        return float("nan")
    lam = np.linalg.eigvals(A)
    if Ts is None:
        return float(np.max(lam.real))
    rho = float(np.max(np.abs(lam)))
    return float(np.log(rho) / Ts) if rho > 0 else -float("inf")


def _continuous_matrix(setup, plant):
    """The continuous loop's Jacobian over plant and controller states, assembled."""
    A, B, C = plant
    run = setup.run
    n = A.shape[0]
    off = run.off
    N = int(off[-1])
    J = np.zeros((N, N))
    J[:n, :n] = A
    for c in range(setup.nch):
        o, m = int(off[c]), int(off[c + 1] - off[c])
        Ac, be, bu = run.cA[c, :m, :m], run.cBe[c, :m], run.cBu[c, :m]
        cc, dc = run.cC[c, :m], float(run.cD[c])
        row_u = np.zeros(N)  # du_c = C_c dx_c + D_c de_c,  de_c = C[c] dx
        row_u[o : o + m] = cc
        row_u[:n] = dc * C[c]
        J[:n] += np.outer(B[:, c], row_u)
        J[o : o + m, o : o + m] += Ac
        J[o : o + m, :n] += np.outer(be, C[c])
        J[o : o + m] += np.outer(bu, row_u)
    return J


def _sampled_matrix(setup, plant):
    """The sampled loop's transition matrix over one sample (ZOH plant, or the map of a
    discrete-time plant; delays), assembled."""
    from scipy.linalg import expm

    A, B, C = plant
    sc = setup.scenario
    Ts = sc.sample_time
    n = A.shape[0]
    nch = setup.nch
    if sc.plant.discrete:  # the plant's map is its transition over one sample already
        Phi, Gam = A, B
    else:
        M = expm(np.block([[A, B], [np.zeros((nch, n + nch))]]) * Ts)
        Phi, Gam = M[:n, :n], M[:n, n:]
    ds = setup.discrete
    sizes = [d.nstates for d in ds]
    delays = [ch.delay for ch in sc.channels]
    N = n + sum(sizes) + sum(delays)
    Acl = np.zeros((N, N))
    o = n
    pend = n + sum(sizes)
    for c, (d, ch) in enumerate(zip(ds, sc.channels, strict=True)):
        m = d.nstates
        de, du = d.D[0, 0], d.D[0, 1]
        row_cmd = np.zeros(N)
        if ch.delay:
            row_cmd[o : o + m] = d.C[0]
            row_cmd[:n] = de * C[c]
            row_cmd[pend] = du
            row_app = np.zeros(N)
            row_app[pend] = 1.0
        else:
            g_ = 1.0 / (1.0 - du)
            row_cmd[o : o + m] = g_ * d.C[0]
            row_cmd[:n] = g_ * de * C[c]
            row_app = row_cmd
        row_obs = row_cmd if ch.observer_input == "command" else row_app
        Acl[:n] += np.outer(Gam[:, c], row_app)
        Acl[o : o + m, o : o + m] += d.Phi
        Acl[o : o + m, :n] += np.outer(d.Gamma[:, 0], C[c])
        Acl[o : o + m] += np.outer(d.Gamma[:, 1], row_obs)
        if ch.delay:
            Acl[pend] = row_cmd
            pend += 1
        o += m
    Acl[:n, :n] += Phi
    return Acl


def operating_point_summary(setup) -> dict | None:
    """The rest state the loop of ``setup`` is linearised at (``x``: plant states,
    ``holding_inputs``) and how it was found, as a JSON-ready dict; ``None`` without one."""
    sc = setup.scenario
    op = operating_point(setup)
    if op is None:
        return None
    how = ("the plant's equilibrium" if sc.plant.equilibrium is not None
           else "solved for the holding inputs")  # fmt: skip
    return {"x": op[0][: sc.plant.nx].tolist(), "holding_inputs": op[1].tolist(), "how": how}
