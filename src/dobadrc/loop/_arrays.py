"""A scenario as the compiled engine sees it: named tuples of arrays.

:class:`Shared` holds what every member of a batch has in common (wiring, references,
disturbances, bounds, sampling settings); :class:`Run` what a member owns (plant parameters,
initial state, state layout, controller matrices, feedforward gains), with a leading batch
axis in :class:`Batch`.  State layout of a run::

    s = [ plant x (nx) | controller of channel 0 | ... | channel nch-1 | ISE_0 .. ISE_nch-1 ]
          off[c] .. off[c+1] is channel c's controller; off[nch] + c is its ISE (eq 34)

The controllers' state matrices are kept twice: dense (``cA``, for the linearisation and the
Python side) and as compressed rows (``aN``, ``aJ``, ``aV``: per row ``i`` of channel ``c``
the ``aN[c, i]`` nonzero entries, columns ``aJ[c, i, :aN]`` ascending, values ``aV``) for
the right-hand side.  The realisations the designs produce are sparse (companion blocks: 22
of the 80 entries of the crane's DOB+ADRC controllers are nonzero), and the dense product
added the zeros (the loop RHS 433 -> 389 ns per call, measured side by side).  Skipping a zero
entry leaves every sum the same to the last bit for finite states (``acc + 0.0 * s_j ==
acc``, the order of the other terms kept).
"""

from __future__ import annotations

import functools
from collections import namedtuple
from dataclasses import dataclass

import numpy as np

from ..design.discrete._direct import discretize_controller
from ._budget import check_run
from ._groups import input_mixing

__all__ = ["Batch", "Run", "RunSetup", "Shared", "build", "compressed_rows", "stack"]

Shared = namedtuple(
    "Shared",
    "ch_out ch_in ch_order ref_kind ref_par ref_c0 ref_n0 ref_cn ref_nn ref_tab "
    "d_kind d_in d_par d_tab tables bounds nx nu ny sampled Ts lim_lo lim_hi rate delay obs_cmd "
    "n_kind n_par n_tab discrete mixed mix u_off",
)
Run = namedtuple("Run", "p x0 off ns cA cBe cBu cC cD ff dPhi dGam dC dD aN aJ aV")
Batch = Run  # same fields, each with a leading batch axis


@dataclass
class RunSetup:
    """One scenario, designed and packed: what the engines integrate."""

    scenario: object
    shared: Shared
    run: Run
    controllers: tuple  # design objects, per channel
    systems: tuple  # their continuous realisations
    discrete: tuple | None  # sampled mode: DiscreteSystem per channel
    breaks: np.ndarray
    t_out: np.ndarray

    @property
    def sampled(self) -> bool:
        """Whether the controllers are sampled-data ones."""
        return self.discrete is not None

    @property
    def nch(self) -> int:
        """Number of channels."""
        return len(self.controllers)


