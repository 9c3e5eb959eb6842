"""``dobadrc sweep``: grids and Monte Carlo over the beta scale and plant parameters, for the
crane scenario (default, or a crane ``--config``) or any plant (a ``--config`` with a
``[plant]`` table)."""

from __future__ import annotations

import contextlib
import json
import os
import time

import numpy as np

from .._json import json_safe
from .._outdir import locked_output
from ._common import UsageError, refuse_given, say_if_compiling, write_text
from ._reproduce import add_sampling_options, scenario_from_args

__all__ = ["add_sweep"]


def add_sweep(sub):
    """Register the ``sweep`` command on the sub-parsers ``sub``."""
    p = sub.add_parser("sweep", help="grids and Monte Carlo over beta scale and plant parameters")
    p.add_argument("--scheme", default="roeso_adrc,dob_adrc", help="comma-separated schemes")
    p.add_argument("--beta-scales", default="0.5:1.5:21", help="START:STOP:NUM or a number")
    p.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="NAME=START:STOP:NUM",
        help="grid over a parameter of the simulated plant (repeatable); the controllers "
        "keep their model",
    )
    p.add_argument("--monte-carlo", type=int, metavar="N", help="N random plants")
    p.add_argument("--seed", type=int, help="Monte Carlo: random seed (default: 0)")
    p.add_argument(
        "--spread",
        type=float,
        help="Monte Carlo: each parameter x (1 + spread U(-1, 1)) (default: 0.1)",
    )
    p.add_argument("--mc-params", help="comma-separated parameters to perturb")
    p.add_argument("--workers", type=int, help="threads (default: all cores)")
    p.add_argument(
        "--engine", choices=("fast", "reference"), default="fast", help="integration engine"
    )
    p.add_argument("--config", help="crane scenario TOML, or a generic config with [plant]")
    p.add_argument("--disturbance", choices=("force", "voltage", "none"), help="crane only")
    p.add_argument("--out", default="sweep_out", help="output folder (sweep.csv, summary.json)")
    p.add_argument(
        "--no-specs",
        action="store_true",
        help="leave out the response-specification columns (overshoot_<channel>, "
        "rise_time_s_<channel>, ...): every run is then recorded only over its last 10 %%",
    )
    g = p.add_argument_group("result store and scale-out")
    g.add_argument(
        "--store",
        metavar="PATH",
        help="SQLite result store: every finished chunk "
        "is committed; rerunning the same sweep computes only the missing runs",
    )
    g.add_argument(
        "--append",
        action="store_true",
        help="add this sweep's runs to a store that holds another sweep",
    )
    g.add_argument(
        "--resume",
        action="store_true",
        help="require the store to hold this very sweep (implied when it does)",
    )
    g.add_argument(
        "--dask",
        metavar="ADDR",
        help="run the chunks on Dask: local[:N] "
        "(a LocalCluster of N workers on 127.0.0.1) or tcp://HOST:PORT",
    )
    g.add_argument("--chunk", type=int, metavar="N", help="runs per chunk (the unit of work "
                   "and of commits; default 16 x threads, 256 with --dask)")  # fmt: skip
    add_sampling_options(p)
    p.set_defaults(func=_run_sweep)


def _generic_scenario(args, scenario):
    """The config's scenario with the sampling options that act on every channel of a
    generic plant (``--sample-time``, ``--discretization``, ``--delay``,
    ``--observer-input``); the crane's motor-voltage options are refused."""
    refuse_given(args, ("disturbance", "voltage_limit", "rate_limit"),
                 "on the crane only (its disturbance and motor voltages); with --config "
                 "PLANT.toml set disturbances and limit / rate_limit in the config's "
                 "tables")  # fmt: skip
    changes = {}
    if args.sample_time is not None:
        changes["sample_time"] = args.sample_time
    if args.discretization:
        changes["discretization"] = args.discretization
    if args.delay:
        changes["delay"] = True
    if args.observer_input:
        changes["observer_input"] = args.observer_input
    if not changes:
        return scenario
    if "sample_time" not in changes:
        unsampled = [ch.name for ch in scenario.channels if ch.sample_time is None]
        if unsampled:
            refuse_given(args, ("discretization", "delay", "observer_input"),
                         f"on sampled channels only; channel {unsampled[0]} has no sample_time "
                         "(give --sample-time TS, or set it in the config)")  # fmt: skip
    try:
        return scenario.with_channels(**changes)
    except (TypeError, ValueError) as exc:
        raise UsageError(str(exc)) from None


