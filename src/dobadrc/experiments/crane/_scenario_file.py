"""The crane scenario's TOML file: the fields it may set, and reading it into a
:class:`~dobadrc.experiments.crane.CraneScenario` with errors that name the field."""

from __future__ import annotations

import math
from dataclasses import asdict, fields, replace

from ..._toml import read_toml
from ...loop import SolverSettings
from ...plants.crane import PARAM_NAMES
from ._scenario import ChannelTuning, CraneScenario

__all__ = ["file_fields", "load_scenario", "scenario_from_dict"]


def file_fields() -> list:
    """The fields a scenario file may set (every field with a ``doc``), in class order."""
    return [f for f in fields(CraneScenario) if "doc" in f.metadata]


_TOP = {f.name for f in file_fields()} - {"crane", "nominal", "solver", "y1", "y2"}


def scenario_from_dict(data: dict, base: CraneScenario | None = None) -> CraneScenario:
    """Build a scenario from a (TOML-shaped) dict, naming any bad or unknown field."""
    base = base or CraneScenario()
    if not isinstance(data, dict):
        raise ValueError("scenario must be a table of settings")
    changes = {}
    for key, value in data.items():
        if key in ("y1", "y2"):
            changes[key] = _sub(key, value, ChannelTuning, asdict(getattr(base, key)))
        elif key == "solver":
            changes[key] = _sub(key, value, SolverSettings, asdict(base.solver))
        elif key in ("crane", "nominal"):
            if not isinstance(value, dict):
                raise ValueError(f"scenario field {key}: must be a table of crane parameters")
            unknown = set(value) - set(PARAM_NAMES)
            if unknown:
                raise ValueError(
                    f"scenario field {key}.{sorted(unknown)[0]}: unknown crane "
                    f"parameter (known: {', '.join(PARAM_NAMES)})"
                )
            try:
                changes[key] = getattr(base, key).replace(**value)
            except ValueError as exc:
                raise ValueError(f"scenario field {key}: {exc}") from None
        elif key in _TOP:
            listy = key in (
                "target",
                "sine_amplitude",
                "voltage_limit",
                "rate_limit",
            ) and isinstance(value, list)
            changes[key] = tuple(value) if listy else value
        else:
            raise ValueError(
                f"scenario field {key}: unknown setting "
                f"(known: {', '.join(sorted(_TOP | {'y1', 'y2', 'crane', 'nominal', 'solver'}))})"
            )
    return replace(base, **changes)


def _sub(key, value, cls, defaults):
    if not isinstance(value, dict):
        raise ValueError(f"scenario field {key}: must be a table")
    names = {f.name for f in fields(cls)}
    for k, v in value.items():
        if k not in names:
            raise ValueError(
                f"scenario field {key}.{k}: unknown (known: {', '.join(sorted(names))})"
            )
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ValueError(f"scenario field {key}.{k}: must be a finite number (got {v!r})")
    return cls(**{**defaults, **value})


def load_scenario(path: str) -> CraneScenario:
    """Read a scenario TOML file (see module docstring); errors name the field or the line."""
    return scenario_from_dict(read_toml(path))
