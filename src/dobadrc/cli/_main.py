"""The ``dobadrc`` command: the parser and the one-line error handling; each command's module
parses its options and wires the library (no logic here).

Every user error (bad flag, bad value, unwritable path) ends with one line on stderr and
exit status 2, never a traceback.
"""

from __future__ import annotations

import os
import sys

from .. import _console, _files
from ._analysis import add_bode, add_discrete
from ._app import add_app
from ._common import NOTES, Parser, UsageError
from ._compare import add_compare
from ._config import add_config
from ._crane import add_crane
from ._design import add_design
from ._export_c import add_export_c
from ._reproduce import add_reproduce
from ._results import add_results
from ._robust import add_robust
from ._run import add_run
from ._sweep import add_sweep
from ._tune import add_tune

__all__ = ["build_parser", "main"]

_COMMANDS = [
    add_design,
    add_bode,
    add_discrete,
    add_crane,
    add_reproduce,
    add_sweep,
    add_run,
    add_compare,
    add_export_c,
    add_results,
    add_robust,
    add_tune,
    add_app,
    add_config,
]


def build_parser() -> Parser:
    """The full argument parser (one sub-parser per command)."""
    from .._version import __version__

    parser = Parser(prog="dobadrc", description="DOB+ADRC design, analysis and simulation")
    parser.add_argument("--version", action="version", version=f"dobadrc {__version__}")
    sub = parser.add_subparsers(dest="command", parser_class=Parser, required=True)
    for add in _COMMANDS:
        add(sub)
    for name in ("reproduce", "sweep", "run", "compare", "robust", "tune"):
        sub.choices[name].add_argument(
            "--allow-large",
            action="store_true",
            help="run even when the up-front estimate exceeds the size limits (recorded "
            "memory 2 GiB, 5e7 controller samples per run, 2e6 runs per sweep)",
        )
    return parser


def main(argv=None) -> int:
    """Entry point of the ``dobadrc`` console script; returns the exit status."""
    if "matplotlib" in sys.modules:  # imported already (in-process callers): switch it
        import matplotlib

        matplotlib.use("Agg")
    else:  # chosen by name: a command that draws nothing never imports matplotlib
        os.environ["MPLBACKEND"] = "Agg"
    try:
        args = build_parser().parse_args(argv)
        read = [getattr(args, k, None) for k in ("config", "path", "store")]
        NOTES.clear()
        with _files.inputs(read):  # no writer of this command replaces what it reads
            if getattr(args, "allow_large", False):
                from ..loop import allow_large

                with allow_large():
                    code = int(args.func(args) or 0)
            else:
                code = int(args.func(args) or 0)
        for note in NOTES if code == 0 else ():
            print(note, file=sys.stderr)
        return code
    except BrokenPipeError:
        raise  # the console script ends quietly (dobadrc._console)
    except KeyboardInterrupt:
        return _console.report()  # the console script ends here
    except Exception as exc:
        # after Ctrl-C an error is the interrupt's doing: a library turned it into its own
        # (numba's "no compiled object yet", matplotlib's "Invalid affine transformation")
        if interrupted_by(exc) or _console.interrupted():
            return _console.report()
        if not isinstance(exc, (UsageError, ValueError, OSError)):
            raise
        msg = str(exc).replace("\n", " ") or type(exc).__name__
        print(msg if msg.startswith("dobadrc") else f"dobadrc: error: {msg}", file=sys.stderr)
        return 2


def interrupted_by(exc: BaseException) -> bool:
    """Whether a KeyboardInterrupt is in ``exc``'s chain of causes and contexts."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return True
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return False


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
