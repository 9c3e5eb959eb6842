"""``python -m dobadrc``: same as the ``dobadrc`` console script.

Ctrl-C is held back from this module's first statement, as :mod:`dobadrc._entry` does from
its own: under load an interrupt 25 ms after start landed on the import of ``_entry`` below,
before it could hold anything back, and ended in a traceback (seen in the full suite).
"""

import _signal

_HELD = []
if __name__ == "__main__" and _signal.getsignal(_signal.SIGINT) != _signal.SIG_IGN:
    _signal.signal(_signal.SIGINT, lambda signum, frame: _HELD.append(signum))

from ._entry import _PENDING, run  # noqa: E402 - after the handler, on purpose

_PENDING.extend(_HELD)  # an interrupt held here counts as one held by _entry

if __name__ == "__main__":  # not when a spawned process (a Dask worker) re-imports this module
    run()
