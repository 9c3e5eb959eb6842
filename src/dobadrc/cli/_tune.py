"""``dobadrc tune``: search a robust tuning of a configured loop and write it as a config
(``DIR/tuned.toml``) with its claim (``DIR/tune.json``) and the Pareto front."""

from __future__ import annotations

import json
import math
import os
import sys

from .. import _csv
from .._json import json_safe
from .._outdir import locked_output
from ._common import UsageError, param_names, save_figure, scenario_from_file, write_text

__all__ = ["add_tune"]


def add_tune(sub):
    """Register the ``tune`` command on the sub-parsers ``sub``."""
    p = sub.add_parser(
        "tune",
        help="search (wn, zeta, eps) per channel: lowest nominal ISE that stays stable on a "
        "given fraction of an uncertainty box",
        description="Differential evolution over every channel's paper tuning: minimise the "
        "nominal ISE (sum over channels, relative to the starting design) subject to the "
        "linearised loop being stable on at least --min-stable of --samples Sobol plants "
        "with every parameter x (1 + spread U(-1, 1)). Writes DIR/tuned.toml (accepted by "
        "run, sweep --config and, for a crane scenario, reproduce --config), DIR/tune.json, "
        "DIR/pareto.csv and DIR/pareto.png.",
    )
    p.add_argument("--config", required=True, help="a generic config ([plant]) or a crane "
                   "scenario file")  # fmt: skip
    p.add_argument("--spread", type=float, default=0.1, help="parameter spread (default 0.1)")
    p.add_argument("--samples", type=int, default=128, help="Sobol plants per evaluation "
                   "(default 128)")  # fmt: skip
    p.add_argument(
        "--final-samples",
        type=int,
        default=1024,
        help="plants for the final claim, a fresh Sobol sample (default 1024)",
    )
    p.add_argument(
        "--min-stable", type=float, default=0.95, help="required stable fraction (default 0.95)"
    )
    p.add_argument("--params", help="comma-separated parameters to vary (default: as sweep "
                   "--monte-carlo)")  # fmt: skip
    p.add_argument("--maxiter", type=int, default=8, help="generations (default 8)")
    p.add_argument("--popsize", type=int, default=6, help="population per parameter (default 6)")
    p.add_argument("--seed", type=int, default=0, help="optimiser and Sobol seed (default 0)")
    g = p.add_argument_group("what the design must be: trade-offs and constraints")
    g.add_argument("--effort-weight", type=float, default=0.1, help="weight of the RMS input "
                   "relative to the start's, against the ISE's (default 0.1)")  # fmt: skip
    g.add_argument("--noise-weight", type=float, default=0.1, help="weight of the noise gain "
                   "(the controller's high-frequency gain) relative to the start's (default "
                   "0.1)")  # fmt: skip
    g.add_argument("--min-phase-margin", type=float, metavar="DEG", help="every channel's "
                   "phase margin on the plant, others closed, at least this")  # fmt: skip
    g.add_argument("--min-disk-margin", type=float, metavar="ALPHA", help="every channel's "
                   "disk margin on the plant at least this")  # fmt: skip
    g.add_argument("--max-wo-ts", type=float, default=0.5, help="sampled channels: observer "
                   "bandwidth wo = wn/eps times the sample time at most this "
                   "(default 0.5)")  # fmt: skip
    g.add_argument("--actuator-bandwidth", type=float, metavar="RAD_S", help="wo at most "
                   "the actuator's bandwidth [rad/s]")  # fmt: skip
    g.add_argument("--max-observer-ratio", type=float, default=10.0, help="wo at most this "
                   "times the plant's fastest pole, on a self-regulating plant (all poles in the "
                   "open left half-plane; default 10)")  # fmt: skip
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--no-plot", action="store_true", help="write no pareto.png")
    p.set_defaults(func=_run_tune)


