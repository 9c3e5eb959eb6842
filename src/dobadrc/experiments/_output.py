"""The one way an experiment writes its output folder: everything goes into a hidden partial
folder first and is moved into place only when the run has finished, so an interrupted run
never leaves half a result (nor stale files beside new ones)."""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile

from .._outdir import locked_output

__all__ = ["output_folder"]


@contextlib.contextmanager
def output_folder(out_dir: str, names):
    """Yield a partial folder inside ``out_dir``; on success move ``names`` from it into
    ``out_dir`` (removing any of them an earlier run left that this run did not write).

    The folder is locked for the run (a second run into it is refused) and the partial
    folder is removed in every case.
    """
    with locked_output(out_dir):  # one run per folder; an interrupted run's leftovers go
        try:
            tmp = tempfile.mkdtemp(prefix=".partial-", dir=out_dir)
        except OSError as exc:
            raise ValueError(f"cannot write to output folder {out_dir}: {exc.strerror}") from None
        try:
            yield tmp
            for name in names:
                src = os.path.join(tmp, name)
                dst = os.path.join(out_dir, name)
                if os.path.exists(src):
                    os.replace(src, dst)
                elif os.path.exists(dst):
                    os.remove(dst)  # a stale file from an earlier run
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
