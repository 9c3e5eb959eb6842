"""Batched runs of any scenario: grids over the channels' beta scale and any plant parameter
by name, and Monte Carlo (paper eq 35, Fig. 5 on the crane).

The fast engine stacks every run's arrays and integrates them in parallel chunks
(``integrator.integrate_batch``, numba ``prange`` over all cores); each chunk's rows are appended
to the CSV as soon as they exist, so an interrupted sweep keeps what it finished, and a
progress bar goes to stderr.  An unstable run is a row with ``stable=false``, never an error.
"""

from __future__ import annotations

import contextlib
import os
import sys
import time
from dataclasses import dataclass

from .. import _csv
from .._files import check_target, temp_prefix
from ..loop._arrays import build
from ..loop._budget import check_sweep
from ..simulation._engines import ENGINES, run_batch, simulate
from ..simulation._specs import SPEC_NAMES
from ._points import SweepPoint

__all__ = ["InProcess", "SweepJob", "default_chunk", "point_scenario", "run_sweep"]

BASE_COLUMNS = ("scheme", "beta_scale")
RESULT_COLUMNS = ("stable", "status", "t_end", "spectral_abscissa", "tracked")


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

    def close(self) -> None:
        """End a bar left half drawn (an interrupted or failed sweep), so that what is
        printed next starts on its own line."""
        if self.enabled and 0 < self.done < self.total:
            sys.stderr.write("\n")
            sys.stderr.flush()


def _row(point: SweepPoint, res, param_names, extra, specs) -> dict:
    row = {"scheme": point.scheme or "", "beta_scale": point.beta_scale}
    for nm in param_names:
        row[nm] = point.params.get(nm, float("nan"))
    if point.sample >= 0:
        row["sample"] = point.sample
    for name in res.channel_names:  # up to t_end; summaries rank completed, stable runs only
        row[f"ISE_{name}"] = res.ISE(name)
    row.update(tracked=res.tracked, stable=res.stable, status=res.status, t_end=res.t_end)
    row["spectral_abscissa"] = res.spectral_abscissa
    if specs:
        for name, d in res.specs().items():
            for spec in SPEC_NAMES:
                row[f"{spec}_{name}"] = d[spec]
    if extra is not None:
        row.update(extra(res))
    return row


def point_scenario(scenario, point: SweepPoint):
    """The scenario of one sweep point (scheme, beta scale, plant parameters applied)."""
    sc = scenario.with_scheme(point.scheme) if point.scheme else scenario
    sc = sc.with_channels(beta_scale=float(point.beta_scale))
    if point.params:
        base = scenario.params if isinstance(scenario.params, dict) else {}
        sc = sc.replace(params={**base, **point.params})
    return sc


def csv_line(row, columns) -> str:
    """One CSV record of ``row``'s ``columns`` (``dobadrc._csv``: quoted where needed,
    booleans as true/false, floats exactly), without its line break."""
    return _csv.line([row.get(c, "") for c in columns])[:-1]


