"""Analysis: closed loops on the nominal chain, frequency responses, loop margins and
beta-scale stability intervals."""

from .frequency import (
    SENSITIVITY_LABELS,
    FrequencyResponse,
    disturbance_sensitivities,
    fig2,
    frequency_grid,
)
from .intervals import beta_interval, gain_interval
from .loops import integrator_chain, nominal_loop
from .margins import LoopGain, LoopMargins, loop_gain, loop_margins
from .sampled import max_stable_sample_time, sampled_loop, spectral_radius

__all__ = [
    "FrequencyResponse",
    "LoopGain",
    "LoopMargins",
    "SENSITIVITY_LABELS",
    "beta_interval",
    "disturbance_sensitivities",
    "fig2",
    "frequency_grid",
    "gain_interval",
    "integrator_chain",
    "loop_gain",
    "loop_margins",
    "nominal_loop",
    "max_stable_sample_time",
    "sampled_loop",
    "spectral_radius",
]
