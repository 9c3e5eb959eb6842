"""Configs shipped with dobadrc (``dobadrc config show NAME``): ``crane``, the paper's
experiment (Section III) in the format every command reads.

A preset is a plain TOML file in ``dobadrc/config/presets/``; :func:`preset_path` gives the
file, ``dobadrc config show crane > crane.toml`` a copy to edit.
"""

from __future__ import annotations

import pathlib

__all__ = ["preset_names", "preset_path", "preset_text"]

_FOLDER = pathlib.Path(__file__).with_name("presets")


def preset_names() -> tuple:
    """The names of the shipped presets, sorted."""
    return tuple(sorted(p.stem for p in _FOLDER.glob("*.toml")))


def preset_path(name: str) -> pathlib.Path:
    """The file of preset ``name`` (``ValueError`` naming the known ones otherwise)."""
    if name not in preset_names():
        raise ValueError(f"unknown preset {name!r} (known: {', '.join(preset_names())})")
    return _FOLDER / f"{name}.toml"


def preset_text(name: str) -> str:
    """The TOML text of preset ``name``."""
    return preset_path(name).read_text()
