"""The loop model that the engine and the analyses share: channels and scenarios, the run
packed as named arrays, the closed loop's right-hand side, the size budget, and the loop
linearised at an operating point (stability).

Nothing here integrates: the engine (:mod:`dobadrc.simulation`) and the linear analyses
(:mod:`dobadrc.analysis`) stand on this package, never the other way round.
"""

from .arrays import RunSetup, build
from .budget import allow_large
from .scenario import Channel, Scenario, SolverSettings

__all__ = ["Channel", "RunSetup", "Scenario", "SolverSettings", "allow_large", "build"]
