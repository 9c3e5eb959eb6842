"""Stability intervals of a configured loop (any plant, linearised at its operating point):
the beta scale of every channel's controller, or the scale of one plant parameter (issue 12).

The loop's local stability at scale ``s`` is the sign of the spectral abscissa of the loop
linearised at its operating point (:func:`~dobadrc.loop.spectral_abscissa`,
continuous or sampled).  From ``s = 1`` (which must be stable) the scale is stepped
geometrically outward (ratio ``1 + step``, default 0.5 %) until the loop is unstable or the
bound (``1e-3`` / ``1e3``) is reached, and the crossing is bisected to ``rtol`` (1e-10).  A
window of instability narrower than one step can be missed, and the ends are as sharp as the
plant's central-difference Jacobian (the controllers enter with their exact matrices; on the
crane the beta-scale ends agree with the loop margins of
:func:`~dobadrc.plant_loop_margins` to 7e-12); on the nominal chain
:func:`dobadrc.analysis.beta_interval` is exact.  A scale at which the operating point does
not exist counts as unstable.  These are local (small-signal) intervals: a large transient
can leave the region of attraction earlier, which only a simulated sweep shows
(``dobadrc sweep``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._bisect import boundary
from ..loop._arrays import build
from ..loop._stability import spectral_abscissa
from ._points import SweepPoint
from ._sweep import point_scenario

__all__ = [
    "RobustSet",
    "beta_scale_interval",
    "param_scale_interval",
    "robust_set",
    "scale_interval",
]


def scale_interval(stable, lo=1e-3, hi=1e3, *, step=5e-3, rtol=1e-10) -> tuple:
    """``(s_min, s_max)`` around 1 of ``stable(s)`` (``None``: stable up to the bound)."""
    if not stable(1.0):
        raise ValueError("the loop is unstable at scale 1 (its operating point)")
    ends = []
    for direction, bound in ((-1, lo), (1, hi)):
        ratio = (1.0 + step) ** direction
        inside = 1.0
        while True:
            s = inside * ratio
            if (direction < 0 and s < bound) or (direction > 0 and s > bound):
                ends.append(None)
                break
            if not stable(s):  # bisect between the stable and the unstable scale
                ends.append(boundary(stable, inside, s, rtol))
                break
            inside = s
    return ends[0], ends[1]


NO_OPERATING_POINT = (
    "the loop has no operating point to linearise at: no rest state of the plant holds its "
    "outputs at the references' final values (none found from x0 with the holding inputs "
    "solved for); give it one ([plant.operating_point] x, u in a config; "
    "Plant.from_functions(..., equilibrium=...) in Python) or references that end where the "
    "plant can rest"
)


def _require_operating_point(scenario) -> None:
    from ..loop._stability import operating_point

    if operating_point(build(scenario)) is None:
        raise ValueError(NO_OPERATING_POINT)


def _stable(scenario) -> bool:
    a = spectral_abscissa(build(scenario))
    return bool(a < 0) and not math.isnan(a)


def beta_scale_interval(scenario, channel: str | None = None, **kw) -> dict:
    """Beta-scale interval of ``scenario`` (every channel's controller, or only ``channel``'s,
    designed with ``s * beta``; the plant unchanged), linearised at the operating point.

    For one channel, ``1 / beta_scale_max`` and ``1 / beta_scale_min`` are that loop's lower
    and upper gain margins with the other loops closed (``gain_margin_lower``/``_upper``).
    """
    _require_operating_point(scenario)
    if channel is None:
        lo, hi = scale_interval(lambda s: _stable(scenario.with_channels(beta_scale=s)), **kw)
        return {"beta_scale_min": lo, "beta_scale_max": hi}
    c = list(scenario.channel_names).index(channel) if channel in scenario.channel_names else -1
    if c < 0:
        known = ", ".join(scenario.channel_names)
        raise ValueError(f"unknown channel {channel!r}; known: {known}")

    def scaled(s):
        chans = list(scenario.channels)
        chans[c] = chans[c].replace(beta_scale=s)
        return scenario.replace(channels=tuple(chans))

    lo, hi = scale_interval(lambda s: _stable(scaled(s)), **kw)
    return {"channel": channel, "beta_scale_min": lo, "beta_scale_max": hi,
            "gain_margin_lower": None if hi is None else 1.0 / hi,
            "gain_margin_upper": None if lo is None else 1.0 / lo}  # fmt: skip


def param_scale_interval(scenario, name: str, **kw) -> dict:
    """Interval of the scale of plant parameter ``name`` (the simulated plant's; the
    controllers keep their model) for which the linearised loop is stable."""
    p0 = float(scenario.plant_params()[scenario.plant.param_index(name)])
    if p0 == 0.0:
        raise ValueError(f"plant parameter {name!r} is 0: a scale of it is meaningless")

    def stable(s):
        return _stable(point_scenario(scenario, SweepPoint(None, 1.0, {name: s * p0})))

    lo, hi = scale_interval(stable, **kw)
    return {"param": name, "nominal": p0, "scale_min": lo, "scale_max": hi}


@dataclass
class RobustSet:
    """Linearised stability over a sample of plants (:func:`robust_set`).

    ``factors[i, j]`` scales parameter ``names[j]`` of sample ``i``; ``abscissa[i]`` is the
    spectral abscissa [1/s] of the loop linearised there (``inf``: no operating point).
    """

    names: tuple
    nominal: np.ndarray
    factors: np.ndarray
    abscissa: np.ndarray
    spread: float
    method: str

    @property
    def stable(self) -> np.ndarray:
        """Verdict per sample (abscissa < 0)."""
        return self.abscissa < 0

    @property
    def stable_fraction(self) -> float:
        """Fraction of the samples whose linearised loop is stable."""
        return float(np.mean(self.stable))

    def worst(self) -> dict:
        """The sample with the largest abscissa: ``{"abscissa": a, name: value, ...}``."""
        i = int(np.argmax(np.where(np.isnan(self.abscissa), np.inf, self.abscissa)))
        out = {"abscissa": float(self.abscissa[i])}
        out.update({n: float(self.nominal[j] * self.factors[i, j])
                    for j, n in enumerate(self.names)})  # fmt: skip
        return out

    def values(self) -> np.ndarray:
        """Parameter values of every sample, shape ``(samples, len(names))``."""
        return self.factors * self.nominal

    def to_pandas(self):
        """One row per sample: the parameter values, ``abscissa`` and ``stable``."""
        import pandas as pd

        df = pd.DataFrame(self.values(), columns=list(self.names))
        df["abscissa"] = self.abscissa
        df["stable"] = self.stable
        return df

    def plot(self, x: str, y: str, ax=None):
        """The samples over parameters ``x`` and ``y``, stable and unstable marked."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(5.5, 4.5), constrained_layout=True)
        v = self.values()
        i, j = self.names.index(x), self.names.index(y)
        ok = self.stable
        ax.scatter(v[ok, i], v[ok, j], s=8, c="tab:green", label=f"stable ({ok.sum()})")
        ax.scatter(v[~ok, i], v[~ok, j], s=8, c="tab:red", marker="x",
                   label=f"unstable ({(~ok).sum()})")  # fmt: skip
        ax.plot(self.nominal[i], self.nominal[j], "k*", ms=12, label="nominal")
        ax.set_xlabel(x)
        ax.set_ylabel(y)
        ax.set_title(f"linearised stability, +-{100 * self.spread:g} % ({self.method})")
        ax.legend(fontsize=8)
        return ax


