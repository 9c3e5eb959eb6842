"""Output folders shared by every command that writes one: a lock, so two runs never write
into one folder at once, and the removal of what an interrupted (even SIGKILLed) earlier run
left behind.

The lock is ``fcntl.flock`` on ``DIR/.dobadrc.lock``: the kernel releases it when the process
ends, however it ends, so a killed run never blocks the next one.
"""

from __future__ import annotations

import contextlib
import glob
import os
import shutil

__all__ = ["LOCK_NAME", "locked_output"]

LOCK_NAME = ".dobadrc.lock"


@contextlib.contextmanager
def locked_output(out_dir: str, stale=()):
    """Create ``out_dir`` if needed and hold its lock for the ``with`` block.

    Raises ``ValueError`` (one line) if the folder cannot be created or another dobadrc run
    holds it.  Once locked, leftovers of interrupted runs (``.partial-*`` folders,
    ``*.partial`` files, ``.tmp-*`` files) are removed, and so are the files named in
    ``stale`` (this run's outputs of an earlier run, which must not sit beside new partial
    results).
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
        for path in glob.glob(os.path.join(out_dir, ".partial-*")):
            shutil.rmtree(path, ignore_errors=True)
        leftovers = glob.glob(os.path.join(out_dir, "*.partial"))
        leftovers += glob.glob(os.path.join(out_dir, ".tmp-*"))
        leftovers += [os.path.join(out_dir, n) for n in stale]
        for path in leftovers:
            if os.path.isfile(path):
                os.remove(path)
        yield out_dir
    finally:
        os.close(fd)  # releases the lock
