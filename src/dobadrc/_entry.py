"""The ``dobadrc`` console script: starts the command line so that Ctrl-C at any moment
(imports included) exits 130 with one line, and a closed pipe (``dobadrc ... | head``) ends
quietly.

An interrupt inside a C extension's initialisation (matplotlib's ft2font, scipy's compiled
modules) leaves it half built, and the interpreter aborts at exit (``Fatal Python error:
PyThreadState_Get``, status -6) after the command has reported the interrupt.  So Ctrl-C is
never raised inside an import:

* from the first statement of this module (``_signal``, the interpreter's built-in signal
  module, imports in no time; ``signal`` itself imports ``enum``, long enough for an
  interrupt to land in it) until the command line is loaded, Ctrl-C is only recorded;
* then, while the command runs, :func:`_on_sigint` raises ``KeyboardInterrupt`` at once
  unless the interrupted code is inside an import (a frame of ``importlib._bootstrap`` on the
  stack: the packages a command loads on first use, such as matplotlib, ``scipy.signal`` or
  ``scipy.optimize``) or in llvmlite's ctypes callbacks (where it would be swallowed); then
  it waits, and a timer (``SIGALRM``, every 20 ms) raises it as soon as neither holds;
* an interrupt raised where the interpreter drops it (a weakref callback run by the garbage
  collector, a finaliser, any ctypes callback: "Exception ignored in ...") is held back again
  (:func:`_on_unraisable`) and raised by the timer.

Only the interpreter's own start-up (before any of dobadrc runs) is outside this module's
reach.

After the interrupt has been reported the process ends at once, without the interpreter's
finalisation (:mod:`dobadrc._interrupt` says why).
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

from . import _interrupt  # noqa: E402

_RETRY_S = 0.02
_DEFERRED = []


def _unsafe_to_raise(frame) -> bool:
    """Whether an interrupt raised in ``frame`` could be lost or do harm: inside an import
    (importlib's frames on its stack), or in a callback that llvmlite calls from C through
    ctypes while numba loads code (the callback itself or the llvmlite call below it: its own
    object-cache hook, numba's buffer hook); a ``KeyboardInterrupt`` raised there is printed
    as "Exception ignored on calling ctypes callback function" and lost (seen in CI).  The
    unraisable hook would hold such a lost one back again, but only after the C code that
    called the callback got no result from it: in llvmlite's callbacks it is not raised at all."""
    near = (frame, frame.f_back if frame is not None else None)
    if any(f is not None and f"{os.sep}llvmlite{os.sep}" in f.f_code.co_filename for f in near):
        return True
    while frame is not None:
        if frame.f_code.co_filename.startswith("<frozen importlib"):
            return True
        frame = frame.f_back
    return False


def _defer(signum) -> None:
    """Hold a Ctrl-C back; the timer raises it where it is safe to."""
    if not _DEFERRED:
        _DEFERRED.append(signum)
        signal.setitimer(signal.ITIMER_REAL, _RETRY_S)


def _on_sigint(signum, frame):
    """Ctrl-C while a command runs: ``KeyboardInterrupt`` now, or once the import running at
    this moment has finished (see the module docstring)."""
    if not _unsafe_to_raise(frame):
        _interrupt.mark_raised()
        raise KeyboardInterrupt
    _defer(signum)


def _on_alarm(signum, frame):
    """The timer of a deferred Ctrl-C: raise it outside imports, else look again later."""
    if not _DEFERRED:
        return
    if _unsafe_to_raise(frame):
        signal.setitimer(signal.ITIMER_REAL, _RETRY_S)
        return
    _DEFERRED.clear()
    _interrupt.mark_raised()
    raise KeyboardInterrupt


def _on_unraisable(unraisable) -> None:
    """``sys.unraisablehook``: an interrupt raised where Python cannot pass it on (a weakref
    callback the garbage collector runs, a finaliser, a ctypes callback) would be printed as
    "Exception ignored" and lost (seen: in numba's type-cache callback, and the command then
    ran to the end with status 0); it is held back again instead, for the timer to raise.
    Anything else goes to the hook that was there before."""
    if isinstance(unraisable.exc_value, KeyboardInterrupt):
        _defer(signal.SIGINT)
        return
    _HOOK_BEFORE[0](unraisable)


_HOOK_BEFORE = [sys.unraisablehook]


def shield_imports() -> None:
    """Install the handlers that keep Ctrl-C out of imports and out of places where it would
    be lost (main thread only)."""
    if sys.unraisablehook is not _on_unraisable:
        _HOOK_BEFORE[0] = sys.unraisablehook
        sys.unraisablehook = _on_unraisable
    signal.signal(signal.SIGALRM, _on_alarm)
    signal.signal(signal.SIGINT, _on_sigint)


def _import_quietly():
    """Import the command line with Ctrl-C still held back, then install the handlers that
    keep it out of later imports.  Returns ``main`` and whether Ctrl-C came."""
    try:
        from .cli.main import main  # which selects matplotlib's Agg backend
    finally:
        if not _IGNORED:
            shield_imports()
    return main, bool(_PENDING)


def run() -> None:
    """Entry point of the console script and of ``python -m dobadrc``."""
    _interrupt.END_PROCESS = True
    try:
        main, interrupted = _import_quietly()
        if interrupted:
            raise KeyboardInterrupt
        code = main()
        if _DEFERRED or _interrupt.pending():  # Ctrl-C came during an import at the very
            raise KeyboardInterrupt  # end, or one raised was lost on the way: it still counts
        sys.stdout.flush()
    except KeyboardInterrupt:
        code = _interrupt.report_interrupt()  # ends the process
    except BrokenPipeError:
        # the reader went away: stop quietly, as command-line tools do (status of SIGPIPE)
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        code = 141
    finally:
        if not _IGNORED:
            signal.setitimer(signal.ITIMER_REAL, 0.0)  # no deferred Ctrl-C at exit
            _DEFERRED.clear()
    sys.exit(code)
