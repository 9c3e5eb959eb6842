"""The version of dobadrc (read by the package, its cache keys and its stores)."""

__version__ = "0.3.0"
