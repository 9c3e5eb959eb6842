"""The TOML configuration of a closed loop: its schema (every table and key, with units and
defaults) and the one parser that every command reads it with."""

from .parser import load_config, scenario_from_config
from .schema import config_tables

__all__ = ["config_tables", "load_config", "scenario_from_config"]
