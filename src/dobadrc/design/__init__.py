"""Controller design: tuning polynomials, ROESO-ADRC, the disturbance observer and DOB+ADRC.

Nothing here knows about plants or simulation: every design is a named linear system with
inputs ``(e, u_applied)``.
"""

from .discrete import (
    DISCRETIZATIONS,
    DiscreteController,
    DiscreteSystem,
    chain_zoh,
    direct_design,
    discretize,
    discretize_controller,
)
from .dob import DOBADRC, DisturbanceObserver, compose_dob_adrc
from .linear import LinearSystem, Polynomial
from .polynomials import (
    Tuning,
    bandwidth_polynomial,
    hurwitz_polynomial,
    polynomial_from_poles,
    tuning_from_bandwidth,
)
from .roeso import ROESOADRC, ReducedOrderESO, roeso_matrices

SCHEMES = {"roeso_adrc": ROESOADRC, "dob_adrc": DOBADRC}


def make_controller(scheme: str, n: int, beta: float, tuning: Tuning):
    """Build a controller by scheme name (``"roeso_adrc"`` or ``"dob_adrc"``)."""
    try:
        cls = SCHEMES[scheme]
    except KeyError:
        raise ValueError(f"scheme must be one of {', '.join(SCHEMES)} (got {scheme!r})") from None
    return cls(n, beta, tuning)


__all__ = [
    "DISCRETIZATIONS",
    "DOBADRC",
    "DiscreteController",
    "DiscreteSystem",
    "chain_zoh",
    "compose_dob_adrc",
    "direct_design",
    "discretize",
    "discretize_controller",
    "DisturbanceObserver",
    "LinearSystem",
    "Polynomial",
    "ROESOADRC",
    "ReducedOrderESO",
    "SCHEMES",
    "Tuning",
    "bandwidth_polynomial",
    "hurwitz_polynomial",
    "make_controller",
    "polynomial_from_poles",
    "roeso_matrices",
    "tuning_from_bandwidth",
]
