"""The scipy reference engine sees the left limit of a step at the end of a smooth stretch.

Independent reference: the same default crane run on the fast engine at rtol 1e-12 (its own
Dormand-Prince, restarted at the breaks, which evaluates nothing at a stretch's end); and,
for the wrapper, the step's definition (on for ``t >= b``)."""

import math

import pytest

from dobadrc.experiments.crane import CraneScenario
from dobadrc.simulation import simulate
from dobadrc.simulation._reference_engine import left_limit


def test_left_limit_evaluates_just_before_the_break():
    seen = []
    f = left_limit(lambda t, s: seen.append(t) or (1.0 if t >= 2.0 else 0.0), 2.0)
    assert f(1.0, None) == 0.0 and f(2.0, None) == 0.0 and f(2.5, None) == 0.0
    assert seen == [1.0, math.nextafter(2.0, -math.inf), math.nextafter(2.0, -math.inf)]


@pytest.mark.parametrize("scheme", ["roeso_adrc", "dob_adrc"])
def test_reference_engine_error_at_rtol_1e8_on_the_default_crane_run(scheme):
    sc = CraneScenario().to_scenario(scheme)
    ref = simulate(sc, "fast", False, rtol=1e-12, atol=1e-14)
    run = simulate(sc, "reference", False, rtol=1e-8, atol=1e-10)
    for ch in sc.channel_names:
        # measured: 7e-13 with the left limit, 2e-9 (y1, DOB+ADRC) with the step already on
        assert abs(run.ISE(ch) - ref.ISE(ch)) <= 1e-10 * ref.ISE(ch)
