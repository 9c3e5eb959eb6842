"""``dobadrc results PATH``: export and summarise a result store (``sweep --store PATH``)."""

from __future__ import annotations

import json

from .._json import json_safe
from ._common import UsageError

__all__ = ["add_results"]


def add_results(sub):
    """Register the ``results`` command on the sub-parsers ``sub``."""
    p = sub.add_parser("results", help="export and summarise a result store")
    p.add_argument("path", metavar="PATH", help="the store (dobadrc sweep --store PATH)")
    p.add_argument("--csv", metavar="F", help="write the runs as CSV (sweep.csv's columns)")
    p.add_argument("--parquet", metavar="F", help="write the runs as Parquet (needs pyarrow)")
    p.add_argument("--summary", action="store_true", help="print stable fractions and ISE "
                   "quantiles per scheme (default when nothing is exported)")  # fmt: skip
    p.add_argument("--json", action="store_true", help="the summary as JSON")
    p.set_defaults(func=_run_results)


def _run_results(args):
    from ..store import _tables as tables

    summary = tables.summary(args.path)  # checks the store first (one line if it is not one)
    if args.csv:
        n = tables.write_csv(args.path, args.csv)
        print(f"wrote {n} runs to {args.csv}")
    if args.parquet:
        try:
            import pyarrow  # noqa: F401
        except ImportError:
            raise UsageError("--parquet needs pyarrow: pip install pyarrow") from None
        from .._files import atomic_write

        df = tables.load(args.path)
        atomic_write(args.parquet, lambda tmp: df.to_parquet(tmp, index=False))
        print(f"wrote {len(df)} runs to {args.parquet}")
    if args.json:
        print(json.dumps(json_safe(summary), indent=2))
    elif args.summary or not (args.csv or args.parquet):
        _print(summary)
    return 0


def _print(s):
    print(f"{s['store']}: {s['runs']} runs in {len(s['sweeps'])} sweep(s)")
    for w in s["sweeps"]:
        missing = w["planned_runs"] - w["computed_runs"]
        if not w["finished"]:
            state = "incomplete"
        elif missing:  # a deleted row, or runs an earlier sweep of an --append store holds
            state = f"finished; {missing} of its runs not stored under it"
        else:
            state = "complete"
        print(f"  sweep {w['id']}: {w['computed_runs']}/{w['planned_runs']} runs ({state}, "
              f"{w['sessions']} session(s), dobadrc {w['version']})")  # fmt: skip
    for scheme, e in s["per_scheme"].items():
        line = f"{scheme or '(scenario)'}: {e['runs']} runs: {e['tracked']} tracked, " \
               f"{e['stable']} linearly stable at the final state " \
               f"({100 * e['stable_fraction']:.1f} %)"  # fmt: skip
        for k, q in e.items():
            if k.startswith("ISE_"):
                line += f"; {k} median {q['median']:.4g} [p05 {q['p05']:.4g}, p95 {q['p95']:.4g}]"
        print(line)
