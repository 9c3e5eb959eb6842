"""LESO-ADRC and PID in the generic engine: both engines agree, an engine-independent check
of the loop (python-control on the nominal chain), and the crane with LESO-ADRC."""

import control
import numpy as np
import pytest

from dobadrc import (
    Channel,
    RestToRest,
    Scenario,
    SolverSettings,
    StepDisturbance,
    chain,
    pendulum,
    simulate,
)
from dobadrc.analysis import nominal_loop
from dobadrc.experiments.crane import CraneScenario, end_effector_error, simulate_crane


def _pendulum(scheme, **kw):
    ch = Channel(0, 0, order=2, scheme=scheme, beta=4.0, tuning=(6.0, 1.0, 0.2),
                 reference=RestToRest(0.0, 1.0, 0.5, 1.1), **kw)  # fmt: skip
    return Scenario(pendulum(), [ch], [StepDisturbance(1, 0.3, 3.5)], t_final=5.0)


@pytest.mark.parametrize("scheme", ["leso_adrc", "pid"])
@pytest.mark.parametrize(
    "kw",
    [{}, {"sample_time": 0.005, "discretization": "zoh"},
     {"sample_time": 0.005, "limit": 5.0, "delay": True},
     {"sample_time": 0.002, "limit": 5.0, "rate_limit": 200.0, "observer_input": "command"}],
)  # fmt: skip
def test_fast_equals_reference(scheme, kw):
    sc = _pendulum(scheme, **kw)
    fast, ref = simulate(sc), simulate(sc, "reference", rtol=1e-9, atol=1e-9)
    assert fast.completed and ref.completed
    # measured agreement: about 1e-7 relative (rtol 1e-8 against 1e-9)
    assert fast.ISE(0) == pytest.approx(ref.ISE(0), rel=1e-5)
    assert fast.stable == ref.stable


@pytest.mark.parametrize("scheme", ["leso_adrc", "pid", "dob_adrc"])
def test_loop_on_the_chain_equals_python_control(scheme):
    # chain e'' = u + xi with r = 0 and a unit xi step at t = 1: e(t) is the step response of
    # the nominal loop's e/xi, computed by python-control from the controller's realisation
    ch = Channel(0, 0, order=2, scheme=scheme, beta=1.0, tuning=(2.0, 1.0, 0.25))
    sc = Scenario(chain(2), [ch], [StepDisturbance(1, 1.0, 1.0)], t_final=8.0,
                  solver=SolverSettings(rtol=1e-10, atol=1e-12, output_dt=0.001))  # fmt: skip
    res = simulate(sc)
    t = res.signals()["t"]
    loop = nominal_loop(ch.design()).to_control()
    on = t >= 1.0
    e_ref = np.zeros_like(t)
    e_ref[on] = control.step_response(loop, T=t[on] - 1.0, input=0, output=0).outputs
    e = res.signals()["y.e"]
    # measured: 3.4e-11 of the peak error (engine at rtol 1e-10 against python-control)
    np.testing.assert_allclose(e, e_ref, atol=1e-9 * np.max(np.abs(e_ref)))


def test_crane_with_leso_reaches_the_target_and_converges():
    sc = CraneScenario()
    loose = simulate_crane(sc, "leso_adrc")
    tight = simulate_crane(sc, "leso_adrc", rtol=1e-10, atol=1e-10)
    assert loose.stable and end_effector_error(loose, sc) < 0.01
    for ch in ("y1", "y2"):
        # measured: about 1e-7 relative between rtol 1e-8 and 1e-10
        assert loose.ISE(ch) == pytest.approx(tight.ISE(ch), rel=1e-5)
    # the comparison study's pins (tests/data/compare_pins.csv): LESO-ADRC lies between
    assert tight.ISE("y1") == pytest.approx(0.0867846, rel=1e-4)
    assert tight.ISE("y2") == pytest.approx(5.620779, rel=1e-4)
