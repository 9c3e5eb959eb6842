"""``python -m dobadrc`` and the ``dobadrc`` console script.  A Ctrl-C is recorded from this
module's first statement (``_signal`` is built in) until :mod:`dobadrc._console` takes over:
one in those milliseconds ended in a traceback under load."""

import _signal

_early = []


def _command() -> int:
    from dobadrc.cli._main import main  # loaded after Ctrl-C is handled: imports can be slow

    return main()


def console() -> None:
    """The ``dobadrc`` console script."""
    from dobadrc._console import run

    run(_command)


if __name__ == "__main__":  # not when a spawned process (a Dask worker) re-imports this
    if _signal.getsignal(_signal.SIGINT) is not _signal.SIG_IGN:
        _signal.signal(_signal.SIGINT, lambda signum, frame: _early.append(signum))
    from dobadrc._console import run

    run(_command, _early)
