"""``dobadrc export-c``: a discrete controller as dependency-free C99 (``NAME.h``, ``NAME.c``)."""

from __future__ import annotations

import math
import os

from .._vocabulary import DISCRETIZATIONS
from ._common import UsageError, float_list
from ._design import add_controller_flags, controller_from_args

__all__ = ["add_export_c", "add_pil_options"]


def add_export_c(sub):
    """Register the ``export-c`` command on the sub-parsers ``sub``."""
    p = sub.add_parser(
        "export-c",
        help="write a discrete controller as C99 (NAME.h, NAME.c)",
        description="Discretise one controller and write it as C99 without dynamic memory or "
        "library calls: NAME_init, NAME_step (read e_k, return u_k), NAME_step_applied (the "
        "actuator's previous input was measured), NAME_step_bounded (extra limits for one "
        "sample), NAME_set_operating_point (bumpless start). The double code computes exactly "
        "what DiscreteController.step computes. Give the controller by its flags, or take a "
        "channel of a loop with --config F --channel NAME.",
    )
    add_controller_flags(p, required=False)
    p.add_argument("--sample-time", type=float, help="sample time Ts [s] (> 0)")
    p.add_argument("--discretization", choices=DISCRETIZATIONS,
                   help="how the controller is discretised (default: tustin; with --config "
                   "the channel's)")  # fmt: skip
    p.add_argument("--limit", type=_limit, metavar="LO,HI",
                   help="limits on the applied input u: L for [-L, L], or LO,HI (write "
                   "--limit=-5,5 when LO is negative)")  # fmt: skip
    p.add_argument("--rate", type=float, help="slew-rate limit on u [units/s]")
    p.add_argument("--delay", action="store_true", help="one sample of computational delay")
    p.add_argument("--observer-input", choices=("applied", "command"), default=None,
                   help="what the observers read (default: applied)")  # fmt: skip
    p.add_argument("--float", action="store_true", help="float arithmetic instead of double")
    p.add_argument("--name", default="dobadrc_ctrl", help="prefix of the C names and files")
    p.add_argument("--config", help="a loop's config file (with --channel)")
    p.add_argument("--channel", help="the channel of --config to export (its name)")
    p.add_argument("--check", action="store_true",
                   help="also compile the files with the system C compiler (-Werror)")  # fmt: skip
    p.add_argument("--out", required=True, help="output folder (created if needed)")
    p.set_defaults(func=_run_export)


def add_pil_options(p):
    """``--controller-c DIR`` and ``--c-float`` (processor-in-the-loop; reproduce and run)."""
    g = p.add_argument_group("processor-in-the-loop")
    g.add_argument("--controller-c", metavar="DIR",
                   help="export every sampled controller as C into DIR, compile it (system C "
                   "compiler) and run the loop with the compiled code next to the Python "
                   "controllers (reference engine); needs a sample time")  # fmt: skip
    g.add_argument("--c-float", action="store_true", help="with --controller-c: float C code")


def pil_real(args) -> str:
    """The C type of ``--c-float`` (``"float"``/``"double"``); refused without
    ``--controller-c``, on which alone it acts."""
    if args.c_float and not args.controller_c:
        raise UsageError("--c-float acts on --controller-c DIR only; give it or drop it")
    return "float" if args.c_float else "double"


def _limit(text):
    """``L`` (for ``[-L, L]``) or ``LO,HI``."""
    import argparse

    vals = float_list(text)
    if len(vals) == 1:
        vals = [-abs(vals[0]), abs(vals[0])]
    if len(vals) != 2 or not vals[0] < vals[1]:
        raise argparse.ArgumentTypeError(f"expected L or LO,HI with LO < HI (got {text!r})")
    return vals


def _from_flags(args):
    if args.scheme is None or args.order is None or args.beta is None:
        raise UsageError(
            "give --scheme, --order and --beta with a tuning, or --config and --channel"
        )
    controller = controller_from_args(args)
    opts = {"discretization": args.discretization or "tustin", "delay": args.delay,
            "observer_input": args.observer_input or "applied"}  # fmt: skip
    return controller, args.sample_time, opts, "", ((-math.inf, math.inf), None)


