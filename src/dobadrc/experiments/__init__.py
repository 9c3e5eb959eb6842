"""Experiments: the paper's reproduction (section III) end to end."""

from .reproduce import reproduce

__all__ = ["reproduce"]
