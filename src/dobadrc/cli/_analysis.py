"""``dobadrc bode`` and ``dobadrc discrete``: frequency responses and sampled-data limits on
the nominal chain."""

from __future__ import annotations

from .._json import json_safe
from .._vocabulary import DEFAULT_DISCRETIZATION, DISCRETIZATIONS, SCHEMES
from ._common import (
    UsageError,
    add_paper_tuning,
    csv_text,
    float_list,
    refuse_given,
    save_figure,
    write_text,
)

__all__ = ["add_bode", "add_discrete"]


def add_bode(sub):
    """Register the ``bode`` command on the sub-parsers ``sub``."""
    p = sub.add_parser("bode", help="Bode magnitudes of the sensitivity functions (Fig. 2)")
    p.add_argument("--order", type=int, required=True, help="plant order n >= 1")
    add_paper_tuning(p, required=True)
    p.add_argument("--omega", type=float_list, help="comma-separated frequencies [rad/s]")
    p.add_argument("--wmin", type=float, default=1e-2, help="lowest frequency [rad/s]")
    p.add_argument("--wmax", type=float, default=1e3, help="highest frequency [rad/s]")
    p.add_argument("--points", type=int, default=200, help="number of log-spaced frequencies")
    p.add_argument("--csv", help="write the magnitudes (dB) to this CSV file")
    p.add_argument("--png", help="write a Bode magnitude figure to this PNG file")
    p.add_argument(
        "--sample-time",
        type=float,
        metavar="TS",
        help="add the sampled-data responses (controller at TS s, ZOH chain)",
    )
    p.add_argument(
        "--discretization",
        choices=DISCRETIZATIONS,
        default=DEFAULT_DISCRETIZATION,
        help="how the controllers of --sample-time are discretised",
    )
    p.add_argument(
        "--scheme",
        choices=("leso_adrc",),
        help="add a baseline's e/xi column (leso_adrc: e_xi_leso_dB, tuned by --wc/--wo or, "
        "without them, by --wn/--zeta/--eps at matched bandwidth)",
    )
    p.add_argument("--wc", type=float, help="baseline controller bandwidth [rad/s]")
    p.add_argument("--wo", type=float, help="baseline observer bandwidth [rad/s]")
    p.set_defaults(func=_run_bode)


def add_discrete(sub):
    """Register the ``discrete`` command on the sub-parsers ``sub``."""
    p = sub.add_parser(
        "discrete",
        help="largest sample time for which the sampled loop on the nominal chain is stable",
        description="Scan the sample time Ts of the chosen scheme and discretisation on the "
        "nominal chain e^(n) = beta u + xi (ZOH plant) and print the largest Ts below which "
        "the sampled loop is always stable.",
    )
    p.add_argument("--order", type=int, required=True, help="plant order n >= 1")
    add_paper_tuning(p, required=True)
    p.add_argument(
        "--scheme",
        choices=SCHEMES,
        required=True,
        help="controller (every one at matched bandwidth from wn, zeta, eps)",
    )
    p.add_argument(
        "--discretization",
        choices=DISCRETIZATIONS,
        required=True,
        help="how the controller is discretised",
    )
    p.add_argument("--beta", type=float, default=1.0, help="input gain of the chain")
    p.add_argument(
        "--max-stable-ts",
        action="store_true",
        help="the command's action, done whether or not the flag is given (kept for scripts)",
    )
    p.add_argument("--json", action="store_true", help="print a JSON object")
    p.set_defaults(func=_run_discrete)


def _run_discrete(args):
    import json
    import math

    from ..analysis import max_stable_sample_time
    from ..design import design_from_paper

    c = design_from_paper(
        args.scheme,
        args.order,
        args.beta,
        wn=args.wn,
        zeta=args.zeta,
        eps=args.eps,
        eps_on=args.eps_on,
    )
    r = max_stable_sample_time(c, args.discretization)
    ts = r["max_stable_sample_time"]
    stops = ts is None
    if stops:
        ts = math.nan
    if args.json:
        print(
            json.dumps(
                json_safe(
                    {
                        **r,
                        "max_stable_sample_time": ts if math.isfinite(ts) else None,
                        "stable_over_whole_scan": not stops and not math.isfinite(ts),
                        "order": args.order,
                        "wn": args.wn,
                        "zeta": args.zeta,
                        "eps": args.eps,
                        "eps_on": args.eps_on,
                    }
                ),
                indent=2,
            )
        )
        return 0
    if r["undecided_scanned"]:
        lo, hi = r["undecided_range"]
        print(
            f"note: for Ts in [{lo:.3g}, {hi:.3g}] s ({r['undecided_scanned']} scanned values) the "
            "loop is marginal within double precision (|z| - 1 below rounding); it is not "
            "called unstable there"
        )
    if stops:
        print(
            f"{args.scheme}, {args.discretization}: stable for every scanned Ts up to "
            f"{r['stable_up_to']:.6g} s; from Ts = {r['evaluation_stops_at']:.6g} s the loop "
            f"cannot be evaluated ({r['evaluation_error']}), so no stability limit is claimed"
        )
    elif math.isfinite(ts):
        print(
            f"{args.scheme}, {args.discretization}: the sampled loop on the nominal chain is "
            f"stable for every Ts < {ts:.9g} s (spectral radius 1 - "
            f"{1.0 - r['spectral_radius_below']:.3g} at the limit, 1 + "
            f"{r['spectral_radius_above'] - 1.0:.3g} just above)"
        )
    else:
        print(
            f"{args.scheme}, {args.discretization}: stable for every scanned Ts in "
            f"[{r['scan'][0]:.3g}, {r['scan'][1]:.3g}] s"
        )
    return 0


