"""``dobadrc robust --config F`` / ``--crane``: stability of a configured loop linearised at
its operating point: beta-scale and parameter-scale intervals, and the stable fraction over
an uncertainty box (Sobol sample) with its worst combination and a plot over two
parameters."""

from __future__ import annotations

import json

from .._json import json_safe
from ._common import UsageError, param_names, refuse_given, scenario_from_file

__all__ = ["add_plant_flags", "fmt", "run_plant"]


def fmt(v, unit=""):
    """A number for the text output (``none`` for ``None``)."""
    return "none" if v is None else f"{v:.6g}{unit}"


def add_plant_flags(p) -> None:
    """The plant options of ``robust``."""
    p.add_argument(
        "--config",
        metavar="F",
        help="a plant instead of the nominal chain: a "
        "generic config ([plant]) or a crane scenario file, linearised at its "
        "operating point (the beta interval and --param-interval)",
    )
    p.add_argument(
        "--crane",
        action="store_true",
        help="the default crane scenario (as --config with no file); --scheme picks the scheme",
    )
    p.add_argument("--param-interval", action="append", default=[], metavar="NAME",
                   help="with --config/--crane: the stable scale interval of this plant "
                   "parameter (repeatable)")  # fmt: skip
    g = p.add_argument_group("robust stability over an uncertainty box (with --config/--crane)")
    g.add_argument(
        "--spread",
        type=float,
        metavar="P",
        help="each parameter x (1 + P U(-1, 1)) "
        "(gives the robust set: stable fraction, worst combination)",
    )
    g.add_argument("--samples", type=int, default=1024, help="Sobol points (default 1024)")
    g.add_argument("--seed", type=int, default=0, help="Sobol scramble seed (default 0)")
    g.add_argument(
        "--params",
        help="comma-separated parameters to vary (default: the "
        "crane's physical ones, or every nonzero one)",
    )
    g.add_argument("--region", metavar="X,Y", help="plot the samples over these two "
                   "parameters into --png F")  # fmt: skip


