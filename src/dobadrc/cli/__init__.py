"""The ``dobadrc`` command line (``main``); one module per command."""

from .common import UsageError
from .main import build_parser, main

__all__ = ["UsageError", "build_parser", "main"]
