"""Sweep points: a Monte Carlo spread is the half width of the box, by the definition
``p (1 + spread U(-1, 1))`` (independent reference: the uniform distribution's support and
mean)."""

import numpy as np

from dobadrc.studies import monte_carlo_points


def test_a_monte_carlo_spread_is_the_half_width():
    # +-spread around the nominal (the docstring's 1 + spread U(-1, 1)), by its definition:
    # 4000 uniform draws come within 0.5 % of the spread of both ends, never past them
    pts = monte_carlo_points(
        ["dob_adrc"], [1.0], 4000, seed=3, spread=0.2, names=["m"], nominal={"m": 2.0}
    )
    f = np.array([p.params["m"] / 2.0 for p in pts])
    assert f.min() >= 0.8 and f.max() <= 1.2
    assert f.min() < 0.801 and f.max() > 1.199
    assert abs(np.mean(f) - 1.0) < 0.01  # centred (the standard error is 0.0018)
