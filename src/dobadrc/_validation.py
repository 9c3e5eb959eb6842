"""Input checks shared by every public constructor.

Each check raises :class:`ValueError` whose message names the parameter and its allowed range,
so that a user (and the CLI, which prints the message on one line) knows what to change.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

__all__ = ["MAX_ORDER", "check_order", "check_positive", "check_open_unit", "check_finite",
           "check_nonzero"]  # fmt: skip


def check_finite(value, name: str) -> np.ndarray:
    """Return ``value`` as a float array, raising if any entry is NaN or infinite."""
    arr = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite (got {value!r}); NaN and inf are not allowed")
    return arr


#: the highest order whose design polynomials (coefficients up to ~w^n) evaluate in double
MAX_ORDER = 20


def check_order(n, name: str = "n") -> int:
    """Plant order: an integer in ``1..MAX_ORDER`` (a float with integral value is
    accepted; 2.9 is not)."""
    if isinstance(n, bool) or not isinstance(n, numbers.Real):
        raise ValueError(f"{name} must be an integer >= 1 (got {n!r})")
    if not math.isfinite(float(n)) or float(n) != int(n) or int(n) < 1:
        raise ValueError(f"{name} must be an integer >= 1 (got {n!r})")
    if int(n) > MAX_ORDER:
        raise ValueError(f"{name} must be <= {MAX_ORDER} (got {n!r}): the design polynomials "
                         "of higher orders cannot be evaluated in double precision")  # fmt: skip
    return int(n)


def check_positive(x, name: str) -> float:
    """A finite real number > 0."""
    if isinstance(x, bool) or not isinstance(x, numbers.Real) or not math.isfinite(float(x)):
        raise ValueError(f"{name} must be a finite number > 0 (got {x!r})")
    if float(x) <= 0:
        raise ValueError(f"{name} must be > 0 (got {x!r})")
    return float(x)


def check_open_unit(x, name: str) -> float:
    """A finite real number in the open interval (0, 1)."""
    if isinstance(x, bool) or not isinstance(x, numbers.Real) or not math.isfinite(float(x)):
        raise ValueError(f"{name} must be a finite number in (0, 1) (got {x!r})")
    if not 0.0 < float(x) < 1.0:
        raise ValueError(f"{name} must be in the open interval (0, 1) (got {x!r})")
    return float(x)


def check_nonzero(x, name: str) -> float:
    """A finite real number different from 0."""
    if isinstance(x, bool) or not isinstance(x, numbers.Real) or not math.isfinite(float(x)):
        raise ValueError(f"{name} must be a finite nonzero number (got {x!r})")
    if float(x) == 0.0:
        raise ValueError(f"{name} must be nonzero (got {x!r})")
    return float(x)
