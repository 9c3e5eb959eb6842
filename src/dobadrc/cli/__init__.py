"""The ``dobadrc`` command line (``main``); one module per command."""

from ._common import UsageError
from ._main import build_parser, main

__all__ = ["UsageError", "build_parser", "main"]
