"""``dobadrc reproduce``: the paper's experiment end to end (crane scenario options)."""

from __future__ import annotations

import sys

from .._vocabulary import DISCRETIZATIONS, PAPER_SCHEMES
from ._common import UsageError, old_crane_file, pair
from ._export_c import add_pil_options, pil_real

__all__ = ["add_reproduce", "add_sampling_options", "scenario_from_args"]


def scenario_from_args(args):
    """The crane scenario from ``--config`` (a crane config of the one format, or an old
    crane scenario file) and the command-line overrides."""
    from ..config._parser import is_generic_config
    from ..experiments.crane import CraneScenario
    from ..experiments.crane._from_config import crane_scenario_from_config

    if not args.config:
        sc = CraneScenario()
    elif is_generic_config(args.config):  # the one format (dobadrc config show crane)
        from .._toml import read_toml

        sc = crane_scenario_from_config(read_toml(args.config))[0]
    else:
        sc = old_crane_file(args.config)
    changes = {}
    if getattr(args, "disturbance", None):
        changes["disturbance"] = args.disturbance
    if getattr(args, "eps_on", None):
        changes["eps_on"] = args.eps_on
    if getattr(args, "sample_time", None) is not None:
        changes["sample_time"] = args.sample_time
    if getattr(args, "discretization", None):
        changes["discretization"] = args.discretization
    for name in ("voltage_limit", "rate_limit"):
        if getattr(args, name, None) is not None:
            changes[name] = tuple(getattr(args, name))
    if getattr(args, "delay", False):
        changes["delay"] = True
    if getattr(args, "observer_input", None):
        changes["observer_input"] = args.observer_input
    return sc.replace(**changes) if changes else sc


def add_sampling_options(p):
    """Add the sampled-data controller options (shared by reproduce and sweep)."""
    g = p.add_argument_group("sampled-data controllers")
    g.add_argument(
        "--sample-time",
        type=float,
        metavar="TS",
        help="run the controllers sampled at TS seconds (zero-order hold)",
    )
    g.add_argument(
        "--discretization",
        choices=DISCRETIZATIONS,
        help="how the controllers are discretised (default: tustin)",
    )
    g.add_argument(
        "--voltage-limit",
        type=pair,
        metavar="E1MAX,E2MAX",
        help="magnitude limits on the motor voltages [V]",
    )
    g.add_argument(
        "--rate-limit",
        type=pair,
        metavar="R1,R2",
        help="slew-rate limits on the motor voltages [V/s]",
    )
    g.add_argument("--delay", action="store_true", help="one sample of computational delay")
    g.add_argument(
        "--observer-input",
        choices=("applied", "command"),
        help="what the observers read (default: the applied input)",
    )


def add_reproduce(sub):
    """Register the ``reproduce`` command on the sub-parsers ``sub``."""
    p = sub.add_parser("reproduce", help="the paper's experiment: Fig. 2, 4, 5, ISE table")
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--config", help="scenario TOML file (defaults: SPEC section 2)")
    p.add_argument(
        "--disturbance",
        choices=("force", "voltage", "none"),
        help="where the SPEC disturbances enter: force (default: F and tau, SPEC), voltage "
        "(the first release's E2 and E1), none",
    )
    p.add_argument("--eps-on", choices=("observer", "controller"))
    p.add_argument("--no-sweep", action="store_true", help="skip the beta robustness sweep")
    p.add_argument("--sweep-points", type=int, default=21, help="beta scales in [0.5, 1.5]")
    p.add_argument("--engine", choices=("fast", "reference"), default="fast")
    add_sampling_options(p)
    add_pil_options(p)
    p.set_defaults(func=_run_reproduce)


def _run_reproduce(args):
    from ..experiments.crane._reproduce import reproduce

    if args.sweep_points < 1:
        raise UsageError("--sweep-points must be >= 1")
    sc = scenario_from_args(args)
    pil_real(args)
    if args.controller_c and sc.sample_time is None:
        raise UsageError("--controller-c needs sampled-data controllers: give --sample-time")
    summary = reproduce(
        args.out,
        sc,
        sweep=not args.no_sweep,
        sweep_points=args.sweep_points,
        engine=args.engine,
        log=lambda m: print(m, file=sys.stderr),
        controller_c=args.controller_c,
        c_real=pil_real(args),
    )
    nom = summary["nominal"]
    print(f"{'scheme':<12s}{'ISE_y1':>14s}{'ISE_y2':>14s}  stable  reached target")
    for s in PAPER_SCHEMES:
        r = nom[s]
        note = "" if r["status"] == "completed" else f"  ({r['status']} at t = {r['t_end']:.3g} s)"
        print(
            f"{s:<12s}{r['ISE_y1']:14.6g}{r['ISE_y2']:14.6g}  {str(r['stable']):6s}  "
            f"{r['reached_target']}{note}"
        )
    for s, r in summary.get("processor_in_the_loop", {}).items():
        print(f"processor-in-the-loop {s}: ISE with the compiled C equals the Python "
              f"controllers' to {r['max_relative_ISE_difference']:.1e} relative "
              f"({r['real']}; reference engine)")  # fmt: skip
    conv = summary["convergence"]["max_relative_ISE_change"]
    conv = "not assessed (a run did not complete)" if conv is None or conv != conv else (
        f"converged to {conv:.1e} relative"
    )  # fmt: skip
    print(
        f"ISE {conv}; "
        f"{len(summary['sweep'])} sweep runs, "
        f"{sum(r['stable'] for r in summary['sweep'])} stable; "
        f"wrote {args.out}/ in {summary['elapsed_s']:.1f} s"
    )
    return 0
