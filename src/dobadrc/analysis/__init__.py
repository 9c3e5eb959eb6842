"""Analysis: closed loops on the nominal chain, frequency responses, loop margins and
beta-scale stability intervals."""

from ._frequency import (
    SENSITIVITY_LABELS,
    FrequencyResponse,
    disturbance_sensitivities,
    fig2,
    frequency_grid,
)
from ._intervals import beta_interval, gain_interval
from ._loop_figure import loop_figure
from ._loops import integrator_chain, nominal_loop
from ._margins import LoopGain, LoopMargins, chain_and_controller, loop_gain, loop_margins
from ._noise import NoiseTransfers, noise_figure, noise_transfers, rms_input
from ._sampled import (
    max_stable_sample_time,
    sampled_e_xi,
    sampled_loop,
    spectral_radius,
    stability_excess,
)

__all__ = [
    "beta_interval",
    "chain_and_controller",
    "disturbance_sensitivities",
    "fig2",
    "frequency_grid",
    "FrequencyResponse",
    "gain_interval",
    "integrator_chain",
    "loop_figure",
    "loop_gain",
    "loop_margins",
    "LoopGain",
    "LoopMargins",
    "max_stable_sample_time",
    "noise_figure",
    "noise_transfers",
    "NoiseTransfers",
    "nominal_loop",
    "rms_input",
    "sampled_e_xi",
    "sampled_loop",
    "SENSITIVITY_LABELS",
    "spectral_radius",
    "stability_excess",
]
