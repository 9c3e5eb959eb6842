"""The crane experiment on the generic engine: linear-regime identity with the design core,
the default scenario's outcome, eps_on invariance, instability reporting, convergence."""

import numpy as np
import pytest

from dobadrc.experiments.crane import CraneScenario as Scenario
from dobadrc.experiments.crane import crane_record, load_scenario, scenario_from_dict
from dobadrc.experiments.crane import simulate_crane as simulate
from dobadrc.loop import SolverSettings

SCHEMES = ("roeso_adrc", "dob_adrc")


def _steady_amplitude(t, e, w, t_from):
    m = t > t_from
    X = np.column_stack([np.sin(w * t[m]), np.cos(w * t[m]), np.ones(m.sum())])
    c, *_ = np.linalg.lstsq(X, e[m], rcond=None)
    return np.hypot(c[0], c[1])


def _linear_regime(scheme, w, amplitude):
    """Crane held upright (target = initial pose), no motors, a small sine force/torque."""
    sc = Scenario(
        with_motors=False,
        disturbance="force",
        waveform="sine",
        sine_amplitude=amplitude,
        sine_omega=w,
        target=(0.0, 3.5),
        tf=2.0,
        T=40.0,
        solver=SolverSettings(output_dt=0.005),
    )
    r = simulate(sc, scheme)
    return r, r.signals()


@pytest.mark.parametrize("scheme", SCHEMES)
@pytest.mark.parametrize("w", [0.5, 2.0, 8.0])
def test_linear_regime_y1_matches_design_sensitivity(scheme, w):
    # A 1 N sine force on the cart: to first order y1'' = F exactly (eq 25), so
    # |e1| / |xi| = |e/xi(j w)| of eq 8 / eq 15 (measured agreement: 1e-10; tolerance 1e-7).
    r, s = _linear_regime(scheme, w, (1.0, 0.0))
    assert np.max(np.abs(s["th1"])) < 1e-4  # small motions: the linear regime
    amp = _steady_amplitude(s["t"], s["y1.e"], w, 25.0)
    pred = abs(r.setup.controllers[0].e_xi()(1j * w)) * 1.0  # beta11 = 1 without motors
    assert amp == pytest.approx(pred, rel=1e-7)


@pytest.mark.parametrize("scheme", SCHEMES)
def test_linear_regime_y2_low_frequency(scheme):
    # fourth derivative of y2 = beta22 tau + (state terms of eq 25); a torque sine d enters
    # as xi2 = beta22 d. The state terms (the lumped linear dynamics) matter above the loop
    # bandwidth, so the check holds at low frequency only (measured: 0.5 % at 0.5 rad/s,
    # 9 % at 2 rad/s).
    w = 0.5
    r, s = _linear_regime(scheme, w, (0.0, 1.0))
    amp = _steady_amplitude(s["t"], s["y2.e"], w, 25.0)
    pred = abs(r.setup.controllers[1].e_xi()(1j * w)) * r.scenario.channels[1].effective_beta
    assert amp == pytest.approx(pred, rel=1e-2)


@pytest.fixture(scope="module")
def nominal():
    return {s: simulate(Scenario(), s) for s in SCHEMES}


def test_default_scenario_outcome(nominal):
    for s in SCHEMES:
        r = nominal[s]
        assert r.completed and r.stable
        rec = crane_record(r, Scenario())
        assert rec["reached_target"] and rec["end_effector_error_m"] < 0.01
    # the paper's claim (section III-A): DOB+ADRC has the lower ISE on both outputs
    assert nominal["dob_adrc"].ISE("y1") < nominal["roeso_adrc"].ISE("y1")
    assert nominal["dob_adrc"].ISE("y2") < nominal["roeso_adrc"].ISE("y2")


