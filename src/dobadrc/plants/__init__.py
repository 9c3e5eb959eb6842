"""Plants: the :class:`Plant` type every engine runs, its constructors, and the built-in
library (the paper's crane with its DC motors in :mod:`dobadrc.plants.crane`, a pendulum, a
DC motor, a two-mass drive and the integrator chain).  Plants know nothing of controllers or
engines."""

from ._base import Plant, PlantCompileWarning, PlantError, as_pointer, kernel_signature
from ._library import BUILTIN, chain, dc_motor, pendulum, two_mass
from ._lti import lti_matrices, lti_plant
from .crane import crane_plant

BUILTIN = {**BUILTIN, "crane": crane_plant}

__all__ = [
    "as_pointer",
    "BUILTIN",
    "chain",
    "crane_plant",
    "dc_motor",
    "kernel_signature",
    "lti_matrices",
    "lti_plant",
    "pendulum",
    "Plant",
    "PlantCompileWarning",
    "PlantError",
    "two_mass",
]
