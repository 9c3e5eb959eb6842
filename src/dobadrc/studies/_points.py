"""The runs of a sweep: a :class:`SweepPoint` (scheme, beta scale, plant parameters) and the
grids and Monte Carlo draws that make them (paper eq 35: the beta scale)."""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np

from ..loop._budget import check_sweep

__all__ = ["SweepPoint", "beta_grid", "grid_points", "monte_carlo_points", "parse_range"]


@dataclass(frozen=True)
class SweepPoint:
    """One run of a sweep: scheme (``None``: as the scenario has it), beta scale of every
    channel, and plant-parameter overrides by name."""

    scheme: str | None
    beta_scale: float
    params: dict = field(default_factory=dict)
    sample: int = -1  # Monte Carlo sample index (-1: grid point)


def parse_range(text: str, name: str = "range") -> np.ndarray:
    """``START:STOP:NUM`` (inclusive, NUM >= 1) or a single number, as an array."""
    parts = text.split(":")
    try:
        if len(parts) == 1:
            return np.array([float(parts[0])])
        if len(parts) != 3:
            raise ValueError
        a, b, n = float(parts[0]), float(parts[1]), int(parts[2])
    except ValueError:
        raise ValueError(f"{name} must be START:STOP:NUM or a number (got {text!r})") from None
    if n < 1 or not (math.isfinite(a) and math.isfinite(b)):
        raise ValueError(f"{name}: NUM must be >= 1 and START, STOP finite (got {text!r})")
    return np.linspace(a, b, n)


def beta_grid(start=0.5, stop=1.5, num=21) -> np.ndarray:
    """The beta scales of eq 35 (SPEC: 21 points from 0.5 to 1.5)."""
    return np.linspace(start, stop, num)


def grid_points(
    schemes, beta_scales, params: dict | None = None, *, plant=None
) -> list[SweepPoint]:
    """Cartesian product of schemes, beta scales and plant-parameter values (checked against
    ``plant``'s parameter names when given)."""
    params = params or {}
    if plant is not None:
        for name in params:
            plant.param_index(name)
    names = list(params)
    check_sweep(len(schemes) * len(beta_scales) * math.prod(len(params[n]) for n in names))
    pts = []
    for scheme in schemes:
        for combo in itertools.product(*(params[n] for n in names)):
            for b in beta_scales:
                pts.append(
                    SweepPoint(scheme, float(b), dict(zip(names, map(float, combo), strict=True)))
                )
    return pts


def monte_carlo_points(
    schemes, beta_scales, n: int, *, seed: int, spread: float, names, nominal: dict
) -> list[SweepPoint]:
    """``n`` random plants: each parameter of ``names`` times ``1 + spread * U(-1, 1)``
    around ``nominal`` (``name -> value``).

    The same ``n`` plants are used for every scheme and beta scale (paired comparison).
    """
    if n < 1:
        raise ValueError(f"monte-carlo N must be >= 1 (got {n})")
    if not 0 < spread < 1:
        raise ValueError(f"spread must be in (0, 1) (got {spread})")
    check_sweep(len(schemes) * len(beta_scales) * n)  # before the points exist
    names = list(names)
    for name in names:
        if name not in nominal:
            raise ValueError(f"unknown plant parameter {name!r}; known: {', '.join(nominal)}")
    rng = np.random.default_rng(seed)
    factors = 1.0 + spread * rng.uniform(-1.0, 1.0, (n, len(names)))
    base = nominal
    pts = []
    for scheme in schemes:
        for b in beta_scales:
            for i in range(n):
                crane = {nm: base[nm] * factors[i, j] for j, nm in enumerate(names)}
                pts.append(SweepPoint(scheme, float(b), crane, sample=i))
    return pts