def _bode_baseline(args):
    """The LESO-ADRC of ``--scheme leso_adrc`` (``None`` without ``--scheme``)."""
    from ..design import design_from_bandwidths, design_from_paper

    if args.scheme is None:
        if args.wc is not None or args.wo is not None:
            raise UsageError("--wc/--wo tune the baseline of --scheme leso_adrc; give --scheme")
        return None
    if (args.wc is None) != (args.wo is None):
        raise UsageError("--wc and --wo go together")
    if args.wc is not None:
        return design_from_bandwidths(args.scheme, args.order, 1.0, wc=args.wc, wo=args.wo)
    return design_from_paper(
        args.scheme, args.order, 1.0, wn=args.wn, zeta=args.zeta, eps=args.eps, eps_on=args.eps_on
    )


BODE_COLUMNS = (
    "omega_rad_s",
    "L_dB",
    "one_minus_L_dB",
    "L_one_minus_L_dB",
    "one_minus_L_squared_dB",
    "e_xi_roeso_dB",
    "e_xi_dobadrc_dB",
)


def _run_bode(args):
    import numpy as np

    if args.sample_time is None:
        refuse_given(args, ("discretization",), "on --sample-time TS only; give it or "
                     "drop it")  # fmt: skip
    from ..analysis import disturbance_sensitivities, frequency_grid
    from ..design import tuning_from_paper

    tuning = tuning_from_paper(args.order, args.wn, args.zeta, eps=args.eps, eps_on=args.eps_on)
    if args.omega is not None:
        omega = np.asarray(args.omega, dtype=float)
        if np.any(~np.isfinite(omega)) or np.any(omega <= 0):
            raise ValueError("--omega values must be finite and > 0")
    else:
        omega = frequency_grid(args.wmin, args.wmax, args.points)
    fr = disturbance_sensitivities(
        args.order,
        tuning,
        omega,
        title=f"n={args.order}, wn={args.wn:g}, zeta={args.zeta:g}, eps={args.eps:g} "
        f"on {args.eps_on}",
    )
    baseline = _bode_baseline(args)
    if baseline is not None:
        from ..analysis._frequency import evaluate_checked

        fr.responses.update(evaluate_checked({"e_xi_leso": baseline.e_xi()}, omega))
    table = np.column_stack([omega] + [fr.magnitude_db(name) for name in fr.names])
    columns = BODE_COLUMNS + (("e_xi_leso_dB",) if baseline is not None else ())
    if args.sample_time is not None:
        import math
        import sys

        above = int(np.sum(omega * args.sample_time >= math.pi))
        if above:
            print(
                f"note: {above} of {omega.size} frequencies lie at or above the Nyquist "
                f"frequency pi/Ts = {math.pi / args.sample_time:.4g} rad/s; the sampled "
                "columns are empty there",
                file=sys.stderr,
            )
        from ..analysis._sampled import sampled_e_xi

        extra = []
        runs = [("roeso_adrc", tuning, "roeso"), ("dob_adrc", tuning, "dobadrc")]
        if baseline is not None:
            runs.append(("leso_adrc", baseline.tuning, "leso"))
        for scheme, tun, label in runs:
            h = sampled_e_xi(
                scheme,
                args.order,
                tun,
                Ts=args.sample_time,
                method=args.discretization,
                omega=omega,
            )
            name = f"e_xi_{label}_sampled"
            fr.responses[name] = h
            extra.append(fr.magnitude_db(name))
            columns = columns + (f"{name}_dB",)
        table = np.column_stack([table] + extra)
    if args.csv:
        write_text(args.csv, csv_text(columns, table))
    if args.png:
        fig = fr.plot()
        save_figure(fig, args.png)
    if not args.csv and not args.png:
        head = ["omega[rad/s]", "L", "1-L", "L(1-L)", "(1-L)^2", "e/xi ROESO", "e/xi DOB"]
        head += [c.removesuffix("_dB") for c in columns[len(head) :]]
        print("magnitudes in dB; " + fr.title)
        widths = [max(13, len(h) + 2) for h in head]
        print("".join(f"{h:>{w}s}" for h, w in zip(head, widths, strict=True)))
        for row in table:
            print("".join(f"{v:{w}.5g}" for v, w in zip(row, widths, strict=True)))
    return 0