def test_ise_state_equals_quadrature_of_samples(nominal):
    # the ISE integrated as a state (eq 34) equals Simpson's rule over fine samples
    from scipy.integrate import simpson

    sc = Scenario(solver=SolverSettings(output_dt=0.001))
    r = simulate(sc, "dob_adrc")
    s = r.signals()
    assert simpson(s["y1.e"] ** 2, x=s["t"]) == pytest.approx(r.ISE("y1"), rel=1e-5)
    assert simpson(s["y2.e"] ** 2, x=s["t"]) == pytest.approx(r.ISE("y2"), rel=1e-5)


def test_ise_converged_when_tightening_tolerances(nominal):
    for s in SCHEMES:
        tight = simulate(Scenario(), s, record=False, rtol=1e-12, atol=1e-12)
        for key in ("y1", "y2"):
            assert nominal[s].ISE(key) == pytest.approx(tight.ISE(key), rel=1e-4)


def test_signals_are_consistent(nominal):
    from dobadrc.plants.crane import end_effector

    r = nominal["roeso_adrc"]
    s = r.signals()
    np.testing.assert_allclose(s["y1.e"], s["y1.y"] - s["y1.r"], atol=1e-12)
    # y1 loop: estimate z tracks the true lumped disturbance xi1 = e1'' - beta11* u1, with
    # e1'' = r1 . q'' from the plant's own f (exact) and the reference's second derivative
    pl, p = r.scenario.plant, r.setup.run.p
    ch = r.scenario.channels[0]
    u = np.column_stack([s[name] for name in pl.inputs])
    qdd = np.array([pl.f(t, x, uk)[3:6] for t, x, uk in zip(s["t"], r.states, u, strict=True)])
    e1dd = qdd @ p[-6:-3] - ch.reference(s["t"], 2)[2]
    xi1 = e1dd - ch.effective_beta * s["y1.u"]
    m = s["t"] > 2.0
    err = s["y1.z"][m] - xi1[m]
    assert np.sqrt(np.mean(err**2)) < 0.5 * np.sqrt(np.mean(xi1[m] ** 2))
    X, Y = end_effector(p, r.final_state[:3])
    assert np.hypot(X - 2.5, Y - 2.5) < 0.01
    assert "y1.z_do" in nominal["dob_adrc"].signals()
    fig = r.plot()
    assert len(fig.axes) == 6


def test_eps_on_changes_dob_only():
    res = {}
    for eps_on in ("observer", "controller"):
        sc = Scenario(eps_on=eps_on)
        # tight tolerances: the identity is exact, the integrator's error is not
        res[eps_on] = {s: simulate(sc, s, record=False, rtol=1e-10, atol=1e-10) for s in SCHEMES}
    for key in ("y1", "y2"):
        a = res["observer"]["roeso_adrc"].ISE(key)
        b = res["controller"]["roeso_adrc"].ISE(key)
        assert a == pytest.approx(b, rel=1e-6)  # depends on p_o p_c only (SPEC section 1)
        a = res["observer"]["dob_adrc"].ISE(key)
        b = res["controller"]["dob_adrc"].ISE(key)
        assert abs(a - b) / b > 1e-3


@pytest.mark.parametrize(
    "scenario",
    [
        Scenario(beta_scale=0.2),
        Scenario(y2=Scenario().y2.__class__(8.0, 1.0, 0.2), beta_scale=0.5),
    ],
)
@pytest.mark.parametrize("scheme", SCHEMES)
def test_destabilising_case_reported_not_raised(scenario, scheme):
    r = simulate(scenario, scheme)
    if scenario.beta_scale == 0.2 or scheme == "dob_adrc":
        assert not r.stable
    if not r.stable:
        assert r.status != "completed" or r.spectral_abscissa >= 0
        s = crane_record(r, scenario)
        assert not s["reached_target"]
        assert s["stable"] is False and isinstance(s["status"], str)


def test_voltage_injection_and_no_disturbance_run():
    for mode in ("voltage", "none"):
        sc = Scenario(disturbance=mode)
        r = simulate(sc, "dob_adrc", record=False)
        assert r.stable and crane_record(r, sc)["reached_target"]
    # without disturbance the DOB+ADRC tracking is much better than with it
    quiet = simulate(Scenario(disturbance="none"), "dob_adrc", record=False)
    noisy = simulate(Scenario(), "dob_adrc", record=False)
    assert quiet.ISE("y1") < noisy.ISE("y1")


