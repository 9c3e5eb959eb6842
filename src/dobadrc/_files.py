"""Atomic file writes shared by the command line and the C export."""

from __future__ import annotations

import os
import tempfile

__all__ = ["atomic_write"]


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write(path: str, write) -> None:
    """Write ``path`` through a temporary file in its folder, then rename it into place.

    ``write(tmp_path)`` produces the content.  The file gets the permissions a plain
    ``open(path, "w")`` would (0666 less the umask); the temporary file is removed whatever
    happens.  Raises :class:`OSError` when the folder cannot be written.
    """
    directory = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(dir=directory, prefix=".tmp-")
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
