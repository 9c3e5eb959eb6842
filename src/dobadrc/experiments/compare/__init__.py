"""The comparison study: ROESO-ADRC, DOB+ADRC, LESO-ADRC and PID on the crane and the
built-in plants (``dobadrc compare``)."""

from ._cases import CASES, CompareCase, case_by_name
from ._report import LABELS, run_compare
from ._study import (
    COLUMNS,
    CompareSettings,
    Variant,
    beta_interval,
    compare,
    settings_from_config,
    variants,
)

__all__ = [
    "CASES",
    "COLUMNS",
    "CompareCase",
    "CompareSettings",
    "LABELS",
    "Variant",
    "beta_interval",
    "case_by_name",
    "compare",
    "run_compare",
    "settings_from_config",
    "variants",
]
