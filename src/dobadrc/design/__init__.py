"""Controller design: tuning polynomials, ROESO-ADRC, the disturbance observer, DOB+ADRC and
the baselines (LESO-ADRC, PID).

Nothing here knows about plants or simulation: every design is a named linear system with
inputs ``(e, u_applied)``.
"""

import numpy as np

from ._describe import describe, format_description
from ._dob import DOBADRC, DisturbanceObserver, compose_dob_adrc
from ._gpi import GPIADRC, GPITuning
from ._leso import LESOADRC, LESOTuning
from ._linear import LinearSystem, Polynomial
from ._pid import PID
from ._polynomials import (
    Tuning,
    bandwidth_polynomial,
    hurwitz_polynomial,
    polynomial_from_poles,
    tuning_from_paper,
)
from ._roeso import ROESOADRC, ReducedOrderESO, roeso_matrices
from .discrete._controller import (
    DISCRETIZATIONS,
    DiscreteController,
    DiscreteSystem,
    chain_zoh,
    discretize,
)
from .discrete._direct import direct_design, discretize_controller

#: Every controller by scheme name; each class has ``from_paper(n, beta, wn, zeta, eps, eps_on)``.
SCHEMES = {"roeso_adrc": ROESOADRC, "dob_adrc": DOBADRC, "leso_adrc": LESOADRC, "pid": PID,
           "gpi_adrc": GPIADRC}  # fmt: skip


def _scheme_class(scheme: str):
    try:
        return SCHEMES[scheme]
    except (KeyError, TypeError):
        raise ValueError(f"scheme must be one of {', '.join(SCHEMES)} (got {scheme!r})") from None


def make_controller(scheme: str, n: int, beta: float, *, tuning):
    """Build a controller by scheme name.

    ``tuning`` is a :class:`Tuning` (ROESO-ADRC, DOB+ADRC; for ``"pid"`` the poles of
    ``p_o p_c`` are placed, :meth:`PID.from_tuning`) or a :class:`LESOTuning` (LESO-ADRC).
    """
    cls = _scheme_class(scheme)
    if cls is PID:
        return PID.from_tuning(n, beta, tuning)
    return cls(n, beta, tuning)


def design_from_paper(scheme: str, n, beta, *, wn, zeta, eps, eps_on: str = "observer"):
    """Any scheme from the paper's ``(wn, zeta, eps)`` at matched bandwidth.

    Every scheme gets controller poles from ``q(s; wn)`` and observer poles from
    ``q(s; wn/eps)`` (eq 16-17): ROESO-ADRC and DOB+ADRC as in the paper, LESO-ADRC with a
    degree-(n+1) observer at the same bandwidth, PID (n = 1, 2) placing the poles of
    ``p_o p_c`` (the ROESO-ADRC loop).
    """
    return _scheme_class(scheme).from_paper(n, beta, wn, zeta, eps, eps_on)


def design_from_bandwidths(scheme: str, n, beta, *, wc, wo):
    """Any scheme from Gao's two bandwidths: controller poles at ``-wc``, observer poles at
    ``-wo`` (all of them: n for the ROESO and the DO, n + 1 for the LESO).

    For ``"pid"`` (n = 1, 2) the poles of ``(s + wo)^n (s + wc)^n`` are placed.
    """
    cls = _scheme_class(scheme)
    if cls is LESOADRC:
        return LESOADRC(n, beta, LESOTuning.from_bandwidths(n, wc, wo))
    if cls is GPIADRC:
        return GPIADRC(n, beta, GPITuning.from_bandwidths(n, 2, wc, wo))
    t = LESOTuning.from_bandwidths(n, wc, wo)  # validates n, wc, wo with their names
    tuning = Tuning(np.poly(np.full(t.n, -float(wo))), t.p_c)
    return make_controller(scheme, t.n, beta, tuning=tuning)


__all__ = [
    "bandwidth_polynomial",
    "chain_zoh",
    "compose_dob_adrc",
    "describe",
    "design_from_bandwidths",
    "design_from_paper",
    "direct_design",
    "DiscreteController",
    "DiscreteSystem",
    "DISCRETIZATIONS",
    "discretize",
    "discretize_controller",
    "DisturbanceObserver",
    "DOBADRC",
    "format_description",
    "hurwitz_polynomial",
    "LESOADRC",
    "LESOTuning",
    "LinearSystem",
    "GPIADRC",
    "GPITuning",
    "make_controller",
    "PID",
    "Polynomial",
    "polynomial_from_poles",
    "ReducedOrderESO",
    "roeso_matrices",
    "ROESOADRC",
    "SCHEMES",
    "Tuning",
    "tuning_from_paper",
]
