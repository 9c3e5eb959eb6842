"""The paper's experiment on the flexible crane (section III): its scenario, runs,
``reproduce`` and the sampled-data study, all on the generic engine."""

from .runs import SCHEME_LABELS, SCHEMES, crane_record, simulate_crane
from .scenario import ChannelTuning, CraneScenario, nominal_model
from .scenario_file import load_scenario

__all__ = [
    "SCHEME_LABELS",
    "SCHEMES",
    "ChannelTuning",
    "CraneScenario",
    "crane_record",
    "load_scenario",
    "nominal_model",
    "simulate_crane",
]
