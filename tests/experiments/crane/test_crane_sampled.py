"""Sampled-data controllers on the crane: convergence to the continuous design, engines,
input limits and the observers' input, stability criterion."""

import numpy as np
import pytest

from dobadrc.experiments.crane import CraneScenario as Scenario
from dobadrc.experiments.crane import crane_record
from dobadrc.experiments.crane import simulate_crane as simulate

SCHEMES = ("roeso_adrc", "dob_adrc")


@pytest.fixture(scope="module")
def continuous():
    return {s: simulate(Scenario(), s, record=False) for s in SCHEMES}


@pytest.mark.parametrize(
    "method, ts", [("zoh", 2e-4), ("tustin", 2e-3), ("euler", 2e-3), ("direct", 2e-3)]
)
@pytest.mark.parametrize("scheme", SCHEMES)
def test_sampled_ise_converges_to_continuous(continuous, method, ts, scheme):
    d = []
    for T in (ts, ts / 2, ts / 4):
        r = simulate(Scenario(sample_time=T, discretization=method), scheme, record=False)
        assert r.stable
        d.append(
            max(
                abs(r.ISE("y1") / continuous[scheme].ISE("y1") - 1),
                abs(r.ISE("y2") / continuous[scheme].ISE("y2") - 1),
            )
        )
    # first-order convergence (measured ratios ~2 per halving)
    assert d[1] < 0.7 * d[0] and d[2] < 0.7 * d[1]


@pytest.mark.parametrize(
    "kw", [{}, {"voltage_limit": (640.0, 8.0)}, {"rate_limit": (2000.0, 100.0)}]
)
@pytest.mark.parametrize("method", ["tustin", "direct"])
def test_fast_sampled_kernel_equals_discrete_controller_reference(kw, method):
    # the reference steps the public DiscreteController objects and integrates with scipy
    sc = Scenario(sample_time=5e-3, discretization=method, **kw)
    fast = simulate(sc, "dob_adrc", record=False, rtol=1e-10, atol=1e-10)
    ref = simulate(sc, "dob_adrc", "reference", record=False, rtol=1e-10, atol=1e-10)
    assert fast.completed and ref.completed
    assert fast.ISE("y1") == pytest.approx(ref.ISE("y1"), rel=1e-5)
    assert fast.ISE("y2") == pytest.approx(ref.ISE("y2"), rel=1e-5)
    # per-sample held voltages and commands, relative to each signal's scale
    scale = np.max(np.abs(ref.holds), axis=0)
    assert np.all(np.abs(fast.holds - ref.holds) <= 1e-6 * scale)


def test_too_tight_rate_limit_is_reported_not_raised():
    r = simulate(Scenario(sample_time=5e-3, rate_limit=(200.0, 20.0)), "dob_adrc", record=False)
    assert not r.completed and not r.stable and "range" in r.status


def test_limits_are_respected_and_recorded():
    sc = Scenario(sample_time=1e-3, voltage_limit=(640.0, 8.0), rate_limit=(2000.0, 200.0))
    r = simulate(sc, "dob_adrc")
    s = r.signals()
    E1, E2 = r.holds[:, 1, 0], r.holds[:, 0, 0]  # held totals: channel y2 -> E1, y1 -> E2
    assert np.max(np.abs(E1)) <= 640.0 + 1e-9
    assert np.max(np.abs(E2)) <= 8.0 + 1e-9
    assert np.max(np.abs(np.diff(E1))) <= 2000.0 * 1e-3 + 1e-9
    assert np.max(np.abs(np.diff(E2))) <= 200.0 * 1e-3 + 1e-9
    # the voltages seen by the plant are the held ones (force injection: nothing added)
    np.testing.assert_allclose(s["E1"][:-1], E1[np.floor(s["t"][:-1] / 1e-3 + 1e-9).astype(int)])
    summ = crane_record(r, sc)
    assert summ["sample_time"] == 1e-3 and summ["voltage_limit"] == [640.0, 8.0]
    assert summ["discretization"] == "tustin"
    assert np.all(np.isfinite(s["E1"]))
    # the command a channel sends is the held total, ff r^(n) + u (force injection: it is
    # also what the plant gets)
    np.testing.assert_allclose(s["y2.command"], s["E1"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(s["y2.command"], s["y2.ff"] + s["y2.u"], rtol=0, atol=1e-9)


def test_command_and_applied_input_differ_by_the_injected_voltage():
    # voltage injection (SPEC, Disturbances): E2 as applied = command + d_E2(t), with d an
    # exogenous signal: the same for two different controllers, and absent from the command
    sc = Scenario(disturbance="voltage")
    d = {}
    for scheme in ("roeso_adrc", "dob_adrc"):
        s = simulate(sc, scheme).signals()
        d[scheme] = s["y1.input"] - s["y1.command"]
    assert np.max(np.abs(d["roeso_adrc"])) > 0.1
    np.testing.assert_allclose(d["roeso_adrc"], d["dob_adrc"], rtol=0, atol=1e-9)


@pytest.mark.parametrize("scheme", SCHEMES)
def test_observers_fed_applied_input_do_not_wind_up(scheme):
    # Measured (docs/guide/sampled.rst): with |E1| <= 640 V, |E2| <= 8 V (E2 saturates ~6 %),
    # observers reading the applied input keep both loops stable and on target; reading
    # the raw command they wind up and the crane diverges.
    lim = (640.0, 8.0)
    good = simulate(Scenario(sample_time=1e-3, voltage_limit=lim), scheme, record=False)
    bad = simulate(
        Scenario(sample_time=1e-3, voltage_limit=lim, observer_input="command"),
        scheme,
        record=False,
    )
    assert good.stable and crane_record(good, Scenario())["reached_target"]
    assert not bad.completed and not bad.stable


def test_sampled_stability_criterion_matches_long_simulation():
    # the linearised sampled loop says ZOH emulation of DOB+ADRC is unstable at 1 ms and
    # stable at 0.5 ms; a 40 s run confirms both
    bad = simulate(
        Scenario(sample_time=1e-3, discretization="zoh", T=40.0), "dob_adrc", record=False
    )
    ok = simulate(
        Scenario(sample_time=5e-4, discretization="zoh", T=40.0), "dob_adrc", record=False
    )
    assert bad.spectral_abscissa > 0 and not bad.completed
    assert ok.spectral_abscissa < 0 and ok.completed
    assert crane_record(ok, Scenario())["reached_target"]


def test_delay_destabilises_at_5ms_but_not_at_half_ms():
    slow = simulate(Scenario(sample_time=5e-3, delay=True), "dob_adrc", record=False)
    fast = simulate(Scenario(sample_time=5e-4, delay=True), "dob_adrc", record=False)
    assert not slow.stable
    assert fast.stable and crane_record(fast, Scenario())["reached_target"]


def test_sampled_scenario_validation():
    with pytest.raises(ValueError, match="scenario field sample_time"):
        Scenario(sample_time=-1.0)
    with pytest.raises(ValueError, match="scenario field discretization"):
        Scenario(discretization="bilinear")
    with pytest.raises(ValueError, match="scenario field voltage_limit"):
        Scenario(voltage_limit=(1.0,))
    with pytest.raises(ValueError, match="scenario field observer_input"):
        Scenario(observer_input="x")
