"""A tuner that returns a design one would deploy: search every channel's paper tuning
``(wn, zeta, eps)`` (eq 16-17) for the best trade of tracking, effort and noise among the
designs whose linearised loop is stable on at least ``min_stable`` of an uncertainty box and
that meet the margin and bandwidth constraints.

Objective of a candidate ``x`` (per channel ``log10 wn``, ``zeta``, ``eps``), every term
relative to the config's own tuning (the start ``x0``)::

    J(x) = sum_c [ ISE_c / ISE_c(x0) + w_u RMS(u_c) / RMS(u_c)(x0) + w_n N_c / N_c(x0) ]
           + 1000 * (max(0, min_stable - stable_fraction)  +  sum of constraint violations)

``ISE`` and the RMS input come from the nominal run (fast engine; a run that does not
complete or is unstable costs 1e6), ``N_c`` is the controller's noise gain, the
high-frequency gain of ``C S`` on the nominal chain (``|C(j inf)|``, or at the Nyquist
frequency when sampled: :func:`~dobadrc.analysis.noise_transfers`), and the stable fraction
is over ``samples`` scrambled Sobol plants (:func:`~dobadrc.studies.robust_set`).  The
constraints, each a relative violation: the phase margin and the disk margin of every
channel's loop on the plant, the others closed (:func:`~dobadrc.plant_loop_margins`), above
``min_phase_margin`` / ``min_disk_margin``; the observer bandwidth ``wo = wn / eps`` below
``max_wo_ts / Ts`` on sampled channels, below ``actuator_bandwidth`` when one is given, and
on a self-regulating plant (every pole of the plant linearised at the operating point in the
open left half-plane: a thermal or chemical process) below ``max_observer_ratio`` times its
fastest pole.

The optimiser is scipy's ``differential_evolution``: derivative-free (the stable fraction is
piecewise constant), bounded, seeded (reproducible), and it evaluates a population, which
suits an objective of a few hundred milliseconds; optuna would add a dependency for no gain
here.  Every evaluated candidate is kept, so the Pareto front of nominal ISE against stable
fraction comes for free.  The winner is re-evaluated on ``final_samples`` plants (another
Sobol seed).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

__all__ = ["TuneResult", "TuneSettings", "observer_caps", "pareto_front", "tune", "tuned_config"]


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
    effort_weight: float = 0.1
    noise_weight: float = 0.1
    min_phase_margin: float | None = None  # deg
    min_disk_margin: float | None = None
    max_wo_ts: float = 0.5
    actuator_bandwidth: float | None = None  # rad/s
    max_observer_ratio: float = 10.0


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
    #: per channel what the objective and the constraints read, for the design returned and
    #: for the config's tuning (the start), and the observer caps [rad/s]
    measured: dict | None = None
    measured_start: dict | None = None
    observer_caps: list | None = None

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
        ax.axhline(1.0, c="k", lw=0.8, ls=":", label="start (the config's tuning)")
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


def observer_caps(scenario, settings: TuneSettings) -> list:
    """Per channel the highest observer bandwidth ``wo`` [rad/s] the constraints allow
    (module docstring; ``inf`` where none applies)."""
    from ..loop import build
    from ..loop._stability import plant_linearisation

    s = settings
    caps = [math.inf] * len(scenario.channels)
    for c, ch in enumerate(scenario.channels):
        if ch.sample_time is not None:
            caps[c] = min(caps[c], s.max_wo_ts / ch.sample_time)
        if s.actuator_bandwidth is not None:
            caps[c] = min(caps[c], s.actuator_bandwidth)
    lin = plant_linearisation(build(scenario))
    if lin is not None and np.all(np.isfinite(lin[0])) and lin[0].size:
        poles = np.linalg.eigvals(lin[0])
        fastest = float(np.max(np.abs(poles)))
        # a self-regulating plant (every pole in the open left half-plane) only: where the
        # plant integrates or is unstable, its poles say nothing of the bandwidth it needs
        if fastest > 0 and np.all(poles.real < -1e-9 * fastest):
            caps = [min(cap, s.max_observer_ratio * fastest) for cap in caps]
    return caps


def _measure(scenario, tunings, s: TuneSettings, samples, seed):
    """Everything the objective reads of one candidate: per channel ISE, RMS input, noise
    gain, margins and ``wo``, and the stable fraction; ``None`` for a candidate that is
    refused or not stable on the nominal plant."""
    from ..analysis._noise import noise_transfers
    from ..analysis._plant_loops import plant_loop_margins
    from ..simulation import simulate
    from ._robust import robust_set

    try:
        sc = _with(scenario, tunings)
        res = simulate(sc, "fast", record=True)
        if not res.stable:
            return None
        st = res.setup  # the run's own designs and discretisations
        m = res.metrics()
        out = {"channels": {}}
        for c, (name, ch) in enumerate(zip(sc.channel_names, sc.channels, strict=True)):
            disc = st.discrete[c] if st.sampled else None
            noise = noise_transfers(st.controllers[c], disc, ch.delay).high_frequency_gain()
            d = {"ISE": m[name]["ISE"], "rms_input": m[name]["rms_input"], "noise_gain": noise,
                 "wo": tunings[c][0] / tunings[c][2]}  # fmt: skip
            if s.min_phase_margin is not None or s.min_disk_margin is not None:
                lm = plant_loop_margins(sc, name)
                pm = lm.phase_margin_deg
                d.update(phase_margin_deg=math.inf if pm is None else pm,
                         disk_margin=lm.disk_margin)  # fmt: skip
            out["channels"][name] = d
        out["stable_fraction"] = robust_set(sc, s.spread, list(s.params) if s.params else None,
                                            samples=samples, seed=seed).stable_fraction  # fmt: skip
    except ValueError:  # a design the channel refuses (e.g. an unreachable rest)
        return None
    return out


def _violation(meas, s: TuneSettings, caps) -> float:
    """The constraints' relative violations, summed (0: every one met)."""
    v = 0.0
    for d, cap in zip(meas["channels"].values(), caps, strict=True):
        v += max(0.0, d["wo"] / cap - 1.0)
        if s.min_phase_margin is not None:
            v += max(0.0, 1.0 - d["phase_margin_deg"] / s.min_phase_margin)
        if s.min_disk_margin is not None:
            v += max(0.0, 1.0 - d["disk_margin"] / s.min_disk_margin)
    return v


