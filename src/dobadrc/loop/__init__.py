"""The loop model that the engine and the analyses share: channels and scenarios, the run
packed as named arrays, the closed loop's right-hand side, the size budget, and the loop
linearised at an operating point (stability).

Nothing here integrates: the engine (:mod:`dobadrc.simulation`) and the linear analyses
(:mod:`dobadrc.analysis`) stand on this package, never the other way round.
"""

from ._arrays import RunSetup, build
from ._budget import allow_large
from ._groups import ChannelGroup
from ._scenario import Channel, Scenario
from ._solver import SolverSettings
from ._stability import (
    holding_rest,
    linearised_loop,
    operating_point,
    operating_point_summary,
    spectral_abscissa,
)

__all__ = [
    "allow_large",
    "build",
    "Channel",
    "ChannelGroup",
    "holding_rest",
    "linearised_loop",
    "operating_point",
    "operating_point_summary",
    "RunSetup",
    "Scenario",
    "SolverSettings",
    "spectral_abscissa",
]
