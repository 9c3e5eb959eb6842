"""Plants: the :class:`Plant` type every engine runs, its constructors, and the built-in
library (the paper's crane with its DC motors in :mod:`dobadrc.plants.crane`, a pendulum, a
DC motor, a two-mass drive and the integrator chain).  Plants know nothing of controllers or
engines."""

from .base import Plant, PlantCompileWarning, PlantError
from .crane import crane_plant
from .library import BUILTIN, chain, dc_motor, pendulum, two_mass
from .lti import lti_matrices

BUILTIN = {**BUILTIN, "crane": crane_plant}

__all__ = [
    "BUILTIN",
    "Plant",
    "PlantCompileWarning",
    "PlantError",
    "chain",
    "crane_plant",
    "dc_motor",
    "lti_matrices",
    "pendulum",
    "two_mass",
]