@dataclass
class SweepJob:
    """What every run of a sweep shares, and the one function that runs a chunk of its points
    (in this process or on a Dask worker: a job pickles, its plant's compiled callbacks are
    rebuilt where it lands).

    ``engine`` is the effective one (``"reference"`` where the plant is not compiled);
    ``threads`` only sets the fast engine's parallelism (``None``: all cores) and is not part
    of any run's definition.  ``specs``: the rows carry the response specifications
    (``<spec>_<channel>``, :data:`~dobadrc.simulation.SPEC_NAMES`), read off each run's
    recorded samples (about 10 % more time per run on the crane); ``False`` records only the
    tail the ``tracked`` verdict needs.
    """

    scenario: object
    engine: str
    rtol: float
    atol: float
    param_names: tuple
    extra: object = None
    columns_extra: tuple = ()
    threads: int | None = None
    specs: bool = True

    def __post_init__(self):
        taken = set(self.columns(True)) - set(self.param_names)
        taken |= {"run_key"}
        for n in dict.fromkeys((*self.param_names, *self.scenario.plant.param_names)):
            if n in taken or n.startswith("ISE_"):
                raise ValueError(
                    f"plant parameter {n!r} has the name of a result column of the sweep's "
                    f"rows ({', '.join(sorted(taken))}, ISE_<channel>): rename the parameter"
                )

    def columns(self, with_sample: bool) -> list:
        """The CSV columns of this job's rows."""
        cols = list(BASE_COLUMNS) + list(self.param_names)
        if with_sample:
            cols.append("sample")
        names = self.scenario.channel_names
        cols += [f"ISE_{n}" for n in names] + list(RESULT_COLUMNS)
        if self.specs:
            cols += [f"{spec}_{n}" for n in names for spec in SPEC_NAMES]
        return cols + list(self.columns_extra)

    def run(self, points) -> list[dict]:
        """Rows of ``points``, in order (the fast engine integrates them in parallel, one
        kernel call per scheme)."""
        if self.engine == "fast":
            import numba

            threads = self.threads or numba.config.NUMBA_NUM_THREADS
            numba.set_num_threads(max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS)))
            results = _fast_batch(self.scenario, points, self.rtol, self.atol, self.specs)
            _name_plant_error(self.scenario, points, results, self.rtol, self.atol)
        else:
            results = [
                simulate(
                    point_scenario(self.scenario, p),
                    "reference",
                    self.specs,
                    rtol=self.rtol,
                    atol=self.atol,
                )
                for p in points
            ]
        pairs = zip(points, results, strict=True)
        return [_row(p, r, self.param_names, self.extra, self.specs) for p, r in pairs]


class InProcess:
    """The default executor: runs the chunks one after another in this process."""

    def map(self, job: SweepJob, chunks):
        """Yield ``(index, rows)`` of every chunk as it finishes."""
        for i, part in enumerate(chunks):
            yield i, job.run(part)


def default_chunk(engine: str, threads: int | None = None) -> int:
    """Runs per chunk: ``16 x threads`` for the fast engine (the batch kernel's parallel
    width, kept busy), one for the reference engine (each run is slow; nothing is lost)."""
    if engine != "fast":
        return 1
    import numba

    cores = numba.config.NUMBA_NUM_THREADS
    return max(16, 16 * min(threads or cores, cores))


