"""Shared pieces of the command-line interface: the one-line error, parsers of lists and
ranges, atomic writes."""

from __future__ import annotations

import argparse

__all__ = ["UsageError", "Parser", "float_list", "pair", "write_text", "save_figure", "csv_text"]


class UsageError(Exception):
    """A user error to report in one line with exit status 2."""


class Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line (exit 2)."""

    def error(self, message):  # one line, exit 2 (argparse prints usage + message)
        raise UsageError(f"{self.prog}: {message}")


def float_list(text: str) -> list[float]:
    """Comma-separated numbers."""
    try:
        vals = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected comma-separated numbers, got {text!r}"
        ) from None
    if not vals:
        raise argparse.ArgumentTypeError("expected at least one number")
    return vals


def pair(text: str) -> list[float]:
    """Two comma-separated numbers."""
    vals = float_list(text)
    if len(vals) != 2:
        raise argparse.ArgumentTypeError(f"expected two numbers E1,E2 (got {text!r})")
    return vals


def csv_text(columns, rows) -> str:
    """CSV text from column names and rows of numbers/strings."""
    lines = [",".join(columns)]
    for row in rows:
        lines.append(",".join(fmt(v) for v in row))
    return "\n".join(lines) + "\n"


def fmt(v) -> str:
    if isinstance(v, str):
        return v
    if isinstance(v, bool):
        return "true" if v else "false"
    return repr(float(v))


def write_text(path: str, text: str) -> None:
    """Write atomically (temporary file then rename) so no half-written file is left."""
    import os
    import tempfile

    directory = os.path.dirname(os.path.abspath(path))
    try:
        fd, tmp = tempfile.mkstemp(dir=directory, prefix=".tmp-")
    except OSError as exc:
        raise UsageError(f"cannot write {path}: {exc.strerror}") from None
    with os.fdopen(fd, "w") as fh:
        fh.write(text)
    os.replace(tmp, path)


def save_figure(fig, path: str) -> None:
    """Save a matplotlib figure as PNG (one-line error if the path is not writable)."""
    import matplotlib.pyplot as plt

    try:
        fig.savefig(path, dpi=120)
    except OSError as exc:
        raise UsageError(f"cannot write {path}: {exc.strerror}") from None
    finally:
        plt.close(fig)
