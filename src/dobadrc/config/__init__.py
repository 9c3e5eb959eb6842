"""The TOML configuration of a closed loop: its schema (every table and key, with units and
defaults) and the one parser that every command reads it with."""

from ._parser import load_config, scenario_from_config
from ._presets import preset_names, preset_path, preset_text
from ._resolve import resolved_config
from ._schema import config_tables

__all__ = [
    "config_tables",
    "load_config",
    "preset_names",
    "preset_path",
    "preset_text",
    "resolved_config",
    "scenario_from_config",
]