def run_sweep(
    scenario,
    points,
    engine: str = "fast",
    *,
    workers: int | None = None,
    progress: bool = True,
    csv_path: str | None = None,
    chunk: int | None = None,
    rtol: float | None = None,
    atol: float | None = None,
    extra=None,
    columns_extra=(),
    store=None,
    executor=None,
    specs: bool = True,
) -> list[dict]:
    """Run every point; returns one row (dict) per point, in order.

    Parameters
    ----------
    scenario : Scenario
        Base scenario; each point sets its scheme, every channel's ``beta_scale`` and plant
        parameters (:func:`point_scenario`).
    points : list of SweepPoint
    engine : {"fast", "reference"}
    workers : int, optional
        Threads for the fast engine (default: all cores).
    progress : bool
        Progress bar on stderr.
    csv_path : str, optional
        Rows are appended here as they finish (the header first); a temporary name is used
        until the sweep is complete, when the file is rewritten in the order of ``points``.
    chunk : int, optional
        Runs per chunk (:func:`default_chunk`): the unit of parallel work, of shipping to an
        executor and of committing to a store.
    extra : callable, optional
        ``extra(result) -> dict`` of more columns (``columns_extra`` names them).
    store : dobadrc.store.ResultStore, optional
        Runs already in the store are not computed again (their rows come from it); every
        finished chunk is committed to it in one transaction.
    executor : optional
        Where chunks run: :class:`InProcess` (default) or :class:`dobadrc.store.DaskExecutor`;
        anything with ``map(job, chunks)`` yielding ``(index, rows)`` as chunks finish.
    specs : bool
        Rows carry every channel's response specifications (``<spec>_<channel>``,
        :data:`~dobadrc.simulation.SPEC_NAMES`; empty for a run that did not complete),
        which needs every run recorded; ``False`` skips them (about 10 % faster on the
        crane).

    Returns
    -------
    list of dict
        Columns: scheme, beta_scale, the swept parameters, [sample], ``ISE_<channel>`` per
        channel, stable, status, t_end, spectral_abscissa, tracked, [``<spec>_<channel>``
        per channel and spec], then ``columns_extra``.
    """
    if engine not in ENGINES:
        raise ValueError(f"engine must be one of {', '.join(ENGINES)} (got {engine!r})")
    points = list(points)
    check_sweep(len(points))
    if engine == "fast" and scenario.plant.kernels() is None:
        engine = "reference"
    job = SweepJob(
        scenario,
        engine,
        scenario.solver.rtol if rtol is None else float(rtol),
        scenario.solver.atol if atol is None else float(atol),
        tuple(sorted({k for p in points for k in p.params})),
        extra,
        tuple(columns_extra),
        workers,
        bool(specs),
    )
    columns = job.columns(any(p.sample >= 0 for p in points))
    rows: list = [None] * len(points)
    todo = list(range(len(points)))
    if store is not None:
        found = store.begin(job, points)  # index -> stored row, for runs already done
        for i, row in found.items():
            rows[i] = row
        todo = [i for i in todo if i not in found]
        todo = list({store.key_of(i): i for i in todo}.values())  # a run once, however named
    size = chunk or default_chunk(engine, workers)
    parts = [todo[k : k + size] for k in range(0, len(todo), size)]
    tmp = None
    if csv_path:
        check_target(csv_path)  # before any run: never a link, a FIFO, an input or a store
        folder, base = os.path.split(csv_path)
        tmp = os.path.join(folder, temp_prefix("partial") + base)
    skipped = len(points) - len(todo)
    label = f"sweep ({engine}" + (f"; {skipped} runs already stored)" if skipped else ")")
    bar = Progress(len(todo), label, progress)
    with contextlib.closing(bar), open(tmp, "w") if tmp else contextlib.nullcontext() as fh:
        if fh:
            fh.write(_csv.line(columns))
        chunks = [[points[i] for i in part] for part in parts]
        for c, new in (executor or InProcess()).map(job, chunks):
            done = list(zip(parts[c], new, strict=True))
            for i, row in done:
                rows[i] = row
            if store is not None:
                store.add([(store.key_of(i), points[i], row) for i, row in done])
            if fh:
                fh.write("".join(csv_line(r, columns) + "\n" for r in new))
                fh.flush()
            bar.update(len(new))
    if store is not None:
        for i, row in enumerate(rows):  # duplicates of a run computed under another index
            if row is None:
                rows[i] = store.row_of(i, points[i])
        store.finish()
    if tmp:
        with open(tmp, "w") as fh:  # complete: in the order of the points
            fh.write(_csv.line(columns))
            fh.write("".join(csv_line(r, columns) + "\n" for r in rows))
        os.replace(tmp, csv_path)
    return rows


def _name_plant_error(scenario, points, results, rtol, atol) -> None:
    """Raise the plant's own error (:class:`~dobadrc.plants.PlantError`) where the first run
    of a chunk that stopped as a raising compiled plant does (step size underflow with a
    finite state) is replayed in Python and raises; the sweep then ends with that one line,
    every chunk committed before kept.  One replay per chunk at most
    (:func:`~dobadrc.simulation._engines.raise_plant_error`)."""
    from ..simulation._engines import raise_plant_error

    if not (scenario.plant.compiled and scenario.plant.python_code):
        return
    for p, r in zip(points, results, strict=True):
        if raise_plant_error(point_scenario(scenario, p), r, rtol, atol):
            return  # replayed once, and the plant raised nothing: no more replays


def _fast_batch(scenario, points, rtol, atol, record=False):
    """Integrate a list of points in parallel kernel calls (one per scheme); ``record``: keep
    every output sample (for the response specifications), not only the tail."""
    out = [None] * len(points)
    for scheme in dict.fromkeys(p.scheme for p in points):
        idx = [i for i, p in enumerate(points) if p.scheme == scheme]
        setups = [build(point_scenario(scenario, points[i])) for i in idx]
        for i, r in zip(idx, run_batch(setups, record, rtol, atol=atol), strict=True):
            out[i] = r
    return out
