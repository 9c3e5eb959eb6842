"""Ctrl-C in the ``dobadrc`` command; only :func:`run` installs anything (importing dobadrc
changes no signal handling).  The first Ctrl-C raises ``KeyboardInterrupt``, the command's
``finally`` blocks close its files, store and workers, and the process ends with one line and
status 130, at the latest :data:`GRACE_S` later (a watchdog: Python drops an interrupt raised
in a callback or finaliser, and libraries turn it into their own errors).  A second Ctrl-C
ends it at once.  It ends with ``os._exit``: an interrupt inside numba, llvmlite or a C
extension's import leaves objects whose finalisers abort the interpreter at exit."""

import os
import signal
import sys
import threading

GRACE_S = 1.0  #: the longest the command may take to unwind after a first Ctrl-C
_came, _installed, _said = threading.Event(), threading.Event(), threading.Event()


def interrupted() -> bool:
    """Whether Ctrl-C came during this command."""
    return _came.is_set()


def consumed() -> None:
    """Ctrl-C was the command's normal end (the app's server): nothing to report."""
    _came.clear()


def report() -> int:
    """Say "dobadrc: interrupted", return 130; in the console script, end the process."""
    if _installed.is_set():
        _end(130)
    print("dobadrc: interrupted", file=sys.stderr)
    return 130


def _end(code: int, _once=threading.Lock()) -> None:
    if not _once.acquire(blocking=False):
        threading.Event().wait()  # the other thread (main or watchdog) is ending it now
    if code == 130:
        _said.set()
        print("dobadrc: interrupted", file=sys.stderr)
    for stream in (sys.stdout, sys.stderr):  # keep what the command printed
        try:
            stream.flush()
        except (OSError, ValueError):  # a closed pipe
            pass
    os._exit(code)


def _on_sigint(signum, frame) -> None:
    if _came.is_set():  # the second one: now, even inside _end
        os.write(2, b"" if _said.is_set() else b"dobadrc: interrupted\n")
        os._exit(130)
    _came.set()
    threading.Thread(target=lambda: _said.wait(GRACE_S) or not _came.is_set() or _end(130),
                     daemon=True).start()  # fmt: skip
    raise KeyboardInterrupt


def run(early=()) -> None:
    """The entry point; ``early``: Ctrl-C that ``python -m dobadrc`` saw before this loaded."""
    if signal.getsignal(signal.SIGINT) is not signal.SIG_IGN:  # nohup is obeyed
        signal.signal(signal.SIGINT, _on_sigint)
        hook = sys.unraisablehook  # a dropped interrupt is not printed: the watchdog ends it
        sys.unraisablehook = lambda u: isinstance(u.exc_value, KeyboardInterrupt) or hook(u)
        _installed.set()
    try:
        if early:
            _on_sigint(signal.SIGINT, None)
        from .cli.main import main

        code = main()
        sys.stdout.flush()
    except KeyboardInterrupt:
        _end(130)
    except BrokenPipeError:  # ``dobadrc ... | head``: end quietly, as SIGPIPE would
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        code = 141
    if interrupted():  # dropped, or turned into a library's own end
        _end(130)
    sys.exit(code)