def run_plant(args):
    """``robust --config F`` / ``--crane``: intervals and the robust set of a plant."""
    from ..loop import build
    from ..loop._stability import operating_point_summary
    from ..studies._robust import beta_scale_interval, param_scale_interval

    if args.config and args.crane:
        raise UsageError("give --config F or --crane, not both")
    refuse_given(args, ("order", "beta", "wn", "zeta", "eps", "eps_on", "wc", "wo", "kp", "ki",
                        "kd", "tf", "sample_time", "discretization", "delay", "noise",
                        "noise_sigma"),
                 "on the nominal chain only; with --config F / --crane the plant's channels set "
                 "the controller and its sampling")  # fmt: skip
    if args.spread is None:
        refuse_given(args, ("samples", "seed", "params", "region"),
                     "on the robust set only: give --spread P")  # fmt: skip
    if args.png and not (args.margins or args.region):
        raise UsageError(
            "--png F with --config F / --crane draws the loops (give --margins) "
            "or the robust set's region (give --spread P --region X,Y)"
        )
    if args.png and args.margins and args.region:
        raise UsageError("--png F holds one figure: give --margins or --region, not both")
    if args.config:
        sc, kind = scenario_from_file(args.config)
    else:
        from ..experiments.crane import CraneScenario

        sc, kind = CraneScenario().to_scenario(), "crane"
    if args.scheme:
        try:
            sc = sc.with_scheme(args.scheme)
        except ValueError as exc:
            raise UsageError(f"--scheme {args.scheme}: {exc}") from None
    for name in args.param_interval:
        sc.plant.param_index(name)  # a ValueError names the known parameters
    out = {"plant": sc.plant.name, "scheme": args.scheme, "channels": list(sc.channel_names),
           "method": "linearised at the operating point"}  # fmt: skip
    if args.spread is not None:
        out.update(_robust_set(args, sc, kind))
    out["operating_point"] = operating_point_summary(build(sc))
    try:
        out.update(beta_scale_interval(sc))
        out["param_intervals"] = {n: param_scale_interval(sc, n) for n in args.param_interval}
        out["channel_intervals"] = {n: beta_scale_interval(sc, n) for n in sc.channel_names}
        if args.margins:
            from ..analysis import loop_margins
            from ..analysis._plant_loops import plant_loop_gain

            loops = {n: plant_loop_gain(sc, n) for n in sc.channel_names}
            margins = {n: loop_margins(L) for n, L in loops.items()}
            out["channel_margins"] = {n: m.to_dict() for n, m in margins.items()}
            if args.png:
                from ..analysis._loop_figure import loop_figure
                from ._common import save_figure

                pairs = {n: (loops[n], margins[n]) for n in loops}
                title = f"{sc.plant.name}: each loop, the others closed"
                save_figure(loop_figure(pairs, title=title), args.png)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    if args.json:
        print(json.dumps(json_safe(out), indent=2))
        return 0
    if "stable_fraction" in out:
        print(f"robust set: {out['stable_fraction']:.4f} of {out['samples']} samples stable "
              f"(+-{100 * args.spread:g} % of {len(out['varied'])} parameters); worst abscissa "
              f"{out['worst']['abscissa']:.4g} 1/s")  # fmt: skip
    op = out["operating_point"]
    if op is not None:
        print(
            f"operating point ({op['how']}): x = {[float(f'{v:.6g}') for v in op['x']]}, "
            f"holding inputs {[float(f'{v:.6g}') for v in op['holding_inputs']]}"
        )
    lo, hi = out["beta_scale_min"], out["beta_scale_max"]
    span = f"({fmt(lo) if lo else '<= 1e-3'}, {fmt(hi) if hi else '>= 1e3'})"
    print(f"{out['plant']} ({args.scheme or 'scenario scheme'}), linearised: stable for beta "
          f"scales in {span}")  # fmt: skip
    for n, r in out["channel_intervals"].items():
        print(f"  channel {n} alone: beta scales ({fmt(r['beta_scale_min'])}, "
              f"{fmt(r['beta_scale_max'])}); gain margins lower {fmt(r['gain_margin_lower'])}, "
              f"upper {fmt(r['gain_margin_upper'])} (other loops closed)")  # fmt: skip
    for n, m in out.get("channel_margins", {}).items():
        print(f"  channel {n} loop (others closed): phase margin "
              f"{fmt(m['phase_margin_deg'], ' deg')} at {fmt(m['crossover_rad_s'], ' rad/s')}, "
              f"delay margin {fmt(m['delay_margin_s'], ' s')}, disk margin "
              f"{m['disk_margin']:.4g}")  # fmt: skip
    for n, r in out["param_intervals"].items():
        a, b = r["scale_min"], r["scale_max"]
        print(f"  {n} = {r['nominal']:g} x ({fmt(a) if a else '<= 1e-3'}, "
              f"{fmt(b) if b else '>= 1e3'})")  # fmt: skip
    return 0


def _robust_set(args, sc, kind) -> dict:
    from ..studies._robust import robust_set

    if not 0 < args.spread < 1:
        raise UsageError(f"--spread must be in (0, 1) (got {args.spread})")
    if args.samples < 1:
        raise UsageError("--samples must be >= 1")
    from ..loop._budget import check_samples

    check_samples(args.samples, "--samples (the robust set)")
    names = param_names(args.params, sc, kind)
    region = None
    if args.region:
        region = [r.strip() for r in args.region.split(",")]
        if len(region) != 2 or not args.png:
            raise UsageError("--region takes X,Y (two parameters) and needs --png F")
    r = robust_set(sc, args.spread, names, samples=args.samples, seed=args.seed)
    if region:
        for n in region:
            if n not in r.names:
                raise UsageError(f"--region: {n} is not a varied parameter")
        from ._common import save_figure

        save_figure(r.plot(*region).figure, args.png)
    return {"stable_fraction": r.stable_fraction, "samples": len(r.abscissa),
            "varied": list(r.names), "spread": args.spread, "worst": r.worst()}  # fmt: skip
