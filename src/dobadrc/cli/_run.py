"""``dobadrc run CONFIG.toml --out DIR``: one closed loop of any plant from a config file."""

from __future__ import annotations

import json
import os
import sys
import warnings

from .._json import json_safe
from .._outdir import output_folder
from ._common import UsageError, save_figure, say_if_compiling, write_text
from ._export_c import add_pil_options, pil_real

__all__ = ["add_run"]


def add_run(sub):
    """Register the ``run`` command on the sub-parsers ``sub``."""
    p = sub.add_parser("run", help="simulate a configured plant and loop (TOML)")
    p.add_argument("config", help="configuration file (every key: the configuration reference; "
                   "an example: dobadrc config show crane); a config that names a Python file "
                   "or module runs that code, as running the file would: read configs from "
                   "others as you would their scripts")  # fmt: skip
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--engine", choices=("fast", "reference"), default="fast")
    p.add_argument("--scheme", help="set every channel's scheme (roeso_adrc, dob_adrc)")
    p.add_argument("--no-plot", action="store_true", help="write no run.png (no plotting "
                   "library is imported: the command starts and ends faster)")  # fmt: skip
    add_pil_options(p)
    p.set_defaults(func=_run)


def _run(args):
    from ..config._parser import load_config
    from ..design import SCHEMES
    from ..plants import PlantCompileWarning

    if args.scheme is not None and args.scheme not in SCHEMES:
        raise UsageError(f"--scheme: unknown scheme {args.scheme!r} (known: {', '.join(SCHEMES)})")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", PlantCompileWarning)
        sc = load_config(args.config)
    for w in caught:
        print(f"dobadrc: warning: {w.message}", file=sys.stderr)
    if args.scheme:
        sc = sc.with_scheme(args.scheme)
    with output_folder(args.out, ("signals.csv", "run.png", "summary.json", "config.toml")) as tmp:
        return _write_run(args, sc, tmp)


def _write_run(args, sc, tmp):
    """Simulate ``sc`` and write the files of ``dobadrc run`` into the partial folder ``tmp``
    (moved into ``args.out`` when all are written): ``config.toml`` is the run's complete
    config, so ``dobadrc run DIR/config.toml`` repeats it."""
    from .._toml import dumps
    from ..config._resolve import resolved_config
    from ..simulation import simulate

    pil = None
    pil_real(args)
    if args.controller_c:
        from ..codegen import compare_pil

        if sc.sample_time is None:
            raise UsageError("--controller-c needs sampled-data channels (sample_time)")
        print("dobadrc: processor-in-the-loop: compiling the C controllers, running the loop "
              "with them and with the Python ones (reference engine)", file=sys.stderr)  # fmt: skip
        pil, res = compare_pil(sc, args.controller_c, pil_real(args), record=True)
    else:
        say_if_compiling(args.engine)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            res = simulate(sc, args.engine)
    summary = res.summary()
    if pil is not None:
        summary["processor_in_the_loop"] = pil
    summary["t_final"] = sc.t_final
    summary["plant"] = sc.plant.name
    summary["config"] = resolved_config(args.config, sc)  # DIR/config.toml reruns this run
    write_text(os.path.join(tmp, "config.toml"), dumps(summary["config"]))
    write_text(os.path.join(tmp, "signals.csv"), res.to_csv())
    if not args.no_plot:  # else an earlier run's run.png is removed, not left beside these
        save_figure(res.plot(), os.path.join(tmp, "run.png"))
    write_text(os.path.join(tmp, "summary.json"), json.dumps(json_safe(summary), indent=2))
    ch = ", ".join(f"ISE_{k} = {v['ISE']:.6g}" for k, v in summary["channels"].items())
    if pil is not None:
        ch += (f"; compiled C ({pil['real']}) equals the Python controllers to "
               f"{pil['max_relative_ISE_difference']:.1e} relative in ISE")  # fmt: skip
    print(f"{res.status}; tracked {res.tracked}; linearly stable at the final state "
          f"{res.stable}; engine {res.engine}; {ch}; wrote {args.out}/")  # fmt: skip
    return 0