def test_user_function_disturbance_matches_builtin():
    def spec(t):
        w = np.exp(-(np.sin(0.2 * t) ** 2)) * np.sin(4 * t) * np.cos(t)
        return np.array([10 * w + 5 * (t >= 5), w + 0.5 * (t >= 5)])

    # the default injection is force (SPEC, revised); the function enters the same inputs

    a = simulate(
        Scenario(waveform="function", disturbance_function=spec, table_dt=2e-4),
        "dob_adrc",
        record=False,
    )
    b = simulate(Scenario(), "dob_adrc", record=False)
    # tabulation smooths the step at t = 5 s over one table interval only
    assert a.ISE("y1") == pytest.approx(b.ISE("y1"), rel=1e-4)
    with pytest.raises(ValueError, match="disturbance_function"):
        simulate(Scenario(waveform="function", disturbance_function=lambda t: t), "dob_adrc")


def test_motor_inductance_model_close_to_reduced():
    a = simulate(Scenario(motor_inductance=True), "dob_adrc", record=False)
    b = simulate(Scenario(), "dob_adrc", record=False)
    assert a.stable and a.ISE("y1") == pytest.approx(b.ISE("y1"), rel=0.05)


def test_scenario_toml_roundtrip_and_errors(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text(
        'eps_on = "controller"\ndisturbance = "voltage"\ntarget = [2.0, 3.0]\n'
        "[y2]\nwn = 10.0\n[crane]\nm2 = 55.0\n[solver]\nrtol = 1e-8\n"
    )
    sc = load_scenario(str(f))
    assert sc.eps_on == "controller" and sc.y2.wn == 10.0 and sc.y2.zeta == 1.5
    assert sc.crane.m2 == 55.0 and sc.target == (2.0, 3.0) and sc.solver.rtol == 1e-8
    bad = [
        ({"eps_on": "plant"}, "eps_on"),
        ({"y1": {"eps": 1.5}}, "y1"),
        ({"y1": {"omega": 1.0}}, "y1.omega"),
        ({"crane": {"mass": 1.0}}, "crane.mass"),
        ({"crane": {"k": -1.0}}, "crane"),
        ({"T": 3.0}, "T"),
        ({"target": [1.0]}, "target"),
        ({"with_motors": "yes"}, "with_motors"),
        ({"colour": 1}, "colour"),
        ({"beta_scale": 0}, "beta_scale"),
        ({"solver": {"rtol": "x"}}, "solver.rtol"),
    ]
    for data, field in bad:
        with pytest.raises(ValueError, match=f"scenario field {field}"):
            scenario_from_dict(data)
    f.write_text("eps_on = \n")
    with pytest.raises(ValueError, match="not valid TOML"):
        load_scenario(str(f))
    with pytest.raises(ValueError, match="not found"):
        load_scenario(str(tmp_path / "missing.toml"))


def test_bad_engine_and_scheme():
    with pytest.raises(ValueError, match="engine"):
        simulate(Scenario(), "dob_adrc", engine="gpu")
    with pytest.raises(ValueError, match="scheme"):
        simulate(Scenario(), "lqr")
    # a PID exists for the crane's n = 2 loop only; its n = 4 loop is refused with the reason
    with pytest.raises(ValueError, match="n = 1 or 2 only"):
        simulate(Scenario(), "pid")


def test_default_injection_is_force():
    # SPEC (revised): xi_ex1 enters the cart force F_ext, xi_ex2 the joint torque tau_ext
    gen = Scenario().to_scenario("dob_adrc")
    names = [gen.plant.inputs[d.input] for d in gen.disturbances]
    assert Scenario().disturbance == "force" and names == ["F_ext", "tau_ext"]
    volt = Scenario(disturbance="voltage").to_scenario("dob_adrc")
    assert [volt.plant.inputs[d.input] for d in volt.disturbances] == ["E2", "E1"]
