"""The complete configuration of a run: the file as it was read, with every value the parser
took from a default written out and a plant file named by its absolute path, so that running
the result anywhere is the same run (``dobadrc run`` writes it as ``DIR/config.toml`` and into
``DIR/summary.json``)."""

from __future__ import annotations

import dataclasses
import os

from .._toml import read_toml
from ._schema import table

__all__ = ["resolved_config"]


def _plain(value):
    """A TOML-writable form of a channel's or solver's value (tuples as lists, a table such as
    the noise as its fields that are set)."""
    if dataclasses.is_dataclass(value):
        fields = ((f.name, getattr(value, f.name)) for f in dataclasses.fields(value))
        return {k: _plain(v) for k, v in fields if v is not None}
    if isinstance(value, tuple):
        return [_plain(v) for v in value]
    if hasattr(value, "item"):  # a numpy scalar
        return value.item()
    return value


def resolved_config(path: str, scenario) -> dict:
    """The config at ``path`` completed with what ``scenario`` (read from it, perhaps with
    ``--scheme`` applied) holds: every channel key the :class:`~dobadrc.Channel` carries,
    every solver setting, the horizon and name."""
    data = read_toml(path)
    plant = data.get("plant", {})
    if "file" in plant:
        base = os.path.dirname(os.path.abspath(path))
        plant["file"] = os.path.normpath(os.path.join(base, plant["file"]))
    data["t_final"] = scenario.t_final
    data["name"] = scenario.name
    for d, ch in zip(data["channel"], scenario.channels, strict=True):
        for key in table("channel").keys:
            if key.name in ("reference", "wn", "zeta", "eps", "wc", "wo", "beta", "order"):
                continue  # as the file gave them (a tuning is read from one of two forms)
            value = getattr(ch, key.name, None)
            if value is not None:
                d[key.name] = _plain(value)
    solver = data.setdefault("solver", {})
    for key in table("solver").keys:
        value = getattr(scenario.solver, key.name, None)
        if value is not None:
            solver[key.name] = _plain(value)
    return data
