"""``dobadrc compare``: every scheme on the crane and the built-in plants, or on a config's
loop."""

from __future__ import annotations

import sys

from ._common import say_if_compiling

__all__ = ["add_compare"]


def add_compare(sub):
    """Register the ``compare`` command on the sub-parsers ``sub``."""
    p = sub.add_parser(
        "compare",
        help="compare ROESO-ADRC, DOB+ADRC, LESO-ADRC and PID on every plant",
        description="Run every scheme at matched bandwidth on the crane and the built-in "
        "plants, continuous and sampled (tustin 1 ms and 5 ms), with and without input "
        "limits, plus a beta-scale sweep; writes DIR/compare.csv, DIR/report.md, "
        "DIR/summary.json and figures (about a minute on 2 cores).",
    )
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument(
        "--config",
        metavar="FILE",
        help="TOML file: a loop as dobadrc run reads it (the study runs on your plant), "
        "and/or a [compare] table: plants, schemes, sample_times, discretization, "
        "limit_fraction, beta_scales, engine (all optional)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=_run_compare)


def _run_compare(args):
    from ..experiments.compare import CompareSettings, run_compare, settings_from_config

    settings = settings_from_config(args.config) if args.config else CompareSettings()

    def log(msg):
        if not args.quiet:
            print(msg, file=sys.stderr, flush=True)

    if not args.quiet:
        say_if_compiling(settings.engine)
    result = run_compare(args.out, settings, log)
    print(
        f"compare: {len(result.rows)} rows in {args.out}/compare.csv; report {args.out}/report.md"
    )
    return 0
