"""Output folders shared by every command that writes one: a lock, so two runs never write
into one folder at once, and the removal of what an interrupted (even SIGKILLed) earlier run
left behind.

The lock is ``fcntl.flock`` on ``DIR/.dobadrc.lock``: the kernel releases it when the process
ends, however it ends, so a killed run never blocks the next one.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile

from ._files import check_target, remove_leftovers, temp_prefix

__all__ = ["LOCK_NAME", "locked_output", "output_folder"]

LOCK_NAME = ".dobadrc.lock"


@contextlib.contextmanager
def locked_output(out_dir: str, stale=()):
    """Create ``out_dir`` if needed and hold its lock for the ``with`` block.

    Raises ``ValueError`` (one line) if the folder cannot be created or another dobadrc run
    holds it.  Once locked, the temporary files and folders of dobadrc runs that have ended
    are removed (:func:`dobadrc._files.remove_leftovers`: only names with dobadrc's mark),
    and so are the files named in ``stale`` (this run's outputs of an earlier run, which
    must not sit beside new partial results), each checked first
    (:func:`dobadrc._files.check_target`: an input of the command, a store, a link or a FIFO
    there is refused, not removed).
    """
    import fcntl

    try:
        os.makedirs(out_dir, exist_ok=True)
        fd = os.open(os.path.join(out_dir, LOCK_NAME), os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as exc:
        raise ValueError(f"cannot write to output folder {out_dir}: {exc.strerror}") from None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 32, 0).decode(errors="replace").strip() or "?"
            raise ValueError(
                f"output folder {out_dir} is in use by another dobadrc run (pid {holder}); "
                "wait for it or choose another --out"
            ) from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        remove_leftovers(out_dir)  # only dobadrc's own, of processes that have ended
        for name in stale:
            path = os.path.join(out_dir, name)
            check_target(path)  # never an input, a store, a link or a FIFO
            if os.path.isfile(path):
                os.remove(path)
        yield out_dir
    finally:
        os.close(fd)  # releases the lock


@contextlib.contextmanager
def output_folder(out_dir: str, names):
    """Yield a partial folder inside ``out_dir``; on success move ``names`` from it into
    ``out_dir`` (removing any of them an earlier run left that this run did not write).

    The folder is locked for the run (a second run into it is refused) and the partial
    folder (``.dobadrc-partial-<pid>-...``) is removed in every case, so an interrupted run
    never leaves half a result, nor stale files beside new ones.
    """
    with locked_output(out_dir):
        for name in names:
            check_target(os.path.join(out_dir, name))  # before any work: refused up front
        try:
            tmp = tempfile.mkdtemp(prefix=temp_prefix("partial"), dir=out_dir)
        except OSError as exc:
            raise ValueError(f"cannot write to output folder {out_dir}: {exc.strerror}") from None
        try:
            yield tmp
            for name in names:
                src = os.path.join(tmp, name)
                dst = os.path.join(out_dir, name)
                if os.path.exists(src):
                    os.replace(src, dst)
                elif os.path.isfile(dst):
                    os.remove(dst)  # a stale file from an earlier run
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
