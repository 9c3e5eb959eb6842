"""The ``dobadrc`` console script: starts the command line so that Ctrl-C at any moment
(imports included) exits 130 with one line, and a closed pipe (``dobadrc ... | head``) ends
quietly."""

from __future__ import annotations

import os
import sys


def run() -> None:
    """Entry point of the console script and of ``python -m dobadrc``."""
    try:
        from .cli.main import main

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
