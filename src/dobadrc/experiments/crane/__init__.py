"""The paper's experiment on the flexible crane (section III): its scenario, runs,
``reproduce`` and the sampled-data study, all on the generic engine."""

from ._as_config import crane_config
from ._fig5 import fig5_comparison, fig5_paragraph, plot_robustness
from ._from_config import crane_scenario_from_config
from ._report import report_text
from ._reproduce import crane_sweep, reproduce
from ._runs import SCHEME_LABELS, SCHEMES, crane_record, end_effector_error, simulate_crane
from ._sampled_study import (
    STUDY_TS,
    instability_onset,
    plot_sampled_study,
    sampled_study,
    study_table,
)
from ._scenario import ChannelTuning, CraneScenario, nominal_model
from ._scenario_file import load_scenario, scenario_from_dict

__all__ = [
    "ChannelTuning",
    "crane_config",
    "crane_record",
    "crane_scenario_from_config",
    "crane_sweep",
    "CraneScenario",
    "end_effector_error",
    "fig5_comparison",
    "fig5_paragraph",
    "instability_onset",
    "load_scenario",
    "nominal_model",
    "plot_robustness",
    "plot_sampled_study",
    "report_text",
    "reproduce",
    "sampled_study",
    "scenario_from_dict",
    "SCHEME_LABELS",
    "SCHEMES",
    "simulate_crane",
    "study_table",
    "STUDY_TS",
]
