"""Analysis: closed loops on the nominal chain and frequency responses."""

from .frequency import (
    SENSITIVITY_LABELS,
    FrequencyResponse,
    disturbance_sensitivities,
    fig2,
    frequency_grid,
)
from .loops import integrator_chain, nominal_loop
from .sampled import max_stable_sample_time, sampled_loop, spectral_radius

__all__ = [
    "FrequencyResponse",
    "SENSITIVITY_LABELS",
    "disturbance_sensitivities",
    "fig2",
    "frequency_grid",
    "integrator_chain",
    "nominal_loop",
    "max_stable_sample_time",
    "sampled_loop",
    "spectral_radius",
]