def _run_sweep(args):
    from ..config._parser import is_generic_config, load_config
    from ..design import SCHEMES
    from ..studies import grid_points, monte_carlo_points, run_sweep
    from ..studies._points import parse_range

    schemes = [s.strip() for s in args.scheme.split(",") if s.strip()]
    if not schemes:
        raise UsageError(f"--scheme: give at least one scheme (known: {', '.join(SCHEMES)})")
    if len(set(schemes)) != len(schemes):
        raise UsageError(f"--scheme: each scheme once (got {args.scheme!r})")
    for s in schemes:
        if s not in SCHEMES:
            raise UsageError(f"--scheme: unknown scheme {s!r} (known: {', '.join(SCHEMES)})")
    if args.monte_carlo is None:
        given = [f for f, v in (("--seed", args.seed), ("--spread", args.spread),
                                ("--mc-params", args.mc_params)) if v is not None]  # fmt: skip
        if given:
            raise UsageError(
                f"{', '.join(given)} act on --monte-carlo N only; give it or drop them"
            )
    seed = 0 if args.seed is None else args.seed
    spread = 0.1 if args.spread is None else args.spread
    betas = parse_range(args.beta_scales, "--beta-scales")
    if np.any(betas <= 0):
        raise UsageError("--beta-scales must be > 0")
    if args.workers is not None and args.workers < 1:
        raise UsageError("--workers must be >= 1")
    if args.chunk is not None and args.chunk < 1:
        raise UsageError("--chunk must be >= 1")
    for flag, given in (("--append", args.append), ("--resume", args.resume)):
        if given and not args.store:
            raise UsageError(f"{flag} acts on --store PATH; give it")
    if args.append and args.resume:
        raise UsageError("--append and --resume exclude each other")
    if args.dask:
        from ..store._dask import parse_dask_address

        try:
            parse_dask_address(args.dask)
        except ValueError as exc:
            raise UsageError(str(exc)) from None
    params = {}
    for item in args.param:
        if "=" not in item:
            raise UsageError(f"--param must be NAME=START:STOP:NUM (got {item!r})")
        name, rng = item.split("=", 1)
        if name.strip() in params:
            raise UsageError(f"--param {name.strip()} given twice; give each parameter once")
        params[name.strip()] = parse_range(rng, f"--param {name}")
    generic = bool(args.config) and is_generic_config(args.config)
    if generic:
        from ..config._resolve import resolved_config

        scenario = _generic_scenario(args, load_config(args.config))
        # the swept points apply to this base: its complete config repeats the sweep anywhere
        meta = {"config": os.path.abspath(args.config),
                "resolved_config": resolved_config(args.config, scenario)}  # fmt: skip
        physical = list(scenario.plant.param_names)
    else:
        from ..experiments.crane._reproduce import crane_sweep
        from ..plants.crane._plant import UNCERTAIN_PARAMS

        crane_sc = scenario_from_args(args)
        scenario = crane_sc.to_scenario()
        meta = {"scenario": crane_sc.to_dict()}
        physical = list(UNCERTAIN_PARAMS)
    plant = scenario.plant
    for name in params:
        plant.param_index(name)
    for s in schemes:  # every scheme must exist for this plant's channels, before any output
        try:
            scenario.with_channels(scheme=s, controller=None)
        except ValueError as exc:
            raise UsageError(f"--scheme {s}: {exc}") from None
    if args.monte_carlo is not None:
        if params:
            raise UsageError("--param and --monte-carlo cannot be combined")
        names = args.mc_params.split(",") if args.mc_params else physical
        nominal = dict(zip(plant.param_names, scenario.plant_params(), strict=True))
        pts = monte_carlo_points(
            schemes, betas, args.monte_carlo, seed=seed, spread=spread, names=names, nominal=nominal
        )
    else:
        pts = grid_points(schemes, betas, params, plant=plant)
    description = {**meta, "schemes": schemes, "beta_scales": [float(b) for b in betas],
                   "params": {k: [float(x) for x in v] for k, v in params.items()},
                   "engine": args.engine}  # fmt: skip
    if args.monte_carlo is not None:
        description["monte_carlo"] = {"n": args.monte_carlo, "seed": seed, "spread": spread,
                                      "params": list(names)}  # fmt: skip
    with contextlib.ExitStack() as stack:
        store = None
        if args.store:
            from ..store import open_store

            store = stack.enter_context(
                open_store(args.store, description, append=args.append, resume=args.resume)
            )
        stack.enter_context(locked_output(args.out, stale=("sweep.csv", "summary.json")))
        if not os.access(args.out, os.W_OK):
            raise UsageError(f"output folder {args.out} is not writable")
        executor = None
        if args.dask:
            from ..store import DaskExecutor

            executor = stack.enter_context(DaskExecutor(args.dask))
        else:
            say_if_compiling(args.engine)
        t0 = time.perf_counter()
        common = dict(
            engine=args.engine,
            workers=args.workers,
            csv_path=os.path.join(args.out, "sweep.csv"),
            store=store,
            executor=executor,
            chunk=args.chunk or (256 if args.dask and args.engine == "fast" else None),
            specs=not args.no_specs,
        )
        if generic:
            rows = run_sweep(scenario, pts, **common)
        else:
            rows = crane_sweep(crane_sc, pts, **common)
        elapsed = time.perf_counter() - t0
        if store is not None:
            print(f"store {args.store}: {store.skipped} runs already stored (skipped), "
                  f"{store.computed} computed and committed")  # fmt: skip
        summary = {**meta, "runs": len(rows), "elapsed_s": elapsed, "engine": args.engine}
        if store is not None:
            summary["store"] = {"path": os.path.abspath(args.store), "skipped": store.skipped,
                                "computed": store.computed}  # fmt: skip
        if args.dask:
            summary["dask"] = args.dask
        summary["schemes"] = schemes
        summary["beta_scales"] = description["beta_scales"]
        summary["params"] = description["params"]
        if args.monte_carlo is not None:
            summary["monte_carlo"] = description["monte_carlo"]
        summary["per_scheme"] = {}
        for s in schemes:
            r = [row for row in rows if row["scheme"] == s]
            ok = [row for row in r if row["stable"]]
            n_tr = sum(1 for row in r if row.get("tracked"))
            entry = {"runs": len(r), "tracked": n_tr, "stable": len(ok),
                     "stable_means": "linearly stable at the final state"}  # fmt: skip
            for name in scenario.channel_names:
                key = f"ISE_{name}"
                v = np.array([row[key] for row in ok], dtype=float)
                if v.size:
                    entry[key] = {
                        "median": float(np.median(v)),
                        "min": float(v.min()),
                        "max": float(v.max()),
                        "p95": float(np.percentile(v, 95)),
                    }
            summary["per_scheme"][s] = entry
            med = ", ".join(
                f"median {k} {entry[k]['median']:.4g}" for k in entry if k.startswith("ISE_")
            )
            print(f"{s}: {len(r)} runs: {n_tr} tracked, {len(ok)} linearly stable at the final "
                  "state" + (f"; {med} (stable runs)" if med else ""))  # fmt: skip
        write_text(os.path.join(args.out, "summary.json"), json.dumps(json_safe(summary), indent=2))
        print(
            f"{len(rows)} runs in {elapsed:.2f} s ({len(rows) / max(elapsed, 1e-9):.0f} runs/s); "
            f"wrote {args.out}/sweep.csv"
        )
        return 0
