"""``dobadrc robust``: loop margins and the controller-beta stability interval of one design
on its nominal chain ``e^(n) = beta u + xi``, continuous or sampled."""

from __future__ import annotations

import json

from .._json import json_safe
from .._vocabulary import DEFAULT_DISCRETIZATION, DISCRETIZATIONS
from ._common import UsageError, refuse_given
from ._design import add_controller_flags, controller_from_args
from ._robust_plant import add_plant_flags, run_plant
from ._robust_plant import fmt as _fmt

__all__ = ["add_robust"]


def add_robust(sub):
    """Register the ``robust`` command on the sub-parsers ``sub``."""
    p = sub.add_parser(
        "robust",
        help="loop margins and the beta-scale stability interval on the nominal chain",
        description="Margins of the loop gain P(s) C(s) (u = -C(s) e, plant beta / s^n): "
        "lower and upper gain margins (these loops are conditionally stable), the smallest "
        "phase margin over all gain crossovers, the delay margin and the disk margin; and the "
        "exact interval of beta scales s (controller designed with s * beta) for which the "
        "loop stays stable. With --sample-time: the sampled-data loop (ZOH plant).",
    )
    add_controller_flags(p, required=False)
    p.set_defaults(beta=1.0, order=None, scheme=None)
    p.add_argument("--beta-interval", action="store_true", help="the beta-scale interval")
    p.add_argument("--margins", action="store_true", help="the loop margins")
    p.add_argument("--sample-time", type=float, metavar="TS", help="sampled loop, Ts [s]")
    p.add_argument("--discretization", choices=DISCRETIZATIONS, default=DEFAULT_DISCRETIZATION,
                   help="with --sample-time (default: tustin)")  # fmt: skip
    p.add_argument("--delay", action="store_true", help="with --sample-time: one sample delay")
    p.add_argument(
        "--noise",
        action="store_true",
        help="noise to input C S: its high-"
        "frequency gain and (sampled) H2 norm; with --noise-sigma the RMS input",
    )
    p.add_argument(
        "--noise-sigma",
        type=float,
        metavar="S",
        help="sensor noise standard deviation per sample [units of e] (needs --sample-time)",
    )
    p.add_argument("--png", metavar="F", help="the figure: with --noise, Bode magnitudes of "
                   "C S and T for ROESO-ADRC and DOB+ADRC at this tuning; with --config F / "
                   "--crane and --margins, each channel's loop (Bode with the margins marked, "
                   "Nyquist); with --region, the robust set")  # fmt: skip
    add_plant_flags(p)
    p.add_argument("--json", action="store_true", help="print a JSON object")
    p.set_defaults(func=_run_robust)


def _run_robust(args):
    from ..analysis._intervals import beta_interval
    from ..analysis._margins import loop_gain, loop_margins
    from ..design import discretize_controller

    if args.config or args.crane:
        return run_plant(args)
    if args.param_interval:
        raise UsageError("--param-interval acts on a plant: give --config F or --crane")
    refuse_given(args, ("spread", "samples", "seed", "params", "region"),
                 "on a plant's uncertainty box only: give --config F or --crane")  # fmt: skip
    if args.sample_time is None:
        refuse_given(args, ("discretization",), "on --sample-time TS only; give it or "
                     "drop it")  # fmt: skip
    if args.scheme is None or args.order is None:
        raise UsageError("robust needs --scheme and --order (and a tuning)")
    if args.order < 1:
        raise UsageError("--order must be >= 1")
    if args.sample_time is None and args.delay:
        raise UsageError("--delay acts on --sample-time TS only; give it or drop it")
    if args.sample_time is not None and not args.sample_time > 0:
        raise UsageError("--sample-time must be > 0")
    c = controller_from_args(args)
    disc = None
    if args.sample_time is not None:
        disc = discretize_controller(c, args.sample_time, args.discretization)
    if args.noise_sigma is not None and args.sample_time is None:
        raise UsageError("--noise-sigma is per sample: give --sample-time TS")
    if args.noise_sigma is not None and not args.noise_sigma >= 0:
        raise UsageError("--noise-sigma must be >= 0")
    noise = args.noise or args.noise_sigma is not None
    both = not (args.margins or args.beta_interval or noise)
    out = {"scheme": args.scheme, "order": args.order, "beta": args.beta,
           "sample_time": args.sample_time}  # fmt: skip
    if disc is not None:
        out.update(discretization=args.discretization, delay=args.delay)
    try:
        if args.beta_interval or both:
            out.update(beta_interval(c, disc, args.delay))
        if args.margins or both:
            out.update(loop_margins(loop_gain(c, disc, args.delay)).to_dict())
        if noise:
            from ..analysis._noise import noise_transfers

            nt = noise_transfers(c, disc, args.delay)
            out["noise_to_input_hf_gain"] = nt.high_frequency_gain()
            out["noise_to_input_h2"] = nt.h2_input()
            if args.noise_sigma is not None:
                out["noise_sigma"] = args.noise_sigma
                out["rms_input"] = args.noise_sigma * out["noise_to_input_h2"]
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    if args.png:
        _figure(args, c)
    if args.json:
        print(json.dumps(json_safe(out), indent=2))
        return 0
    _print(out)
    return 0


def _figure(args, c):
    from ..analysis._noise import noise_figure
    from ._common import save_figure

    fig = noise_figure(c.n, c.beta, c.tuning, Ts=args.sample_time)
    save_figure(fig, args.png)


def _print(d):
    loop = f"sampled, Ts = {d['sample_time']:g} s" if d["sample_time"] else "continuous"
    print(f"{d['scheme']}, n = {d['order']}, {loop}")
    if "beta_scale_min" in d:
        lo = _fmt(d["beta_scale_min"]) if d["beta_scale_min"] is not None else "0 (unbounded)"
        hi = _fmt(d["beta_scale_max"]) if d["beta_scale_max"] is not None else "inf (unbounded)"
        print(f"  stable for beta scales in ({lo}, {hi})")
    if "phase_margin_deg" in d:
        print(f"  gain margins: lower {_fmt(d['gain_margin_lower'])}, upper "
              f"{_fmt(d['gain_margin_upper'])} (factors on L)")  # fmt: skip
        print(f"  phase margin {_fmt(d['phase_margin_deg'], ' deg')} at "
              f"{_fmt(d['crossover_rad_s'], ' rad/s')}; delay margin "
              f"{_fmt(d['delay_margin_s'], ' s')}")  # fmt: skip
        g0, g1 = d["disk_gain_range"]
        print(f"  disk margin {d['disk_margin']:.4g}: gains {g0:.4g}..{g1:.4g}, phase "
              f"+-{d['disk_phase_deg']:.3g} deg")  # fmt: skip
    if "noise_to_input_hf_gain" in d:
        print(f"  noise to input |C S|: {d['noise_to_input_hf_gain']:.6g} at high frequency, "
              f"H2 {d['noise_to_input_h2']:.6g}" + (f"; RMS input {d['rms_input']:.6g} for "
              f"sigma {d['noise_sigma']:g}" if "rms_input" in d else ""))  # fmt: skip
