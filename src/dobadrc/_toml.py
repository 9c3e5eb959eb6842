"""Reading TOML files with errors that name the file and say what is wrong (one line)."""

from __future__ import annotations

import tomllib

__all__ = ["read_toml"]


def read_toml(path: str) -> dict:
    """The parsed file; ``ValueError`` if it is missing, unreadable or not valid TOML."""
    try:
        with open(path, "rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        raise ValueError(f"config file {path} not found") from None
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"config file {path} is not valid TOML: {exc}") from None
    except OSError as exc:
        raise ValueError(f"cannot read config file {path}: {exc.strerror}") from None