def tune(scenario, settings: TuneSettings = TuneSettings(), progress=None) -> TuneResult:
    """Search the channels' tunings of ``scenario`` (see module docstring).

    ``progress(done, best)`` is called after every evaluation when given.
    """
    from scipy.optimize import differential_evolution

    s = settings
    if not 0 < s.min_stable <= 1:
        raise ValueError(f"min_stable must be in (0, 1] (got {s.min_stable})")
    if s.samples < 1 or s.final_samples < 1:
        raise ValueError("samples must be >= 1")
    for name in ("effort_weight", "noise_weight"):
        if not getattr(s, name) >= 0:
            raise ValueError(f"{name} must be >= 0 (got {getattr(s, name)})")
    t0 = time.perf_counter()
    start = _paper_channels(scenario)
    caps = observer_caps(scenario, s)
    evaluations: list = []
    m0 = _measure(scenario, start, s, s.samples, s.seed)
    if m0 is None:
        raise ValueError("the starting design (the config's tuning) is not stable on the "
                         "nominal plant")  # fmt: skip
    ref = m0["channels"]

    def cost(meas):
        j = 0.0
        for name, d in meas["channels"].items():
            r = ref[name]
            j += d["ISE"] / r["ISE"] if r["ISE"] > 0 else 0.0
            j += s.effort_weight * (d["rms_input"] / r["rms_input"] if r["rms_input"] > 0
                                    else 0.0)  # fmt: skip
            j += s.noise_weight * (d["noise_gain"] / r["noise_gain"] if r["noise_gain"] > 0
                                   else 0.0)  # fmt: skip
        return j

    def decode(x):
        return [(10.0 ** x[3 * c], x[3 * c + 1], x[3 * c + 2]) for c in range(len(start))]

    def objective(x):
        tunings = decode(x)
        meas = _measure(scenario, tunings, s, s.samples, s.seed)
        if meas is None:
            rel, frac, j, viol = math.inf, 0.0, 1e6, 0.0
        else:
            rel = sum(meas["channels"][n]["ISE"] / ref[n]["ISE"] for n in ref)
            frac, j, viol = meas["stable_fraction"], cost(meas), _violation(meas, s, caps)
        evaluations.append({"tunings": [list(t) for t in tunings], "ise_rel": rel,
                            "objective": j, "violation": viol, "stable_fraction": frac,
                            "measured": meas})  # fmt: skip
        if progress:
            progress(len(evaluations), min(e["objective"] for e in evaluations))
        return j + 1000.0 * (max(0.0, s.min_stable - frac) + viol)

    bounds, x0 = [], []
    for (wn, zeta, eps), cap in zip(start, caps, strict=True):
        e0 = min(max(eps, s.eps[0]), s.eps[1])
        centre = min(wn, cap * e0)  # a start above the observer cap: the box moves below it
        bounds += [(math.log10(centre / s.wn_factor), math.log10(centre * s.wn_factor)), s.zeta,
                   s.eps]  # fmt: skip
        x0 += [math.log10(centre), min(max(zeta, s.zeta[0]), s.zeta[1]), e0]
    differential_evolution(objective, bounds, x0=np.array(x0), seed=s.seed, maxiter=s.maxiter,
                           popsize=s.popsize, polish=False, init="sobol", tol=0.0)  # fmt: skip
    feasible = [e for e in evaluations if e["stable_fraction"] >= s.min_stable
                and e["violation"] == 0.0 and math.isfinite(e["ise_rel"])]  # fmt: skip
    pick = (min(feasible, key=lambda e: e["objective"]) if feasible else
            min(evaluations, key=lambda e: (e["violation"], -e["stable_fraction"],
                                            e["objective"])))  # fmt: skip
    tunings = [tuple(t) for t in pick["tunings"]]
    final = _measure(scenario, tunings, s, s.final_samples, s.seed + 1)  # a fresh sample
    start_final = _measure(scenario, start, s, s.final_samples, s.seed + 1)
    frac = final["stable_fraction"] if final else 0.0
    chans = final["channels"] if final else {}
    return TuneResult(
        tunings=tunings,
        ise={n: d["ISE"] for n, d in chans.items()},
        ise_start={n: d["ISE"] for n, d in ref.items()},
        stable_fraction=frac,
        stable_fraction_start=start_final["stable_fraction"],
        feasible=bool(feasible) and frac >= s.min_stable - 0.02,
        evaluations=evaluations,
        elapsed_s=time.perf_counter() - t0,
        measured=final,
        measured_start=m0,
        observer_caps=caps,
    )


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