def _shared(sc) -> tuple[Shared, list]:
    pl = sc.plant
    chans = sc.channels
    nch = len(chans)
    T = float(sc.t_final)
    tables = []
    off = 0
    K = 1 + max(2 * 11 + 2, 1)
    ref_kind = np.zeros(nch, np.int64)
    ref_par = np.zeros((nch, 4))
    c0 = np.zeros((nch, K))
    cn = np.zeros((nch, K))
    n0 = np.zeros(nch, np.int64)
    nn = np.zeros(nch, np.int64)
    ref_tab = np.zeros((nch, 2), np.int64)
    breaks = {0.0, T}
    for c, ch in enumerate(chans):
        rows = ch.reference.rows(int(ch.order), T)
        ref_kind[c] = rows.kind
        ref_par[c] = rows.par
        n0[c], nn[c] = rows.c0.size, rows.cn.size
        c0[c, : rows.c0.size] = rows.c0
        cn[c, : rows.cn.size] = rows.cn
        if rows.table.size:
            ref_tab[c] = (off, rows.table.size // 2)
            tables.append(rows.table)
            off += rows.table.size
        breaks.update(ch.reference.breaks())
    nd = len(sc.disturbances)
    d_kind = np.zeros(nd, np.int64)
    d_in = np.zeros(nd, np.int64)
    d_par = np.zeros((nd, 4))
    d_tab = np.zeros((nd, 2), np.int64)
    for k, d in enumerate(sc.disturbances):
        kind, par, table = d.rows(T)
        d_kind[k], d_in[k], d_par[k] = kind, d.input, par
        if table.size:
            d_tab[k] = (off, table.size)
            tables.append(table)
            off += table.size
        breaks.update(d.breaks())
    n_kind = np.zeros(nch, np.int64)  # measurement noise (dobadrc.noise): kind, (dt, q), table
    n_par = np.zeros((nch, 2))
    n_tab = np.zeros((nch, 2), np.int64)
    for c, ch in enumerate(chans):
        if ch.noise is not None:
            n_kind[c], n_par[c, 0], n_par[c, 1], table = ch.noise.rows(c, ch.sample_time, T)
            if table.size:
                n_tab[c] = (off, table.size)
                tables.append(table)
                off += table.size
    lims = np.array([ch.limits for ch in chans], dtype=float).reshape(nch, 2)
    Ts = sc.sample_time
    mixing = input_mixing(sc)
    sh = Shared(
        np.array([ch.output for ch in chans], np.int64),
        np.array([ch.input for ch in chans], np.int64),
        np.array([int(ch.order) for ch in chans], np.int64),
        ref_kind,
        ref_par,
        c0,
        n0,
        cn,
        nn,
        ref_tab,
        d_kind,
        d_in,
        d_par,
        d_tab,
        np.concatenate(tables) if tables else np.zeros(1),
        pl.bounds.astype(float),
        pl.nx,
        pl.nu,
        pl.ny,
        0 if Ts is None else 1,
        0.0 if Ts is None else float(Ts),
        lims[:, 0].copy(),
        lims[:, 1].copy(),
        np.array([ch.rate_limit or np.inf for ch in chans], dtype=float),
        np.array([1 if ch.delay else 0 for ch in chans], np.int64),
        np.array([1 if ch.observer_input == "command" else 0 for ch in chans], np.int64),
        n_kind,
        n_par,
        n_tab,
        1 if pl.discrete else 0,  # f is the next state (a difference plant at the rate Ts)
        0 if mixing is None else 1,  # channel groups (dobadrc.loop._groups)
        np.zeros((pl.nu, nch)) if mixing is None else mixing[0],
        np.zeros(pl.nu) if mixing is None else mixing[1],
    )
    return sh, sorted(b for b in breaks if 0.0 <= b <= T)


@functools.lru_cache(maxsize=4096)
def _system(controller):
    """A design object's realisation (the cached designs of sweeps reuse theirs)."""
    return controller.system()


def _discretized(controller, Ts, ch, k):
    try:
        return discretize_controller(controller, Ts, ch.discretization)
    except ValueError as exc:
        raise ValueError(f"channel {ch.name or k}: {exc}") from None


def compressed_rows(cA):
    """``(aN, aJ, aV)``: the nonzero entries of each row of ``cA`` (shape ``(nch, m, m)``),
    columns ascending, padded with zeros (see the module docstring)."""
    nz = cA != 0.0  # -0.0 is a zero
    aN = nz.sum(axis=-1).astype(np.int64)
    # a stable sort of "is zero" puts each row's nonzero columns first, ascending
    aJ = np.argsort(~nz, axis=-1, kind="stable").astype(np.int64)
    keep = np.arange(cA.shape[-1]) < aN[..., None]
    aJ = np.where(keep, aJ, 0)
    aV = np.where(keep, np.take_along_axis(cA, aJ, axis=-1), 0.0)
    return aN, aJ, aV


def build(sc) -> RunSetup:
    """Design every channel's controller and pack the scenario for the engines."""
    sh, breaks = _shared(sc)
    ctrls = tuple(ch.design() for ch in sc.channels)
    systems = tuple(_system(c) for c in ctrls)
    discrete = None
    if sc.sample_time is not None:
        discrete = tuple(
            _discretized(c, sc.sample_time, ch, k)
            for k, (c, ch) in enumerate(zip(ctrls, sc.channels, strict=True))
        )
    nch = len(ctrls)
    sizes = [s.nstates for s in systems]
    m = max(max(sizes), 1)
    nx = sc.plant.nx
    off = np.zeros(nch + 1, np.int64)
    off[0] = nx
    for c, n in enumerate(sizes):
        off[c + 1] = off[c] + n
    ns = int(off[nch] + nch)
    cA = np.zeros((nch, m, m))
    cBe, cBu, cC = np.zeros((nch, m)), np.zeros((nch, m)), np.zeros((nch, m))
    cD = np.zeros(nch)
    dPhi, dGam = np.zeros((nch, m, m)), np.zeros((nch, m, 2))
    dC, dD = np.zeros((nch, m)), np.zeros((nch, 2))
    for c, lin in enumerate(systems):
        n = lin.nstates
        iu = lin.index("u")
        if lin.D[iu, 1] != 0.0:
            raise ValueError(f"channel {c}: controller has feedthrough from u_applied")
        cA[c, :n, :n] = lin.A
        cBe[c, :n], cBu[c, :n] = lin.B[:, 0], lin.B[:, 1]
        cC[c, :n], cD[c] = lin.C[iu], lin.D[iu, 0]
        if discrete is not None:
            d = discrete[c]
            if d.nstates != n:
                raise ValueError(f"channel {c}: discrete controller changed its state count")
            if d.D[0, 1] >= 1.0:
                raise ValueError(f"channel {c}: discrete controller has D_u >= 1")
            dPhi[c, :n, :n], dGam[c, :n], dC[c, :n], dD[c] = d.Phi, d.Gamma, d.C[0], d.D[0]
    x0 = np.zeros(ns)
    x0[:nx] = sc.initial_state()
    run = Run(
        sc.plant_params(),
        x0,
        off,
        ns,
        cA,
        cBe,
        cBu,
        cC,
        cD,
        np.array([ch.feedforward_gain() for ch in sc.channels]),
        dPhi,
        dGam,
        dC,
        dD,
        *compressed_rows(cA),
    )
    dt = sc.solver.output_dt
    T = float(sc.t_final)
    check_run(T, dt, sc.sample_time, n_states=ns)  # before anything of that size is allocated
    t_out = np.arange(0.0, T + 0.5 * dt, dt)
    t_out[-1] = min(t_out[-1], T)
    return RunSetup(sc, sh, run, ctrls, systems, discrete, np.array(breaks), t_out)


def stack(runs) -> Batch:
    """Stack :class:`Run` tuples along a new batch axis (padding to the largest sizes)."""
    runs = list(runs)
    m = max(r.cA.shape[1] for r in runs)
    ns = max(r.ns for r in runs)

    def pad(a, shape):
        out = np.zeros(shape, a.dtype)
        out[tuple(slice(0, k) for k in a.shape)] = a
        return out

    nch = runs[0].cA.shape[0]
    return Batch(
        np.stack([r.p for r in runs]),
        np.stack([pad(r.x0, (ns,)) for r in runs]),
        np.stack([r.off for r in runs]),
        np.array([r.ns for r in runs], np.int64),
        np.stack([pad(r.cA, (nch, m, m)) for r in runs]),
        np.stack([pad(r.cBe, (nch, m)) for r in runs]),
        np.stack([pad(r.cBu, (nch, m)) for r in runs]),
        np.stack([pad(r.cC, (nch, m)) for r in runs]),
        np.stack([r.cD for r in runs]),
        np.stack([r.ff for r in runs]),
        np.stack([pad(r.dPhi, (nch, m, m)) for r in runs]),
        np.stack([pad(r.dGam, (nch, m, 2)) for r in runs]),
        np.stack([pad(r.dC, (nch, m)) for r in runs]),
        np.stack([r.dD for r in runs]),
        np.stack([pad(r.aN, (nch, m)) for r in runs]),
        np.stack([pad(r.aJ, (nch, m, m)) for r in runs]),
        np.stack([pad(r.aV, (nch, m, m)) for r in runs]),
    )