def _run_tune(args):
    from ..studies._tune import TuneSettings, tune, tuned_config

    if not 0 < args.spread < 1:
        raise UsageError(f"--spread must be in (0, 1) (got {args.spread})")
    if not 0 < args.min_stable <= 1:
        raise UsageError(f"--min-stable must be in (0, 1] (got {args.min_stable})")
    for flag in ("samples", "final_samples", "maxiter", "popsize"):
        if getattr(args, flag) < 1:
            raise UsageError(f"--{flag.replace('_', '-')} must be >= 1")
    for flag in ("effort_weight", "noise_weight"):
        if not getattr(args, flag) >= 0:
            raise UsageError(f"--{flag.replace('_', '-')} must be >= 0")
    for flag in ("min_phase_margin", "min_disk_margin", "max_wo_ts", "actuator_bandwidth",
                 "max_observer_ratio"):  # fmt: skip
        v = getattr(args, flag)
        if v is not None and not (v > 0 and math.isfinite(v)):
            raise UsageError(f"--{flag.replace('_', '-')} must be a finite number > 0")
    from ..loop._budget import check_samples

    check_samples(args.samples, "--samples (plants per design evaluated)")
    check_samples(args.final_samples, "--final-samples")
    sc, kind = scenario_from_file(args.config)
    names = param_names(args.params, sc, kind)
    settings = TuneSettings(spread=args.spread, samples=args.samples,
                            final_samples=args.final_samples, min_stable=args.min_stable,
                            params=names, maxiter=args.maxiter, popsize=args.popsize,
                            seed=args.seed, effort_weight=args.effort_weight,
                            noise_weight=args.noise_weight,
                            min_phase_margin=args.min_phase_margin,
                            min_disk_margin=args.min_disk_margin, max_wo_ts=args.max_wo_ts,
                            actuator_bandwidth=args.actuator_bandwidth,
                            max_observer_ratio=args.max_observer_ratio)  # fmt: skip

    def progress(done, best):
        sys.stderr.write(f"\rtune: {done} designs evaluated, best relative ISE {best:.4g}")
        sys.stderr.flush()

    with locked_output(args.out, stale=("tuned.toml", "tune.json", "pareto.csv", "pareto.png")):
        res = tune(sc, settings, progress if sys.stderr.isatty() else None)
        if sys.stderr.isatty():
            sys.stderr.write("\n")
        tuned = os.path.join(args.out, "tuned.toml")
        write_text(tuned, tuned_config(args.config, kind, sc, tunings=res.tunings))
        verify = (f"dobadrc sweep --config {tuned} --scheme {sc.channels[0].scheme} "
                  f"--beta-scales 1 --monte-carlo 1000 --seed 1 --spread {args.spread}"
                  + (f" --mc-params {','.join(names)}" if names else "")
                  + f" --out {os.path.join(args.out, 'verify')}")  # fmt: skip
        claim = {
            "config": os.path.abspath(args.config),
            "stable_fraction": res.stable_fraction,
            "stable_fraction_start": res.stable_fraction_start,
            "min_stable": args.min_stable,
            "reached": res.feasible,
            "spread": args.spread,
            "params": list(names) if names else "all",
            "final_samples": args.final_samples,
            "start": "the config's tuning",
            "weights": {"effort": args.effort_weight, "noise": args.noise_weight},
            "constraints": {
                "min_phase_margin_deg": args.min_phase_margin,
                "min_disk_margin": args.min_disk_margin,
                "max_wo_ts": args.max_wo_ts,
                "actuator_bandwidth_rad_s": args.actuator_bandwidth,
                "max_observer_ratio": args.max_observer_ratio,
            },  # fmt: skip
            "channels": [
                {
                    "name": n,
                    "wn": t[0],
                    "zeta": t[1],
                    "eps": t[2],
                    "wo_max_rad_s": cap,
                    **_measured(res.measured, n),
                    "ISE_start": res.ise_start[n],
                    "start": _measured(res.measured_start, n),
                }
                for n, t, cap in zip(sc.channel_names, res.tunings, res.observer_caps, strict=True)
            ],  # fmt: skip
            "evaluations": len(res.evaluations),
            "elapsed_s": res.elapsed_s,
            "verify": verify,
        }
        write_text(os.path.join(args.out, "tune.json"), json.dumps(json_safe(claim), indent=2))
        rows = [[e["stable_fraction"], e["ise_rel"], json.dumps(e["tunings"])]
                for e in res.pareto()]  # fmt: skip
        text = _csv.table(["stable_fraction", "ise_relative", "tunings"], rows)
        write_text(os.path.join(args.out, "pareto.csv"), text)
        if not args.no_plot:  # an earlier run's pareto.png went with the stale outputs
            save_figure(res.plot().figure, os.path.join(args.out, "pareto.png"))
    state = "reached" if res.feasible else "NOT reached (the most robust design found)"
    print(f"tuned: stable fraction {res.stable_fraction:.4f} (start "
          f"{res.stable_fraction_start:.4f}; required {args.min_stable} {state}) over "
          f"{args.final_samples} fresh plants")  # fmt: skip
    for ch in claim["channels"]:
        if ch.get("ISE") is None:
            print(f"  {ch['name']}: unstable on the nominal plant")
            continue
        st = ch["start"]
        print(
            f"  {ch['name']}: wn {ch['wn']:.4g}, zeta {ch['zeta']:.4g}, eps {ch['eps']:.4g} "
            f"(observer {ch['wo']:.4g} rad/s, at most {ch['wo_max_rad_s']:.4g}); ISE "
            f"{ch['ISE']:.4g}, RMS input {ch['rms_input']:.4g}, noise gain "
            f"{ch['noise_gain']:.4g} (the config's tuning: {st['ISE']:.4g}, "
            f"{st['rms_input']:.4g}, {st['noise_gain']:.4g}; observer {st['wo']:.4g} rad/s)"
        )
        if "phase_margin_deg" in ch:
            print(
                f"    phase margin {ch['phase_margin_deg']:.4g} deg, disk margin "
                f"{ch['disk_margin']:.4g}"
            )
    print(f"wrote {tuned}; check it with: {verify}")
    return 0


def _measured(meas, name) -> dict:
    """What the tuner measured of channel ``name`` (empty for a design without numbers)."""
    return dict(meas["channels"][name]) if meas else {}
