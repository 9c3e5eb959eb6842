"""Hypothesis strategies for random Hurwitz tunings (shared by the design tests)."""

import numpy as np
from hypothesis import strategies as st

from dobadrc.design import Tuning, polynomial_from_poles


@st.composite
def hurwitz_poles(draw, n, lo=0.3, hi=4.0):
    """n poles with real parts in [-hi, -lo]: complex pairs and real poles, distinct enough."""
    poles = []
    while len(poles) < n:
        if n - len(poles) >= 2 and draw(st.booleans()):
            r = draw(st.floats(lo, hi))
            th = draw(st.floats(0.1, 1.3))  # angle from the negative real axis
            poles += [r * complex(-np.cos(th), np.sin(th)), r * complex(-np.cos(th), -np.sin(th))]
        else:
            poles.append(complex(-draw(st.floats(lo, hi)), 0.0))
    return poles


@st.composite
def tunings(draw, n):
    """A random Tuning of order n from random observer and controller poles."""
    p_o = polynomial_from_poles(draw(hurwitz_poles(n)))
    p_c = polynomial_from_poles(draw(hurwitz_poles(n)))
    return Tuning(p_o, p_c)
