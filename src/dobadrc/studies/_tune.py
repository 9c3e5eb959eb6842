"""A tuner that finds a robust design (issue 12): search every channel's paper tuning
``(wn, zeta, eps)`` (eq 16-17) for the lowest nominal ISE among the designs whose linearised
loop is stable on at least ``min_stable`` of an uncertainty box.

Objective of a candidate ``x`` (per channel ``log10 wn``, ``zeta``, ``eps``)::

    J(x) = sum_c ISE_c(x) / ISE_c(x0)  +  1000 * max(0, min_stable - stable_fraction(x))

with the ISE of the nominal run (fast engine; a run that does not complete or is unstable
costs 1e6) and the stable fraction over ``samples`` scrambled Sobol plants
(:func:`~dobadrc.studies.robust_set`).  The optimiser is scipy's
``differential_evolution``: derivative-free (the stable fraction is piecewise constant),
bounded, seeded (reproducible), and it evaluates a population, which suits an objective
of a few hundred milliseconds; optuna would add a dependency for no gain here.  Every
evaluated candidate is kept, so the Pareto front of nominal ISE against stable fraction comes
for free.  The winner is re-evaluated on ``final_samples`` plants (another Sobol seed).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

__all__ = ["TuneResult", "TuneSettings", "pareto_front", "tune", "tuned_config"]


@dataclass(frozen=True)
class TuneSettings:
    """Settings of :func:`tune` (the command line's flags)."""

    spread: float = 0.1
    samples: int = 128
    final_samples: int = 1024
    min_stable: float = 0.95
    params: tuple | None = None
    maxiter: int = 8
    popsize: int = 6
    seed: int = 0
    wn_factor: float = 4.0  # wn searched in [wn0 / f, wn0 * f]
    zeta: tuple = (0.5, 3.0)
    eps: tuple = (0.05, 0.6)


@dataclass
class TuneResult:
    """What :func:`tune` found: per channel ``(wn, zeta, eps)``, nominal ISE per channel,
    the stable fraction on the final sample, and every evaluated candidate."""

    tunings: list
    ise: dict
    ise_start: dict
    stable_fraction: float
    stable_fraction_start: float
    feasible: bool
    evaluations: list = field(default_factory=list)
    elapsed_s: float = 0.0

    def pareto(self) -> list:
        """Nondominated evaluations (lower ISE sum, higher stable fraction)."""
        return pareto_front(self.evaluations)

    def plot(self, ax=None):
        """Nominal ISE (relative to the start) against stable fraction, the front marked."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(6, 4.5), constrained_layout=True)
        ev = [e for e in self.evaluations if math.isfinite(e["ise_rel"])]
        ax.scatter([e["stable_fraction"] for e in ev], [e["ise_rel"] for e in ev], s=8,
                   c="0.7", label="evaluated")  # fmt: skip
        front = self.pareto()
        ax.plot([e["stable_fraction"] for e in front], [e["ise_rel"] for e in front], "o-",
                c="tab:blue", label="Pareto front")  # fmt: skip
        ax.axhline(1.0, c="k", lw=0.8, ls=":", label="start (paper tuning)")
        ax.set_yscale("log")
        ax.set_xlabel("stable fraction (linearised, uncertainty box)")
        ax.set_ylabel("nominal ISE, sum over channels / start")
        ax.legend(fontsize=8)
        return ax


def pareto_front(evaluations) -> list:
    """The evaluations no other one beats in both ISE (lower) and stable fraction (higher),
    by increasing stable fraction."""
    ev = sorted((e for e in evaluations if math.isfinite(e["ise_rel"])),
                key=lambda e: (-e["stable_fraction"], e["ise_rel"]))  # fmt: skip
    front, best = [], math.inf
    for e in ev:
        if e["ise_rel"] < best:
            front.append(e)
            best = e["ise_rel"]
    return front[::-1]


def _paper_channels(scenario):
    out = []
    for ch in scenario.channels:
        if not (isinstance(ch.tuning, tuple) and len(ch.tuning) == 3):
            raise ValueError(f"channel {ch.name}: the tuner searches the paper's (wn, zeta, "
                             "eps); give the channel wn, zeta, eps")  # fmt: skip
        out.append(tuple(float(v) for v in ch.tuning))
    return out


def _with(scenario, tunings):
    chans = tuple(ch.replace(tuning=tuple(t), controller=None) for ch, t in
                  zip(scenario.channels, tunings, strict=True))  # fmt: skip
    return scenario.replace(channels=chans)


def tune(scenario, settings: TuneSettings = TuneSettings(), progress=None) -> TuneResult:
    """Search the channels' tunings of ``scenario`` (see module docstring).

    ``progress(done, best)`` is called after every evaluation when given.
    """
    from scipy.optimize import differential_evolution

    from ..simulation import simulate
    from ._robust import robust_set

    s = settings
    if not 0 < s.min_stable <= 1:
        raise ValueError(f"min_stable must be in (0, 1] (got {s.min_stable})")
    if s.samples < 1 or s.final_samples < 1:
        raise ValueError("samples must be >= 1")
    t0 = time.perf_counter()
    start = _paper_channels(scenario)
    names = list(s.params) if s.params else None
    evaluations: list = []

    def measure(tunings, samples, seed):
        try:
            sc = _with(scenario, tunings)
            res = simulate(sc, "fast", record=False)
            ise = {n: res.ISE(n) for n in sc.channel_names} if res.stable else None
            frac = robust_set(sc, s.spread, names, samples=samples, seed=seed).stable_fraction
        except ValueError:  # a design the channel refuses (e.g. an unreachable rest)
            return None, 0.0
        return ise, frac

    ise0, frac0 = measure(start, s.samples, s.seed)
    if ise0 is None:
        raise ValueError("the starting design is not stable on the nominal plant")

    def decode(x):
        return [(10.0 ** x[3 * c], x[3 * c + 1], x[3 * c + 2]) for c in range(len(start))]

    def objective(x):
        tunings = decode(x)
        ise, frac = measure(tunings, s.samples, s.seed)
        rel = math.inf if ise is None else sum(ise[n] / ise0[n] for n in ise0)
        evaluations.append({"tunings": [list(t) for t in tunings], "ise": ise,
                            "ise_rel": rel, "stable_fraction": frac})  # fmt: skip
        if progress:
            progress(len(evaluations), min(e["ise_rel"] for e in evaluations))
        penalty = 1000.0 * max(0.0, s.min_stable - frac)
        return (1e6 if ise is None else rel) + penalty

    bounds, x0 = [], []
    for wn, zeta, eps in start:
        bounds += [(math.log10(wn / s.wn_factor), math.log10(wn * s.wn_factor)), s.zeta, s.eps]
        x0 += [math.log10(wn), min(max(zeta, s.zeta[0]), s.zeta[1]),
               min(max(eps, s.eps[0]), s.eps[1])]  # fmt: skip
    differential_evolution(objective, bounds, x0=np.array(x0), seed=s.seed, maxiter=s.maxiter,
                           popsize=s.popsize, polish=False, init="sobol", tol=0.0)  # fmt: skip
    feasible = [e for e in evaluations if e["stable_fraction"] >= s.min_stable
                and math.isfinite(e["ise_rel"])]  # fmt: skip
    pick = (min(feasible, key=lambda e: e["ise_rel"]) if feasible else
            max(evaluations, key=lambda e: (e["stable_fraction"], -e["ise_rel"])))  # fmt: skip
    tunings = [tuple(t) for t in pick["tunings"]]
    ise, frac = measure(tunings, s.final_samples, s.seed + 1)  # a fresh sample
    _, frac_start = measure(start, s.final_samples, s.seed + 1)
    return TuneResult(tunings, ise or {}, ise0, frac, frac_start,
                      bool(feasible) and frac >= s.min_stable - 0.02, evaluations,
                      time.perf_counter() - t0)  # fmt: skip


def tuned_config(path: str, kind: str, sc, *, tunings) -> str:
    """The config file at ``path`` with every channel's ``(wn, zeta, eps)`` replaced by
    ``tunings`` (TOML text; ``kind``: "generic" or "crane", the file's dialect; ``sc``: its
    scenario).  A plant file is named by its absolute path, so the result runs from anywhere."""
    import os

    from .._toml import dumps, read_toml

    data = read_toml(path)
    base = os.path.dirname(os.path.abspath(path))
    if kind == "generic":
        plant = data.get("plant", {})
        if "file" in plant:
            plant["file"] = os.path.normpath(os.path.join(base, plant["file"]))
        for ch, t in zip(data["channel"], tunings, strict=True):
            ch.update(wn=t[0], zeta=t[1], eps=t[2])
    else:
        for name, t in zip(sc.channel_names, tunings, strict=True):
            data.setdefault(name, {}).update(wn=t[0], zeta=t[1], eps=t[2])
    return dumps(data)