def robust_set(scenario, spread: float = 0.1, names=None, *, samples: int = 1024,
               seed: int = 0, method: str = "sobol") -> RobustSet:  # fmt: skip
    """Linearised stability of ``scenario`` over the box ``p * (1 + spread * [-1, 1])`` of
    the plant parameters ``names`` (default: all with a nonzero value).

    ``method``: ``"sobol"`` (scrambled Sobol points, ``scipy.stats.qmc``; ``samples`` rounded
    up to a power of two), ``"uniform"`` (independent uniform draws, the Monte Carlo of
    ``dobadrc sweep --monte-carlo``) or ``"grid"`` (``samples`` points per parameter, for one
    or two parameters).  Each sample is one linearisation (a few ms), no simulation.
    """
    if not 0 < spread < 1:
        raise ValueError(f"spread must be in (0, 1) (got {spread})")
    p = scenario.plant_params()
    allnames = scenario.plant.param_names
    names = tuple(names) if names else tuple(n for n, v in zip(allnames, p, strict=True) if v)
    nominal = np.array([p[scenario.plant.param_index(n)] for n in names], dtype=float)
    d = len(names)
    if method == "sobol":
        from scipy.stats import qmc

        m = max(0, math.ceil(math.log2(max(samples, 1))))
        u = qmc.Sobol(d, scramble=True, seed=seed).random_base2(m)
    elif method == "uniform":
        u = np.random.default_rng(seed).uniform(size=(samples, d))
    elif method == "grid":
        if d > 2:
            raise ValueError("method 'grid' takes one or two parameters")
        axes = [np.linspace(0.0, 1.0, samples)] * d
        u = np.stack([g.ravel() for g in np.meshgrid(*axes, indexing="ij")], axis=1)
    else:
        raise ValueError(f"method must be sobol, uniform or grid (got {method!r})")
    factors = 1.0 + spread * (2.0 * u - 1.0)
    ab = np.empty(len(factors))
    for i, f in enumerate(factors):
        point = SweepPoint(None, 1.0, dict(zip(names, (nominal * f).tolist(), strict=True)))
        ab[i] = spectral_abscissa(build(point_scenario(scenario, point)))
    return RobustSet(names, nominal, factors, ab, spread, method)
