"""Input limits on continuous channels (:mod:`dobadrc.simulation._switching`).

Independent reference: the saturated loop written here by hand (the chain ``y'' = u``, the
controller's realisation, ``np.clip`` in the right-hand side) on scipy's DOP853 at rtol
1e-12, no event location (its step control resolves the kinks); and a quadrotor altitude
loop whose verdict a hand argument fixes (a thrust limit below the weight cannot hover).
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from dobadrc import (
    Channel,
    ConstantReference,
    Plant,
    RestToRest,
    Scenario,
    chain,
    monte_carlo_points,
    run_sweep,
    simulate,
)
from dobadrc.loop import SolverSettings
from dobadrc.loop._arrays import build

TUNING = (3.0, 1.0, 0.2)
T = 10.0


def _scenario(limit, observer_input="applied", method="dopri5"):
    ch = Channel(output=0, input=0, order=2, scheme="dob_adrc", beta=1.0, tuning=TUNING,
                 reference=ConstantReference(1.0), name="y", limit=limit,
                 observer_input=observer_input)  # fmt: skip
    return Scenario(chain(2, beta=1.0), [ch], [], t_final=T,
                    solver=SolverSettings(rtol=1e-10, atol=1e-12, method=method))  # fmt: skip


def _by_hand(sc, lo, hi, observer_input):
    """The saturated loop, written out: returns the solution (ISE is the last state)."""
    lin = build(sc).systems[0]
    A, B = lin.A, lin.B
    iu = lin.index("u")
    C, D = lin.C[iu], lin.D[iu, 0]
    n = A.shape[0]

    def rhs(t, z):
        x, xc = z[:2], z[2 : 2 + n]
        e = x[0] - 1.0
        u = C @ xc + D * e  # the constant reference has r'' = 0: no feedforward
        ua = np.clip(u, lo, hi)
        uo = ua if observer_input == "applied" else u
        return np.concatenate([[x[1], ua], A @ xc + B[:, 0] * e + B[:, 1] * uo, [e * e]])

    return solve_ivp(rhs, (0.0, T), np.zeros(3 + n), method="DOP853", rtol=1e-12, atol=1e-14,
                     dense_output=True)  # fmt: skip


@pytest.mark.parametrize(
    "observer_input, rel",
    [("applied", 1e-9), ("command", 1e-7)],  # command: the windup case
)
def test_a_saturated_continuous_loop_is_the_hand_written_one(observer_input, rel):
    lo, hi = -0.5, 0.8
    want = _by_hand(_scenario((lo, hi), observer_input), lo, hi, observer_input)
    ise = want.y[-1, -1]
    for method in ("dopri5", "dop853"):
        res = simulate(_scenario((lo, hi), observer_input, method))
        assert res.completed
        assert res.ISE(0) == pytest.approx(ise, rel=rel), method
        u = res.signals()["y.input"]
        assert u.min() == lo and u.max() == hi  # held exactly at the limits
    ref = simulate(_scenario((lo, hi), observer_input), "reference")  # scipy's own events
    assert ref.ISE(0) == pytest.approx(ise, rel=1e-9)
    # the recorded input is the clipped command of the hand-written loop
    sig = res.signals()
    z = want.sol(sig["t"])
    np.testing.assert_allclose(sig["y.y"], z[0], atol=1e-6)
    free = simulate(_scenario(None))
    assert free.signals()["y.input"].max() > 100 * hi  # the limit matters


def test_anti_windup_reading_the_applied_input_pays():
    # the observers reading the command wind up: two orders of magnitude more ISE
    applied = simulate(_scenario((-0.5, 0.8), "applied")).ISE(0)
    command = simulate(_scenario((-0.5, 0.8), "command")).ISE(0)
    assert command > 100 * applied


def test_a_one_sided_continuous_limit():
    sc = _scenario((-np.inf, 0.8))
    want = _by_hand(sc, -np.inf, 0.8, "applied").y[-1, -1]
    res = simulate(sc)
    assert res.ISE(0) == pytest.approx(want, rel=1e-9)
    assert res.signals()["y.input"].min() < -10  # free below


def test_a_continuous_rate_limit_is_refused_with_the_way_out():
    with pytest.raises(ValueError, match="sample_time"):
        Channel(output=0, input=0, order=2, scheme="dob_adrc", beta=1.0, tuning=TUNING,
                rate_limit=1.0)  # fmt: skip


G = 9.81
LIMIT = 14.0  # N


def _quadrotor_f(t, x, u, p):
    return np.array([x[1], u[0] / p[0] - G - p[1] * x[1]])


def _quadrotor_h(t, x, u, p):
    return np.array([x[0]])


def test_a_thrust_limit_below_the_weight_is_never_tracked():
    """100 quadrotors, mass 1.3 kg +- 20 %: those heavier than 14 N / g cannot hover at full
    thrust, so none of them may be reported as tracking the 1 m climb."""
    plant = Plant.from_functions(_quadrotor_f, _quadrotor_h, states=["z", "vz"],
                                 inputs=["thrust"], outputs=["z"],
                                 params={"m": 1.3, "c": 0.1}, name="quadrotor")  # fmt: skip
    ch = Channel(output=0, input=0, order=2, scheme="dob_adrc", beta=1 / 1.3,
                 tuning=(2.0, 1.0, 0.2), reference=RestToRest(0.0, 1.0, t0=0.0, tf=2.0),
                 name="z", limit=(0.0, LIMIT))  # fmt: skip
    sc = Scenario(plant, [ch], [], t_final=20.0, solver=SolverSettings(rtol=1e-8, atol=1e-10))
    pts = monte_carlo_points(["dob_adrc"], [1.0], 100, seed=3, spread=0.2, names=["m"],
                             nominal={"m": 1.3, "c": 0.1})  # fmt: skip
    rows = run_sweep(sc, pts, progress=False)
    heavy = [r for r in rows if r["m"] * G > LIMIT]
    light = [r for r in rows if r["m"] * G < 0.9 * LIMIT]
    assert len(heavy) >= 10 and len(light) >= 30  # the draw covers both sides
    assert not any(r["tracked"] for r in heavy)
    assert all(r["tracked"] for r in light)  # with thrust to spare it climbs and holds
    assert all(r["peak_input_z"] <= LIMIT for r in rows)
