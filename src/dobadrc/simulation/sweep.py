"""Batched runs: beta-scale grids, crane-parameter grids and Monte Carlo (paper eq 35, Fig. 5).

The fast engine stacks every run's arrays and integrates them in parallel chunks
(``kernel.integrate_batch``, numba ``prange`` over all cores); each chunk's rows are appended
to the CSV as soon as they exist, so an interrupted sweep keeps what it finished, and a
progress bar goes to stderr.  An unstable run is a row with ``stable=false``, never an error.
"""

from __future__ import annotations

import itertools
import math
import os
import sys
import time
from dataclasses import dataclass, field

import numpy as np

from ..plants import PARAM_NAMES
from .closed_loop import ENGINES, build_run, run_fast_batch, simulate
from .scenario import Scenario

__all__ = [
    "SweepPoint",
    "beta_grid",
    "grid_points",
    "monte_carlo_points",
    "parse_range",
    "run_sweep",
]

BASE_COLUMNS = ("scheme", "beta_scale")
RESULT_COLUMNS = (
    "ISE_y1",
    "ISE_y2",
    "stable",
    "reached_target",
    "status",
    "t_end",
    "end_effector_error_m",
    "spectral_abscissa",
)


@dataclass(frozen=True)
class SweepPoint:
    """One run of a sweep: scheme, controller beta scale and crane-parameter overrides."""

    scheme: str
    beta_scale: float
    crane: dict = field(default_factory=dict)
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


def grid_points(schemes, beta_scales, params: dict | None = None) -> list[SweepPoint]:
    """Cartesian product of schemes, beta scales and crane-parameter values."""
    params = params or {}
    for name in params:
        if name not in PARAM_NAMES:
            raise ValueError(f"unknown crane parameter {name!r}; known: {', '.join(PARAM_NAMES)}")
    names = list(params)
    pts = []
    for scheme in schemes:
        for combo in itertools.product(*(params[n] for n in names)):
            for b in beta_scales:
                pts.append(
                    SweepPoint(scheme, float(b), dict(zip(names, map(float, combo), strict=True)))
                )
    return pts


def monte_carlo_points(
    schemes, beta_scales, n: int, seed: int, spread: float, names=None, nominal=None
) -> list[SweepPoint]:
    """``n`` random cranes: each parameter times ``1 + spread * U(-1, 1)`` (g excluded).

    The same ``n`` cranes are used for every scheme and beta scale (paired comparison).
    """
    from ..plants import CraneParams

    if n < 1:
        raise ValueError(f"monte-carlo N must be >= 1 (got {n})")
    if not 0 < spread < 1:
        raise ValueError(f"spread must be in (0, 1) (got {spread})")
    nominal = nominal or CraneParams()
    names = list(names) if names else [p for p in PARAM_NAMES if p != "g"]
    for name in names:
        if name not in PARAM_NAMES:
            raise ValueError(f"unknown crane parameter {name!r}")
    rng = np.random.default_rng(seed)
    factors = 1.0 + spread * rng.uniform(-1.0, 1.0, (n, len(names)))
    base = nominal.as_dict()
    pts = []
    for scheme in schemes:
        for b in beta_scales:
            for i in range(n):
                crane = {nm: base[nm] * factors[i, j] for j, nm in enumerate(names)}
                pts.append(SweepPoint(scheme, float(b), crane, sample=i))
    return pts


class Progress:
    """A minimal progress bar on stderr (rate and ETA); silent when disabled."""

    def __init__(self, total: int, label: str, enabled: bool = True):
        self.total, self.label, self.enabled = total, label, enabled and total > 0
        self.done, self.t0 = 0, time.perf_counter()

    def update(self, k: int) -> None:
        """Advance by ``k`` runs and redraw."""
        self.done += k
        if not self.enabled:
            return
        frac = self.done / self.total
        el = time.perf_counter() - self.t0
        eta = el / frac - el if frac > 0 else float("nan")
        bar = "#" * int(30 * frac)
        sys.stderr.write(
            f"\r{self.label} [{bar:<30s}] {self.done}/{self.total} {el:5.1f}s eta {eta:4.1f}s"
        )
        if self.done >= self.total:
            sys.stderr.write("\n")
        sys.stderr.flush()