def _from_config(args):
    from ..config._parser import is_generic_config, load_config

    if not args.channel:
        raise UsageError("--config needs --channel NAME")
    if any(getattr(args, k) is not None for k in ("order", "beta", "wn", "wc", "kp")):
        raise UsageError("--config takes the design from the file: drop the tuning flags")
    if is_generic_config(args.config):
        sc = load_config(args.config)
    else:
        from ._common import old_crane_file

        sc = old_crane_file(args.config).to_scenario(args.scheme or "dob_adrc")
    names = [ch.name for ch in sc.channels]
    if args.channel not in names:
        raise UsageError(f"--channel: no channel {args.channel!r} (channels: {', '.join(names)})")
    ch = sc.channels[names.index(args.channel)]
    opts = {"discretization": args.discretization or ch.discretization,
            "delay": args.delay or ch.delay,
            "observer_input": args.observer_input or ch.observer_input}  # fmt: skip
    note = ""
    limits = ch.limits, ch.rate_limit
    if ch.feedforward is not False and (ch.limit is not None or ch.rate_limit is not None):
        # the loop limits the total ff + u: not a limit of u alone
        note = ("the loop's limits act on the total input (feedforward included): they are "
                "not built in; apply them with NAME_step_bounded(e, lo - ff, hi - ff)")  # fmt: skip
        limits = (-math.inf, math.inf), None
    ts = args.sample_time if args.sample_time is not None else ch.sample_time
    return ch.design(), ts, opts, note, limits


def _run_export(args):
    from ..codegen import check_c_name, compile_c, export_c, float_error_bound
    from ..design import DiscreteController, discretize_controller

    try:
        check_c_name(args.name)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    controller, ts, opts, note, limits = (_from_config if args.config else _from_flags)(args)
    if ts is None:
        raise UsageError("--sample-time is required (the channel has none)")
    if not (math.isfinite(ts) and ts > 0):
        raise UsageError(f"--sample-time must be a finite number > 0 (got {ts!r})")
    lo, hi = args.limit or limits[0]
    rate = args.rate if args.rate is not None else limits[1]
    if rate is not None and not rate > 0:
        raise UsageError(f"--rate must be > 0 (got {rate!r})")
    system = discretize_controller(controller, ts, opts["discretization"])
    dc = DiscreteController(system, lo, hi, math.inf if rate is None else rate, opts["delay"],
                            opts["observer_input"])  # fmt: skip
    real = "float" if args.float else "double"
    comment = (
        f"{controller!r}\n"
        f"sample time Ts = {ts!r} s, discretisation {opts['discretization']}, "
        f"{dc.system.nstates} states, {real} arithmetic\n"
        + (f"{note}\n" if note else "")
        + "generated by: dobadrc "
        + " ".join(_argv_echo(args))
    )
    h, c = export_c(dc, args.out, args.name, comment=comment, real=real)
    msg = f"wrote {h} and {c} ({dc.system.nstates} states, {real})"
    if real == "float":
        msg += f"; expected float error <= {float_error_bound(dc):.3g} x max|e|"
    if args.check:
        lib = compile_c(c, build_dir=os.path.join(args.out, ".build"))
        msg += f"; compiles cleanly ({os.path.basename(lib)})"
    print(msg)
    return 0


def _argv_echo(args):
    out = ["export-c"]
    keys = ("scheme", "order", "beta", "wn", "zeta", "eps", "wc", "wo", "kp", "ki", "kd",
            "tf", "sample_time", "discretization", "limit", "rate", "config", "channel",
            "name")  # fmt: skip
    for k in keys:
        v = getattr(args, k, None)
        if v is not None:
            text = ",".join(map(str, v)) if isinstance(v, (list, tuple)) else v
            out.append(f"--{k.replace('_', '-')}={text}")
    out += [f"--{k}" for k in ("delay", "float") if getattr(args, k)]
    return out
