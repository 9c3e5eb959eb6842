"""Command-line interface: ``dobadrc <command> ...``.  It only parses and wires.

Every user error (bad flag, bad value, unwritable path) ends with one line on stderr and
exit status 2, never a traceback.
"""

from __future__ import annotations

import argparse
import sys

from ._json import json_safe

__all__ = ["main", "UsageError"]


class UsageError(Exception):
    """A user error to report in one line with exit status 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2 (argparse prints usage + message)
        raise UsageError(f"{self.prog}: {message}")


def _float_list(text: str) -> list[float]:
    try:
        vals = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected comma-separated numbers, got {text!r}"
        ) from None
    if not vals:
        raise argparse.ArgumentTypeError("expected at least one number")
    return vals


# --------------------------------------------------------------------------------------- bode
def _add_bode(sub):
    p = sub.add_parser("bode", help="Bode magnitudes of the sensitivity functions (Fig. 2)")
    p.add_argument("--order", type=int, required=True, help="plant order n >= 1")
    p.add_argument("--wn", type=float, required=True, help="natural frequency [rad/s], > 0")
    p.add_argument("--zeta", type=float, required=True, help="damping ratio, > 0")
    p.add_argument("--eps", type=float, required=True, help="separation factor in (0, 1)")
    p.add_argument("--eps-on", choices=("observer", "controller"), default="observer")
    p.add_argument("--omega", type=_float_list, help="comma-separated frequencies [rad/s]")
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
        "--discretization", choices=("zoh", "tustin", "euler", "direct"), default="tustin"
    )
    p.set_defaults(func=_run_bode)


def _add_discrete(sub):
    p = sub.add_parser("discrete", help="sampled-data analysis on the nominal chain")
    p.add_argument("--order", type=int, required=True, help="plant order n >= 1")
    p.add_argument("--wn", type=float, required=True)
    p.add_argument("--zeta", type=float, required=True)
    p.add_argument("--eps", type=float, required=True)
    p.add_argument("--eps-on", choices=("observer", "controller"), default="observer")
    p.add_argument("--scheme", choices=("roeso_adrc", "dob_adrc"), required=True)
    p.add_argument("--discretization", choices=("zoh", "tustin", "euler", "direct"), required=True)
    p.add_argument("--beta", type=float, default=1.0, help="input gain (default 1)")
    p.add_argument(
        "--max-stable-ts",
        action="store_true",
        help="print the largest Ts below which the sampled loop is always stable",
    )
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=_run_discrete)


def _run_discrete(args):
    import json
    import math

    from .analysis import max_stable_sample_time
    from .design import make_controller, tuning_from_bandwidth

    if not args.max_stable_ts:
        raise UsageError("nothing to do: give --max-stable-ts")
    t = tuning_from_bandwidth(args.order, args.wn, args.zeta, args.eps, args.eps_on)
    c = make_controller(args.scheme, args.order, args.beta, t)
    r = max_stable_sample_time(c, args.discretization)
    ts = r["max_stable_sample_time"]
    if args.json:
        print(
            json.dumps(
                json_safe(
                    {
                        **r,
                        "max_stable_sample_time": ts if math.isfinite(ts) else None,
                        "stable_over_whole_scan": not math.isfinite(ts),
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
    elif math.isfinite(ts):
        print(
            f"{args.scheme}, {args.discretization}: the sampled loop on the nominal chain is "
            f"stable for every Ts < {ts:.6g} s (spectral radius "
            f"{r['spectral_radius_below']:.6f} just below, {r['spectral_radius_above']:.6f} "
            "just above)"
        )
    else:
        print(
            f"{args.scheme}, {args.discretization}: stable for every scanned Ts in "
            f"[{r['scan'][0]:.3g}, {r['scan'][1]:.3g}] s"
        )
    return 0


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

    from .analysis import disturbance_sensitivities, frequency_grid
    from .design import tuning_from_bandwidth

    tuning = tuning_from_bandwidth(args.order, args.wn, args.zeta, args.eps, args.eps_on)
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
    table = np.column_stack([omega] + [fr.magnitude_db(name) for name in fr.names])
    columns = BODE_COLUMNS
    if args.sample_time is not None:
        from .analysis.sampled import sampled_e_xi

        extra = []
        for scheme in ("roeso_adrc", "dob_adrc"):
            h = sampled_e_xi(
                scheme, args.order, tuning, args.sample_time, args.discretization, omega
            )
            name = f"e_xi_{scheme.replace('_adrc', '').replace('dob', 'dobadrc')}_sampled"
            fr.responses[name] = h
            extra.append(fr.magnitude_db(name))
        table = np.column_stack([table] + extra)
        columns = BODE_COLUMNS + ("e_xi_roeso_sampled_dB", "e_xi_dobadrc_sampled_dB")
    if args.csv:
        _write_text(args.csv, _csv_text(columns, table))
    if args.png:
        fig = fr.plot()
        _save_figure(fig, args.png)
    if not args.csv and not args.png:
        head = ["omega[rad/s]", "L", "1-L", "L(1-L)", "(1-L)^2", "e/xi ROESO", "e/xi DOB"]
        print("magnitudes in dB; " + fr.title)
        print("".join(f"{h:>13s}" for h in head))
        for row in table:
            print("".join(f"{v:13.5g}" for v in row))
    return 0


# -------------------------------------------------------------------------------------- crane
def _add_crane(sub):
    p = sub.add_parser("crane", help="the flexible moving crane: model facts and drawing")
    csub = p.add_subparsers(dest="crane_command", parser_class=_Parser, required=True)
    info = csub.add_parser("info", help="linearisation, flat outputs, gains, final pose")
    info.add_argument(
        "--target",
        nargs=2,
        type=float,
        metavar=("X", "Y"),
        default=(2.5, 2.5),
        help="end-effector target [m] (default 2.5 2.5)",
    )
    info.add_argument("--json", action="store_true", help="print JSON instead of a summary")
    info.set_defaults(func=_run_crane_info)
    plot = csub.add_parser("plot", help="draw the crane at the initial and final poses")
    plot.add_argument("--out", required=True, help="PNG file to write")
    plot.add_argument("--target", nargs=2, type=float, metavar=("X", "Y"), default=(2.5, 2.5))
    plot.set_defaults(func=_run_crane_plot)


def crane_info(target=(2.5, 2.5)) -> dict:
    """Facts of the default crane as a JSON-ready dict (``dobadrc crane info --json``)."""
    from .plants import (
        CraneParams,
        end_effector,
        flat_output_rows,
        holding_inputs,
        input_gains,
        linearize,
        rest_pose,
    )

    params = CraneParams()
    lin = linearize(params)
    r1, r3 = flat_output_rows(params)
    q_f = rest_pose(params, float(target[0]), float(target[1]))
    hold = holding_inputs(params, q_f)
    X, Y = end_effector(params.to_array(), q_f)
    return {
        "M0": lin["M"].tolist(),
        "K": lin["K"].tolist(),
        "y1_row": r1.tolist(),
        "y2_row": r3.tolist(),
        **input_gains(params),
        "q_final": q_f.tolist(),
        "end_effector_final": [float(X), float(Y)],
        "target": [float(target[0]), float(target[1])],
        "y_final": [float(r1 @ q_f), float(r3 @ q_f)],
        "holding_inputs": {k: float(hold[k]) for k in ("F", "tau", "E1", "E2")},
        "link2_balance_residual": hold["link2_balance_residual"],
        "params": params.as_dict(),
        "units": {
            "q": "m, rad, rad",
            "F": "N",
            "tau": "N m",
            "E": "V",
            "beta11_star": "(kg m/s^2)/V",
            "beta22_star": "y2 units/s^4 per V",
        },
    }


def _fmt_vec(v) -> str:
    return ", ".join(f"{x:.6g}" for x in v)


def _run_crane_info(args):
    import json

    info = crane_info(args.target)
    if args.json:
        print(json.dumps(info, indent=2))
        return 0
    print("Flexible moving crane (Table I), q = (x [m], th1 [rad], th2 [rad]) from upright")
    print("M(0) [kg, kg m, kg m^2]:")
    for row in info["M0"]:
        print("   ", _fmt_vec(row))
    print("K = Hessian of V at 0 [N/m, N m/rad]:")
    for row in info["K"]:
        print("   ", _fmt_vec(row))
    print(
        f"flat outputs (eq 24): y1 = [{_fmt_vec(info['y1_row'])}] . q,  "
        f"y2 = [{_fmt_vec(info['y2_row'])}] . q"
    )
    print(f"beta22 = {info['beta22']:.6g}  (fourth derivative of y2 = beta22 tau + xi2)")
    print(
        f"beta11* = {info['beta11_star']:.6g} per V (E2),  "
        f"beta22* = {info['beta22_star']:.6g} per V (E1)"
    )
    print(
        f"target (X, Y) = ({_fmt_vec(info['target'])}) m -> rest pose "
        f"q = ({_fmt_vec(info['q_final'])})"
    )
    print(f"flat-output targets y1, y2 = {_fmt_vec(info['y_final'])}")
    h = info["holding_inputs"]
    print(
        f"holding inputs: F = {h['F']:.6g} N, tau = {h['tau']:.6g} N m, "
        f"E1 = {h['E1']:.6g} V, E2 = {h['E2']:.6g} V"
    )
    return 0


def _run_crane_plot(args):
    from .plants import CraneParams, rest_pose
    from .plants.crane_drawing import plot_poses

    params = CraneParams()
    q_f = rest_pose(params, args.target[0], args.target[1])
    fig = plot_poses(
        params, [(0.0, 0.0, 0.0), q_f], ["initial (upright)", "final"], target=args.target
    )
    _save_figure(fig, args.out)
    return 0


# ---------------------------------------------------------------------------------- reproduce
def _scenario_from_args(args):
    from .simulation import Scenario, load_scenario

    sc = load_scenario(args.config) if args.config else Scenario()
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


def _pair(text: str) -> list[float]:
    vals = _float_list(text)
    if len(vals) != 2:
        raise argparse.ArgumentTypeError(f"expected two numbers E1,E2 (got {text!r})")
    return vals


def _add_sampling_options(p):
    g = p.add_argument_group("sampled-data controllers")
    g.add_argument(
        "--sample-time",
        type=float,
        metavar="TS",
        help="run the controllers sampled at TS seconds (zero-order hold)",
    )
    g.add_argument(
        "--discretization",
        choices=("zoh", "tustin", "euler", "direct"),
        help="how the controllers are discretised (default: tustin)",
    )
    g.add_argument(
        "--voltage-limit",
        type=_pair,
        metavar="E1MAX,E2MAX",
        help="magnitude limits on the motor voltages [V]",
    )
    g.add_argument(
        "--rate-limit",
        type=_pair,
        metavar="R1,R2",
        help="slew-rate limits on the motor voltages [V/s]",
    )
    g.add_argument("--delay", action="store_true", help="one sample of computational delay")
    g.add_argument(
        "--observer-input",
        choices=("applied", "command"),
        help="what the observers read (default: the applied input)",
    )


def _add_reproduce(sub):
    p = sub.add_parser("reproduce", help="the paper's experiment: Fig. 2, 4, 5, ISE table")
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--config", help="scenario TOML file (defaults: SPEC section 2)")
    p.add_argument("--disturbance", choices=("voltage", "force", "none"))
    p.add_argument("--eps-on", choices=("observer", "controller"))
    p.add_argument("--no-sweep", action="store_true", help="skip the beta robustness sweep")
    p.add_argument("--sweep-points", type=int, default=21, help="beta scales in [0.5, 1.5]")
    p.add_argument("--engine", choices=("fast", "reference"), default="fast")
    _add_sampling_options(p)
    p.set_defaults(func=_run_reproduce)


def _run_reproduce(args):
    from .experiments import reproduce

    if args.sweep_points < 1:
        raise UsageError("--sweep-points must be >= 1")
    sc = _scenario_from_args(args)
    summary = reproduce(
        args.out,
        sc,
        sweep=not args.no_sweep,
        sweep_points=args.sweep_points,
        engine=args.engine,
        log=lambda m: print(m, file=sys.stderr),
    )
    nom = summary["nominal"]
    print(f"{'scheme':<12s}{'ISE_y1':>14s}{'ISE_y2':>14s}  stable  reached target")
    for s in ("roeso_adrc", "dob_adrc"):
        r = nom[s]
        print(
            f"{s:<12s}{r['ISE_y1']:14.6g}{r['ISE_y2']:14.6g}  {str(r['stable']):6s}  "
            f"{r['reached_target']}"
        )
    print(
        f"ISE converged to {summary['convergence']['max_relative_ISE_change']:.1e} relative; "
        f"{len(summary['sweep'])} sweep runs, "
        f"{sum(r['stable'] for r in summary['sweep'])} stable; "
        f"wrote {args.out}/ in {summary['elapsed_s']:.1f} s"
    )
    return 0


# -------------------------------------------------------------------------------------- sweep
def _add_sweep(sub):
    p = sub.add_parser("sweep", help="grids and Monte Carlo over beta scale and crane parameters")
    p.add_argument(
        "--scheme",
        default="roeso_adrc,dob_adrc",
        help="comma-separated schemes (roeso_adrc, dob_adrc)",
    )
    p.add_argument("--beta-scales", default="0.5:1.5:21", help="START:STOP:NUM or a number")
    p.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="NAME=START:STOP:NUM",
        help="grid over a parameter of the simulated crane (repeatable); "
        "the controllers keep the nominal model",
    )
    p.add_argument("--monte-carlo", type=int, metavar="N", help="N random cranes")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument(
        "--spread",
        type=float,
        default=0.1,
        help="Monte Carlo: each parameter times 1 + spread*U(-1, 1)",
    )
    p.add_argument("--mc-params", help="comma-separated parameters to perturb (default: all but g)")
    p.add_argument("--workers", type=int, help="threads (default: all cores)")
    p.add_argument("--engine", choices=("fast", "reference"), default="fast")
    p.add_argument("--config", help="scenario TOML file")
    p.add_argument("--out", default="sweep_out", help="output folder (sweep.csv, summary.json)")
    _add_sampling_options(p)
    p.set_defaults(func=_run_sweep)


def _run_sweep(args):
    import json
    import os

    import numpy as np

    from .design import SCHEMES
    from .simulation import grid_points, monte_carlo_points, run_sweep
    from .simulation.sweep import parse_range

    schemes = [s.strip() for s in args.scheme.split(",") if s.strip()]
    for s in schemes:
        if s not in SCHEMES:
            raise UsageError(f"--scheme: unknown scheme {s!r} (known: {', '.join(SCHEMES)})")
    betas = parse_range(args.beta_scales, "--beta-scales")
    if np.any(betas <= 0):
        raise UsageError("--beta-scales must be > 0")
    if args.workers is not None and args.workers < 1:
        raise UsageError("--workers must be >= 1")
    params = {}
    for item in args.param:
        if "=" not in item:
            raise UsageError(f"--param must be NAME=START:STOP:NUM (got {item!r})")
        name, rng = item.split("=", 1)
        params[name.strip()] = parse_range(rng, f"--param {name}")
    sc = _scenario_from_args(args)
    if args.monte_carlo is not None:
        if params:
            raise UsageError("--param and --monte-carlo cannot be combined")
        names = args.mc_params.split(",") if args.mc_params else None
        pts = monte_carlo_points(
            schemes, betas, args.monte_carlo, args.seed, args.spread, names, sc.crane
        )
    else:
        pts = grid_points(schemes, betas, params)
    try:
        os.makedirs(args.out, exist_ok=True)
    except OSError as exc:
        raise UsageError(f"cannot create output folder {args.out}: {exc.strerror}") from None
    if not os.access(args.out, os.W_OK):
        raise UsageError(f"output folder {args.out} is not writable")
    import time

    t0 = time.perf_counter()
    rows = run_sweep(
        sc,
        pts,
        engine=args.engine,
        workers=args.workers,
        csv_path=os.path.join(args.out, "sweep.csv"),
    )
    elapsed = time.perf_counter() - t0
    summary = {
        "scenario": sc.to_dict(),
        "runs": len(rows),
        "elapsed_s": elapsed,
        "engine": args.engine,
        "per_scheme": {},
    }
    for s in schemes:
        r = [row for row in rows if row["scheme"] == s]
        ok = [row for row in r if row["stable"]]
        entry = {"runs": len(r), "stable": len(ok)}
        for key in ("ISE_y1", "ISE_y2"):
            v = np.array([row[key] for row in ok], dtype=float)
            if v.size:
                entry[key] = {
                    "median": float(np.median(v)),
                    "min": float(v.min()),
                    "max": float(v.max()),
                    "p95": float(np.percentile(v, 95)),
                }
        summary["per_scheme"][s] = entry
        print(
            f"{s}: {len(ok)}/{len(r)} stable"
            + (
                f", median ISE_y1 {entry['ISE_y1']['median']:.4g}, "
                f"ISE_y2 {entry['ISE_y2']['median']:.4g}"
                if ok
                else ""
            )
        )
    _write_text(os.path.join(args.out, "summary.json"), json.dumps(json_safe(summary), indent=2))
    print(
        f"{len(rows)} runs in {elapsed:.2f} s ({len(rows) / elapsed:.0f} runs/s); "
        f"wrote {args.out}/sweep.csv"
    )
    return 0


# ------------------------------------------------------------------------------------ helpers
def _csv_text(columns, rows) -> str:
    lines = [",".join(columns)]
    for row in rows:
        lines.append(",".join(_fmt(v) for v in row))
    return "\n".join(lines) + "\n"


def _fmt(v) -> str:
    if isinstance(v, str):
        return v
    if isinstance(v, bool):
        return "true" if v else "false"
    return repr(float(v))


def _write_text(path: str, text: str) -> None:
    """Write atomically (temporary file then rename) so no half-written file is left."""
    import os
    import tempfile

    directory = os.path.dirname(os.path.abspath(path))
    try:
        fd, tmp = tempfile.mkstemp(dir=directory, prefix=".tmp-")
    except OSError as exc:
        raise UsageError(f"cannot write {path}: {exc.strerror}") from None
    with os.fdopen(fd, "w") as fh:
        fh.write(text)
    os.replace(tmp, path)


def _save_figure(fig, path: str) -> None:
    import matplotlib.pyplot as plt

    try:
        fig.savefig(path, dpi=120)
    except OSError as exc:
        raise UsageError(f"cannot write {path}: {exc.strerror}") from None
    finally:
        plt.close(fig)


# --------------------------------------------------------------------------------------- main
_COMMANDS = [_add_bode, _add_discrete, _add_crane, _add_reproduce, _add_sweep]


def build_parser() -> argparse.ArgumentParser:
    """The full argument parser (one sub-parser per command)."""
    parser = _Parser(prog="dobadrc", description="DOB+ADRC design, analysis and simulation")
    sub = parser.add_subparsers(dest="command", parser_class=_Parser, required=True)
    for add in _COMMANDS:
        add(sub)
    return parser


def main(argv=None) -> int:
    """Entry point of the ``dobadrc`` console script; returns the exit status."""
    import matplotlib

    matplotlib.use("Agg")
    try:
        args = build_parser().parse_args(argv)
        return int(args.func(args) or 0)
    except UsageError as exc:
        msg = str(exc).replace("\n", " ") or "error"
        if not msg.startswith("dobadrc"):
            msg = f"dobadrc: error: {msg}"
        print(msg, file=sys.stderr)
        return 2
    except (ValueError, OSError) as exc:
        msg = str(exc).replace("\n", " ") or type(exc).__name__
        print(f"dobadrc: error: {msg}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("dobadrc: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
