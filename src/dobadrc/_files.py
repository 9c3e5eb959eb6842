"""Every file dobadrc writes goes through here: atomic writes, the temporary names that
carry dobadrc's mark, and the checks that keep a writer off what it must not touch.

A writer never replaces an input of the same command (the config, the plant file, the
store read), a dobadrc result store, or anything that is not a regular file (a symbolic
link, a FIFO, a device node); it says so in one line instead.  Temporary files and folders
are named ``.dobadrc-<kind>-<pid>-<random>``: the cleanup of an output folder removes only
those whose process has ended (a concurrent command's temporary file is left alone), never
a file dobadrc did not make.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import stat
import tempfile

__all__ = [
    "atomic_write",
    "check_target",
    "csv_text",
    "inputs",
    "protect",
    "remove_leftovers",
    "save_figure",
    "temp_prefix",
    "write_text",
]  # fmt: skip

#: the start of the name of every temporary file or folder dobadrc makes
MARK = ".dobadrc-"
_SQLITE = b"SQLite format 3\x00"

#: real paths of the running command's inputs (a stack: one list per command)
_INPUTS: list[set] = []


@contextlib.contextmanager
def inputs(paths=()):
    """Within the block, ``paths`` (and whatever :func:`protect` adds) are inputs that no
    writer may replace."""
    _INPUTS.append({os.path.realpath(p) for p in paths if p})
    try:
        yield
    finally:
        _INPUTS.pop()


def protect(path) -> None:
    """Mark ``path`` as an input of the running command (no-op outside :func:`inputs`)."""
    if _INPUTS and path:
        _INPUTS[-1].add(os.path.realpath(path))


def _is_store(path: str) -> bool:
    try:
        with open(path, "rb") as fh:
            return fh.read(16) == _SQLITE
    except OSError:
        return False


def check_target(path: str, store_ok: bool = False) -> None:
    """Raise ``ValueError`` (one line) unless ``path`` may be written: absent, or a regular
    file that is neither an input of the running command nor a result store (``store_ok``:
    the caller is the store itself)."""
    if os.path.islink(path):
        raise ValueError(f"{path} is a symbolic link: dobadrc writes only regular files "
                         "(give the path it points to, or another name)")  # fmt: skip
    real = os.path.realpath(path)
    if any(real in s for s in _INPUTS):
        raise ValueError(f"{path} is an input of this command: it is not overwritten "
                         "(choose another output path)")  # fmt: skip
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return
    if stat.S_ISDIR(st.st_mode):
        raise ValueError(f"{path} is a directory; give a file name")
    if not stat.S_ISREG(st.st_mode):
        raise ValueError(f"{path} is not a regular file (a FIFO, socket or device): it is "
                         "not overwritten")  # fmt: skip
    if not store_ok and _is_store(path):
        raise ValueError(f"{path} is a dobadrc result store: it is not overwritten "
                         "(choose another output path)")  # fmt: skip


def temp_prefix(kind: str) -> str:
    """``.dobadrc-<kind>-<pid>-``: the prefix of this process's temporary names."""
    return f"{MARK}{kind}-{os.getpid()}-"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process: alive
        return True
    return True


def remove_leftovers(folder: str) -> None:
    """Remove the temporary files and folders that dobadrc processes which have ended left
    in ``folder`` (names ``.dobadrc-<kind>-<pid>-...`` with ``pid`` not running)."""
    try:
        names = os.listdir(folder)
    except OSError:
        return
    for name in names:
        if not name.startswith(MARK):
            continue
        try:
            pid = int(name[len(MARK) :].split("-")[1])
        except (IndexError, ValueError):
            continue
        if pid == os.getpid() or _alive(pid):
            continue
        path = os.path.join(folder, name)
        if os.path.isdir(path) and not os.path.islink(path):
            shutil.rmtree(path, ignore_errors=True)
        elif os.path.isfile(path) or os.path.islink(path):
            with contextlib.suppress(OSError):
                os.remove(path)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write(path: str, write) -> None:
    """Write ``path`` through a temporary file in its folder, then rename it into place.

    ``write(tmp_path)`` produces the content.  :func:`check_target` first (a link, a FIFO,
    an input or a store is refused with ``ValueError``).  The file gets the permissions a
    plain ``open(path, "w")`` would (0666 less the umask); the temporary file is removed
    whatever happens, and the temporary files of dobadrc processes that have ended are
    cleaned from the folder first.  Raises :class:`OSError` when the folder cannot be
    written.
    """
    check_target(path)
    directory = os.path.dirname(os.path.abspath(path))
    remove_leftovers(directory)  # what a killed dobadrc writer left here
    fd, tmp = tempfile.mkstemp(dir=directory, prefix=temp_prefix("tmp"))
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def csv_text(columns, rows) -> str:
    """CSV text from column names and rows of numbers/strings (``dobadrc._csv``; NaN as an
    empty cell: a value that does not exist, such as a sampled response above Nyquist)."""
    from . import _csv

    return _csv.table(columns, rows, nan="")


def _atomic_write(path: str, write) -> None:
    """:func:`atomic_write`, with a directory or an unwritable folder refused in one line
    (``ValueError``)."""
    if os.path.isdir(path):
        raise ValueError(f"{path} is a directory; give a file name (e.g. {path}/out.png)")
    try:
        atomic_write(path, write)
    except OSError as exc:
        raise ValueError(f"cannot write {path}: {exc.strerror}") from None


def write_text(path: str, text: str) -> None:
    """Write a text file atomically (see :func:`_atomic_write`)."""

    def write(tmp):
        with open(tmp, "w") as fh:
            fh.write(text)

    _atomic_write(path, write)


def save_figure(fig, path: str) -> None:
    """Save a figure as PNG to exactly ``path`` (no extension appended), atomically."""
    import matplotlib.pyplot as plt

    try:
        _atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=120, format="png"))
    finally:
        plt.close(fig)
