"""The types of the configuration schema (:mod:`dobadrc.config._schema`): a key, a table,
the markers of a required key and of a described default, and the readers of a default from
the library type that owns it."""

from __future__ import annotations

import dataclasses
import inspect
from dataclasses import dataclass

__all__ = ["REQUIRED", "ConfigKey", "ConfigTable", "Note"]


class _Required:
    def __repr__(self):
        return "required"


#: the default of a key that must be given
REQUIRED = _Required()


class Note(str):
    """A default that is described, not a value (``Note("the plant's")``)."""


@dataclass(frozen=True)
class ConfigKey:
    """One key: ``name``, its ``type`` (as the error messages word it), ``default``
    (:data:`REQUIRED`, ``None`` for "absent", or a value) and ``doc`` (meaning and units)."""

    name: str
    type: str
    doc: str
    default: object = None


@dataclass(frozen=True)
class ConfigTable:
    """One TOML table (``path``, e.g. ``"[[channel]]"``), when it applies, and its keys."""

    id: str
    path: str
    doc: str
    keys: tuple

    def names(self) -> set:
        """The accepted key names."""
        return {k.name for k in self.keys}

    def default(self, name: str):
        """The default of key ``name``."""
        return next(k.default for k in self.keys if k.name == name)


def _field(cls, name):
    """The default of dataclass field ``name`` of ``cls``."""
    f = next(f for f in dataclasses.fields(cls) if f.name == name)
    if f.default is not dataclasses.MISSING:
        return f.default
    if f.default_factory is not dataclasses.MISSING:
        return f.default_factory()
    return REQUIRED


def _arg(cls, name):
    """The default of constructor argument ``name`` of ``cls``."""
    d = inspect.signature(cls).parameters[name].default
    return REQUIRED if d is inspect.Parameter.empty else d


_KIND = "selects this table's variant"

#: the signal names a Python or an expression-LTI plant may give
_SIGNAL_NAMES = (
    ConfigKey("states", "list of names", "names of x, in order (plots, CSV)", Note("x0, x1, ...")),
    ConfigKey("inputs", "list of names", "names of u, in order", Note("u0, u1, ...")),
    ConfigKey("outputs", "list of names", "names of y, in order", Note("y0, y1, ...")),
)

_NAME = ConfigKey("name", "string", "label of the plant in results", None)
