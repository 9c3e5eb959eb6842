"""What Ctrl-C ends in: one line on stderr and status 130; in the console script, the process
ends right there.

numba and llvmlite are not safe against an exception raised between two of their steps: an
interrupt during compilation leaves their objects half built (llvmlite's
``PipelineTuningOptions`` without its C pointer, whose finaliser then fails: seen here), and a
CI run aborted after "dobadrc: interrupted" with ``free(): double free detected`` (status -6)
while the interpreter tore such objects down.  The interrupt's traceback holds them, so they are
finalised when the handler that reports it ends, and the rest at the interpreter's exit.  In the
console script (:mod:`dobadrc._entry` sets :data:`END_PROCESS`) :func:`report_interrupt` ends the
process inside the handler instead, with Python's streams flushed and ``os._exit``: every
``finally`` and ``with`` of the command has run as the interrupt unwound (the store, the
output folder's lock, a Dask cluster are closed), only the finalisers of what is still alive are
skipped.  A caller in Python (``dobadrc.cli.main([...])``) gets 130 back, as before.

An interrupt raised in Python code that C code called can also be dropped or turned into that
code's own error: seen here, matplotlib's Agg renderer reported one raised in a transform as
``ValueError: Invalid affine transformation matrix`` (the command said "dobadrc: error: ..." and
exited 2), and another vanished without a word (status 0).  So the console script remembers that
it raised one (:func:`mark_raised`) until it is reported: an error that ends the command after
it, or the command's normal end, is reported as the interrupt (status 130).  A handler that takes
Ctrl-C as its normal end (the app's server) says so with :func:`consumed`.
"""

import os
import sys

#: True in the console script: :func:`report_interrupt` ends the process instead of returning
END_PROCESS = False
_RAISED = [False]


def mark_raised() -> None:
    """The console script's signal handlers raise ``KeyboardInterrupt`` now."""
    _RAISED[0] = True


def consumed() -> None:
    """The interrupt raised was taken as a normal end (no report due)."""
    _RAISED[0] = False


def pending() -> bool:
    """Whether an interrupt was raised and not yet reported (it may have been lost on the
    way: see the module docstring)."""
    return _RAISED[0]


def end_process(code: int) -> None:
    """End the process with ``code`` now: flush Python's streams (what the command printed
    before the interrupt is kept), then ``os._exit`` (no finaliser, no ``atexit``)."""
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):  # a closed pipe or stream: nothing more to keep
            pass
    os._exit(code)


def report_interrupt() -> int:
    """Say "dobadrc: interrupted" on stderr; return 130, or in the console script end the
    process with it.  Call it inside the ``except`` that caught the interrupt, while its
    traceback is alive."""
    print("dobadrc: interrupted", file=sys.stderr)
    _RAISED[0] = False
    if END_PROCESS:
        end_process(130)
    return 130
