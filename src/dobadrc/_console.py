"""Ctrl-C in the ``dobadrc`` command (only :func:`run` installs anything).  The first raises
``KeyboardInterrupt``; the command's ``finally`` blocks close its files, store and workers; it
ends with one line and status 130, at most :data:`GRACE_S` later (a watchdog: Python drops an
interrupt raised in a callback, libraries turn it into their own errors).  A second Ctrl-C
ends it at once.  ``os._exit``: objects an interrupt left inside numba or llvmlite abort
the interpreter in their finalisers."""

import os
import signal
import sys
import threading

GRACE_S = 1.0  #: the longest the command may take to unwind after a first Ctrl-C
_came, _installed, _said = threading.Event(), threading.Event(), threading.Event()
_once = threading.Lock()  # one thread (main or watchdog) ends the process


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


def _end(code: int) -> None:
    if not _once.acquire(blocking=False):
        threading.Event().wait()  # the other thread is ending it now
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


def run(command, early=()) -> None:
    """Run ``command()`` (it loads the command line and returns its status) as the process;
    ``early``: Ctrl-C that ``python -m dobadrc`` saw before this module loaded."""
    if signal.getsignal(signal.SIGINT) is not signal.SIG_IGN:  # nohup is obeyed
        signal.signal(signal.SIGINT, _on_sigint)
        hook = sys.unraisablehook  # a dropped interrupt is not printed: the watchdog ends it
        sys.unraisablehook = lambda u: isinstance(u.exc_value, KeyboardInterrupt) or hook(u)
        _installed.set()
    try:
        if early:
            _on_sigint(signal.SIGINT, None)
        code = command()
        sys.stdout.flush()
    except KeyboardInterrupt:
        _end(130)
    except BrokenPipeError:  # ``dobadrc ... | head``: end quietly, as SIGPIPE would
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        code = 141
    except BaseException:  # e.g. numpy's import turns an interrupt into an ImportError
        if interrupted():
            _end(130)
        raise
    if interrupted():  # dropped, or turned into a library's own end
        _end(130)
    sys.exit(code)