def _row(point: SweepPoint, res, param_names) -> dict:
    row = {"scheme": point.scheme, "beta_scale": point.beta_scale}
    for nm in param_names:
        row[nm] = point.crane.get(nm, float("nan"))
    if point.sample >= 0:
        row["sample"] = point.sample
    s = res.summary()
    for c in RESULT_COLUMNS:
        row[c] = s[c]
    return row


def _csv_line(row, columns) -> str:
    out = []
    for c in columns:
        v = row.get(c, "")
        if isinstance(v, bool):
            out.append("true" if v else "false")
        elif isinstance(v, float):
            out.append(repr(v))
        else:
            out.append(str(v).replace(",", ";"))
    return ",".join(out)


def run_sweep(
    scenario: Scenario,
    points,
    engine: str = "fast",
    workers: int | None = None,
    progress: bool = True,
    csv_path: str | None = None,
    chunk: int | None = None,
    rtol: float | None = None,
    atol: float | None = None,
) -> list[dict]:
    """Run every point; returns one row (dict) per point, in order.

    Parameters
    ----------
    scenario : Scenario
        Base scenario; each point replaces its ``beta_scale`` and crane parameters.
    points : list of SweepPoint
    engine : {"fast", "reference"}
    workers : int, optional
        Threads for the fast engine (default: all cores).
    progress : bool
        Progress bar on stderr.
    csv_path : str, optional
        Rows are appended here as they finish (the header first); a temporary name is used
        until the sweep is complete.
    chunk : int, optional
        Runs per parallel batch (default ``16 * threads``).
    """
    if engine not in ENGINES:
        raise ValueError(f"engine must be one of {', '.join(ENGINES)} (got {engine!r})")
    points = list(points)
    param_names = sorted({k for p in points for k in p.crane})
    columns = list(BASE_COLUMNS) + param_names
    if any(p.sample >= 0 for p in points):
        columns.append("sample")
    columns += list(RESULT_COLUMNS)
    tmp = None
    fh = None
    if csv_path:
        tmp = csv_path + ".partial"
        fh = open(tmp, "w")  # noqa: SIM115
        fh.write(",".join(columns) + "\n")
    bar = Progress(len(points), f"sweep ({engine})", progress)
    rows: list[dict] = []
    rtol = scenario.solver.rtol if rtol is None else rtol
    atol = scenario.solver.atol if atol is None else atol
    try:
        if engine == "fast":
            import numba

            threads = workers or numba.config.NUMBA_NUM_THREADS
            numba.set_num_threads(max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS)))
            size = chunk or max(16, 16 * numba.get_num_threads())
            for k in range(0, len(points), size):
                part = points[k : k + size]
                results = _fast_batch(scenario, part, rtol, atol)
                new = [_row(p, r, param_names) for p, r in zip(part, results, strict=True)]
                rows += new
                if fh:
                    fh.write("".join(_csv_line(r, columns) + "\n" for r in new))
                    fh.flush()
                bar.update(len(part))
        else:
            for p in points:
                sc = scenario.replace(beta_scale=p.beta_scale)
                crane = scenario.crane.replace(**p.crane) if p.crane else None
                res = simulate(
                    sc, p.scheme, "reference", record=False, rtol=rtol, atol=atol, crane=crane
                )
                row = _row(p, res, param_names)
                rows.append(row)
                if fh:
                    fh.write(_csv_line(row, columns) + "\n")
                    fh.flush()
                bar.update(1)
    finally:
        if fh:
            fh.close()
    if tmp:
        os.replace(tmp, csv_path)
    return rows


def _fast_batch(scenario: Scenario, points, rtol, atol):
    """Integrate a list of points in one parallel kernel call."""
    setups = []
    for p in points:
        sc = scenario.replace(beta_scale=p.beta_scale)
        crane = scenario.crane.replace(**p.crane) if p.crane else None
        setups.append(build_run(sc, p.scheme, crane))
    return run_fast_batch(setups, False, rtol, atol)
