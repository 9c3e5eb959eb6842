"""The ``dobadrc`` console script: starts the command line so that Ctrl-C at any moment
(imports included) exits 130 with one line, and a closed pipe (``dobadrc ... | head``) ends
quietly.

Ctrl-C is held back from the first statement of this module (``_signal``, the interpreter's
built-in signal module, imports in no time; ``signal`` itself imports ``enum``, long enough
for an interrupt to land in it) until the command line and matplotlib are loaded: an
interrupt inside a C extension's initialisation (matplotlib's ft2font) leaves it half built
and aborts the interpreter at exit.  Only the interpreter's own start-up (before any of
dobadrc runs) is outside this module's reach.
"""

import _signal

_PENDING = []
#: a parent that ignores SIGINT (a background job of a non-interactive shell, nohup) is
#: obeyed, as the interpreter itself does: nothing is installed or restored then
_IGNORED = _signal.getsignal(_signal.SIGINT) == _signal.SIG_IGN
if not _IGNORED:
    _signal.signal(_signal.SIGINT, lambda signum, frame: _PENDING.append(signum))


import os  # noqa: E402 - after the handler, on purpose
import signal  # noqa: E402
import sys  # noqa: E402


def _import_quietly():
    """Import the command line with Ctrl-C still held back, then restore Python's handler.
    Returns ``main`` and whether Ctrl-C came."""
    try:
        from .cli.main import main  # which selects matplotlib's Agg backend
    finally:
        if not _IGNORED:
            signal.signal(signal.SIGINT, signal.default_int_handler)
    return main, bool(_PENDING)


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
