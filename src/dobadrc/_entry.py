"""The ``dobadrc`` console script: starts the command line so that Ctrl-C at any moment
(imports included) exits 130 with one line, and a closed pipe (``dobadrc ... | head``) ends
quietly."""

from __future__ import annotations

import os
import signal
import sys


def _import_quietly():
    """Import the command line and matplotlib with Ctrl-C held back until they are loaded: an
    interrupt inside a C extension's initialisation (matplotlib's ft2font) leaves it half
    built and aborts the interpreter at exit.  Returns ``main`` and whether Ctrl-C came."""
    pending = []
    old = signal.signal(signal.SIGINT, lambda signum, frame: pending.append(signum))
    try:
        import matplotlib

        matplotlib.use("Agg")
        from .cli.main import main
    finally:
        signal.signal(signal.SIGINT, old)
    return main, bool(pending)


def run() -> None:
    """Entry point of the console script and of ``python -m dobadrc``."""
    try:
        main, interrupted = _import_quietly()
        if interrupted:
            raise KeyboardInterrupt
        code = main()
        sys.stdout.flush()
    except KeyboardInterrupt:
        print("dobadrc: interrupted", file=sys.stderr)
        code = 130
    except BrokenPipeError:
        # the reader went away: stop quietly, as command-line tools do (status of SIGPIPE)
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        code = 141
    sys.exit(code)
