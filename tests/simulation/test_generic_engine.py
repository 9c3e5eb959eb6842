"""The generic engine on plants other than the crane: fast == reference == python-control's
``input_output_response`` of the same interconnection, user plants from files and configs,
user-built controllers, LTI stability against an independently built closed-loop matrix."""

import json
import warnings

import control
import numpy as np
import pytest

from dobadrc import (
    DOBADRC,
    Channel,
    ConstantReference,
    Plant,
    RestToRest,
    Scenario,
    SineDisturbance,
    SolverSettings,
    StepDisturbance,
    chain,
    dc_motor,
    pendulum,
    simulate,
    tuning_from_paper,
    two_mass,
)
from dobadrc.plants import PlantCompileWarning

TIGHT = SolverSettings(rtol=1e-10, atol=1e-10, output_dt=0.01)


def _lti_plant():
    # G(s) = 2 / (s^2 + 0.4 s + 1.5): a damped oscillator, order 2, beta = 2
    return Plant.from_lti(control.ss(control.tf([2.0], [1.0, 0.4, 1.5])), name="osc")


CASES = {
    # plant, order, beta (from each docstring's formula), tuning (wn, zeta, eps), disturbance input
    "pendulum": (pendulum, 2, 1 / (1.0 * 0.5**2), (6.0, 1.0, 0.2), 1),
    "dc_motor": (dc_motor, 3, 0.01 / (0.01 * 0.5), (5.0, 1.0, 0.3), 1),
    "two_mass": (two_mass, 4, 5.0 / (0.01 * 0.02), (15.0, 1.0, 0.1), 1),
    "chain3": (lambda: chain(3, 2.0), 3, 2.0, (3.0, 1.0, 0.3), 1),
    "lti_statespace": (_lti_plant, 2, 2.0, (4.0, 1.0, 0.2), None),
}


def _scenario(case, scheme):
    make, n, beta, tun, d_in = CASES[case]
    plant = make()
    ch = Channel(
        0, 0, n, scheme=scheme, beta=beta, tuning=tun,
        reference=RestToRest(0.0, 0.5, 0.5, 2.5, r=n + 1),
    )  # fmt: skip
    dist = (SineDisturbance(d_in if d_in is not None else 0, 0.05, 3.0),)
    return Scenario(plant, [ch], dist, 6.0, TIGHT)


def _two_mass_ss(J1=0.01, J2=0.02, k=5.0, c=0.0, b1=0.01, b2=0.01):
    """The two-mass drive written from its docstring's equations (states th1, w1, th2, w2)."""
    A = [
        [0, 1, 0, 0],
        [-k / J1, -(c + b1) / J1, k / J1, c / J1],
        [0, 0, 0, 1],
        [k / J2, c / J2, -k / J2, -(c + b2) / J2],
    ]
    B = [[0, 0], [1 / J1, 0], [0, 0], [0, 1 / J2]]
    return control.ss(A, B, [[0, 0, 1, 0]], 0, inputs=["u", "tau_L"], outputs=["th2"], name="P")


def _python_control_linear(sc):
    """An LTI plant's loop as one linear python-control interconnection, driven by sampled
    reference and exogenous inputs (``forced_response`` on a fine grid; ISE by Simpson)."""
    from scipy.integrate import simpson

    ch = sc.channels[0]
    K = ch.design().system().to_control()
    K = control.ss(K.A, K.B, K.C[:1], K.D[:1], inputs=["e", "u_applied"], outputs=["u"], name="K")
    P = _two_mass_ss()
    err = control.summing_junction(["y", "-r"], "e", name="err")
    sys = control.interconnect(
        [P, K, err],
        connections=[["err.y", "P.th2"], ["K.e", "err.e"], ["K.u_applied", "K.u"],
                     ["P.u", "K.u"]],
        inplist=["err.r", ["P.u"], "P.tau_L"], outlist=["P.th2", "err.e"],
    )  # fmt: skip
    T = np.linspace(0.0, sc.t_final, 60001)
    r, rn = ch.reference(T, ch.order)[[0, ch.order]]
    d = sc.disturbances[0]
    U = np.vstack([r, ch.feedforward_gain() * rn, d.amplitude * np.sin(d.omega * T + d.phase)])
    res = control.forced_response(sys, T, U)
    e = res.outputs[1]
    keep = slice(None, None, 100)
    return T[keep], res.outputs[0][keep], simpson(e**2, x=T)


def _python_control_run(sc):
    """The same loop as a python-control interconnection (exported controller), with ISE as
    a state; returns (t, y, ISE at the end)."""
    if sc.plant.name == "two_mass":  # fast dynamics: nlsys at 1e-11 takes minutes
        return _python_control_linear(sc)
    pl = sc.plant
    ch = sc.channels[0]
    c = ch.design()
    K = c.system().to_control()
    K = control.ss(K.A, K.B, K.C[:1], K.D[:1], inputs=["e", "u_applied"], outputs=["u"], name="K")
    P = pl.to_nlsys(name="P")
    n = ch.order
    d = sc.disturbances[0]
    ff = ch.feedforward_gain()

    def sources(t, x, u, params):
        r, rn = ch.reference(np.array(t), n)[[0, n]]
        w = np.zeros(pl.nu)
        w[ch.input] += ff * float(rn)
        w[d.input] += d.amplitude * np.sin(d.omega * t + d.phase)
        return np.concatenate([[float(r)], w])

    S = control.nlsys(None, sources, inputs=0, outputs=["r"] + [f"w{i}" for i in range(pl.nu)],
                      name="S")  # fmt: skip
    ise = control.nlsys(lambda t, x, u, p: [u[0] ** 2], lambda t, x, u, p: x, inputs=["e2"],
                        outputs=["ise"], states=1, name="ise")  # fmt: skip
    y = pl.outputs[ch.output]
    conn = [
        ["K.e", f"P.{y}", "-S.r"],
        ["K.u_applied", "K.u"],
        ["ise.e2", f"P.{y}", "-S.r"],
    ]
    for i, name in enumerate(pl.inputs):
        conn.append([f"P.{name}", f"S.w{i}"] + (["K.u"] if i == ch.input else []))
    # e^2 needs e itself: feed ise through a static squaring of e (P.y - r)
    sysK = control.interconnect(
        [S, K, P, ise], connections=conn, outlist=[f"P.{y}", "ise.ise", "S.r"], inplist=[]
    )
    T = np.arange(0.0, sc.t_final + 1e-9, 0.01)
    res = control.input_output_response(
        sysK, T, 0, X0=0, solve_ivp_method="DOP853", solve_ivp_kwargs=dict(rtol=1e-11, atol=1e-12)
    )
    return res.time, res.outputs[0], res.outputs[1][-1]


@pytest.mark.parametrize("scheme", ["roeso_adrc", "dob_adrc"])
@pytest.mark.parametrize("case", sorted(CASES))
def test_fast_equals_reference_and_python_control(case, scheme):
    sc = _scenario(case, scheme)
    fast = simulate(sc, "fast")
    ref = simulate(sc, "reference", record=False, rtol=1e-10, atol=1e-10)
    assert fast.engine == "fast" and ref.engine == "reference"
    assert fast.completed and fast.stable
    assert fast.ISE(0) == pytest.approx(ref.ISE(0), rel=1e-7)
    t, y, ise = _python_control_run(sc)
    sig = fast.signals()
    yname = sc.channel_names[0]
    scale = np.max(np.abs(y))
    np.testing.assert_allclose(sig[f"{yname}.y"], y, atol=1e-6 * scale)
    assert fast.ISE(0) == pytest.approx(ise, rel=1e-6)


PLANT_FILE = """
import numpy as np

def rhs(t, x, u, p):
    return np.array([x[1], (u[0] - p[1] * x[1] - 2.0 * np.sin(x[0])) / p[0]])

def out(t, x, u, p):
    return np.array([x[0]])

_cache = {}

def rhs_dict(t, x, u, p):   # a dict and a Python object: numba cannot compile this
    _cache["t"] = t
    return np.array([x[1], (u[0] - p[1] * x[1] - 2.0 * np.sin(x[0])) / p[0]])
"""

CONFIG = """
t_final = 4.0
[plant]
kind = "python"
file = "plant.py"
rhs = "{rhs}"
output = "out"
x0 = [0.0, 0.0]
[plant.params]
J = 0.2
b = 0.05
[[channel]]
name = "theta"
output = 0
input = 0
order = 2
scheme = "dob_adrc"
beta = 5.0
wn = 5.0
zeta = 1.0
eps = 0.2
[channel.reference]
kind = "bezier"
initial = 0.0
final = 1.0
t0 = 0.5
tf = 2.5
[[disturbance]]
input = 0
kind = "step"
amplitude = 0.2
time = 3.0
"""


def _write(tmp_path, rhs):
    (tmp_path / "plant.py").write_text(PLANT_FILE)
    cfg = tmp_path / f"{rhs}.toml"
    cfg.write_text(CONFIG.format(rhs=rhs))
    return cfg


def test_user_plant_file_runs_compiled_and_uncompiled_alike(tmp_path, capsys):
    from dobadrc.cli import main

    cfg = _write(tmp_path, "rhs")
    assert main(["run", str(cfg), "--out", str(tmp_path / "a")]) == 0
    a = json.loads((tmp_path / "a" / "summary.json").read_text())
    assert a["engine"] == "fast" and a["stable"] is True and a["status"] == "completed"
    assert {"ISE", "IAE", "final_error"} <= set(a["channels"]["theta"])
    assert (tmp_path / "a" / "signals.csv").stat().st_size > 0
    assert (tmp_path / "a" / "run.png").stat().st_size > 0
    cfg2 = _write(tmp_path, "rhs_dict")
    capsys.readouterr()
    assert main(["run", str(cfg2), "--out", str(tmp_path / "b")]) == 0
    err = capsys.readouterr().err
    assert "does not compile" in err and "reference engine" in err
    b = json.loads((tmp_path / "b" / "summary.json").read_text())
    assert b["engine"] == "reference"
    assert b["channels"]["theta"]["ISE"] == pytest.approx(a["channels"]["theta"]["ISE"], rel=1e-6)


def test_uncompilable_plant_warns_and_runs_reference():
    def damping(p):  # a plain Python function: numba cannot call it from compiled code
        return p[0]

    def f(t, x, u, p):
        return np.array([x[1], u[0] - damping(p) * x[1]])

    def h(t, x, u, p):
        return np.array([x[0]])

    with pytest.warns(PlantCompileWarning, match="reference engine"):
        pl = Plant.from_functions(f, h, states=2, inputs=1, outputs=1, params={"b": 0.5})
    assert not pl.compiled and pl.why_not_compiled
    ch = Channel(0, 0, 2, scheme="roeso_adrc", beta=1.0, tuning=(3.0, 1.0, 0.3),
                 reference=ConstantReference(0.3))  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = simulate(Scenario(pl, [ch], (), 5.0))
    assert r.engine == "reference" and r.completed


def test_user_built_controller_shows_the_wiring_pitfall_on_the_pendulum():
    # A constant torque disturbance and gravity at the set point give a constant lumped
    # disturbance xi_ss; with the inner observer fed u (the pitfall) the loop leaves
    # e = -xi_ss / gamma_0 (design core: a unit xi step leaves 1/gamma_0), with v none.
    pl = pendulum()
    m, ell, b, g = pl.params
    beta = 1 / (m * ell**2)
    t = tuning_from_paper(2, 6.0, 1.0, eps=0.25)  # gamma_0 = 36 > g/l: one steady state
    r, d = 0.4, 0.3
    out = {}
    for wiring in ("v", "u"):
        c = DOBADRC(2, beta, t, inner_observer_input=wiring)
        ch = Channel(0, 0, controller=c, reference=ConstantReference(r))
        sc = Scenario(pl, [ch], [StepDisturbance(1, d, 0.5)], 30.0, SolverSettings(output_dt=0.05))
        out[wiring] = simulate(sc).signals()["th.e"][-1]
    assert abs(out["v"]) < 1e-6
    from scipy.optimize import brentq

    gamma0 = t.gammas[0]
    # at DC e = -xi_ss / gamma_0 (tests/design: the pitfall with a unit step leaves 1/gamma_0)
    e = brentq(lambda e: gamma0 * e + (beta * d - (g / ell) * np.sin(r + e)), -1.0, 1.0)
    assert abs(e) > 0.05  # a visible steady error
    assert out["u"] == pytest.approx(e, rel=1e-4)


def _closed_loop_abscissa(A, B, C, K):
    """Eigenvalues of plant + controller (inputs e, u_applied = u) assembled by hand."""
    Ac, Bc, cc, dc = K.A, K.B, K.C[0], K.D[0, 0]
    top = np.hstack([A + dc * B @ C, B @ cc[None, :]])
    bot = np.hstack([np.outer(Bc[:, 0] + dc * Bc[:, 1], C[0]), Ac + np.outer(Bc[:, 1], cc)])
    return float(np.max(np.linalg.eigvals(np.vstack([top, bot])).real))


@pytest.mark.parametrize("scheme, stable", [("roeso_adrc", True), ("dob_adrc", False)])
def test_lti_stability_matches_closed_loop_eigenvalues(scheme, stable):
    # a double integrator behind an unmodelled 50 ms actuator lag, designed as s^2 with
    # beta = 1, wn = 4, eps = 0.2: ROESO-ADRC tolerates the lag, DOB+ADRC does not
    # (independent closed-loop matrices: abscissa -3.13 and +0.188)
    P = control.tf2ss(control.tf([1.0], [0.05, 1.0, 0.0, 0.0]))
    pl = Plant.from_lti(P)
    ch = Channel(
        0, 0, 2, scheme=scheme, beta=1.0, tuning=(4.0, 1.0, 0.2), reference=ConstantReference(0)
    )
    res = simulate(Scenario(pl, [ch], [StepDisturbance(0, 0.01, 1.0)], 20.0), record=False)
    want = _closed_loop_abscissa(P.A, P.B, P.C, ch.design().system())
    # measured equal to the last bit: the plant is linear, so its central differences are
    # exact to rounding, and the controller's matrices enter as they are
    assert res.spectral_abscissa == pytest.approx(want, rel=1e-12, abs=1e-14)
    assert res.stable is stable and (want < 0) is stable


def test_param_sweep_and_beta_sweep_of_a_user_plant():
    from dobadrc import grid_points, run_sweep

    sc = _scenario("pendulum", "dob_adrc")
    pts = grid_points(
        ["roeso_adrc", "dob_adrc"], [0.8, 1.0, 1.25], {"m": [0.9, 1.1]}, plant=sc.plant
    )
    rows = run_sweep(sc, pts, progress=False)
    assert len(rows) == 12 and {"ISE_th", "m", "beta_scale", "stable"} <= set(rows[0])
    one = simulate(
        sc.with_scheme("roeso_adrc").with_channels(beta_scale=1.25).replace(params={"m": 1.1}),
        record=False,
    )
    row = next(
        r for r in rows if r["scheme"] == "roeso_adrc" and r["beta_scale"] == 1.25 and r["m"] == 1.1
    )
    assert row["ISE_th"] == one.ISE("th")


@pytest.mark.parametrize(
    "kw, field",
    [
        ({"output": 3}, "output 3 out of range"),
        ({"input": 5}, "input 5 out of range"),
    ],
)
def test_bad_wiring_is_refused(kw, field):
    ch = Channel(scheme="dob_adrc", order=2, beta=1.0, tuning=(2.0, 1.0, 0.3), **kw)
    with pytest.raises(ValueError, match=field):
        Scenario(pendulum(), [ch])


def test_plant_from_nlsys_runs_compiled_like_the_library_plant():
    # the library pendulum and the same equations handed over as a python-control nlsys
    lib = pendulum()

    def upd(t, x, u, p):
        return np.array([x[1], (u[0] + u[1] - p[2] * x[1] - p[0] * p[3] * p[1] * np.sin(x[0]))
                         / (p[0] * p[1] * p[1])])  # fmt: skip

    def out(t, x, u, p):
        return np.array([x[0]])

    sys = control.nlsys(upd, out, inputs=["u", "d"], outputs=["th"], states=["th", "w"])
    pl = Plant.from_nlsys(sys, params=dict(zip(lib.param_names, lib.params, strict=True)))
    assert pl.compiled
    ch = Channel(0, 0, 2, scheme="dob_adrc", beta=4.0, tuning=(6.0, 1.0, 0.2),
                 reference=RestToRest(0.0, 0.5, 0.5, 2.5))  # fmt: skip
    a = simulate(Scenario(pl, [ch], [StepDisturbance(1, 0.1, 3.0)], 4.0), record=False)
    b = simulate(Scenario(lib, [ch], [StepDisturbance(1, 0.1, 3.0)], 4.0), record=False)
    assert a.engine == "fast" and a.ISE(0) == pytest.approx(b.ISE(0), rel=1e-9)


@pytest.mark.parametrize("kw", [{}, {"limit": 3.0, "rate_limit": 50.0}, {"delay": True}])
def test_sampled_user_plant_fast_equals_discrete_controller_reference(kw):
    # the compiled sampled driver against the public DiscreteController objects stepped per
    # sample with scipy between samples (one sample step implementation for both)
    ch = Channel(0, 0, 2, scheme="dob_adrc", beta=4.0, tuning=(5.0, 1.0, 0.25),
                 reference=RestToRest(0.0, 0.5, 0.5, 2.5), sample_time=0.01, **kw)  # fmt: skip
    sc = Scenario(pendulum(), [ch], [StepDisturbance(1, 0.2, 3.0)], 4.0, TIGHT)
    fast = simulate(sc, record=False)
    ref = simulate(sc, "reference", record=False)
    assert fast.completed and ref.completed
    assert fast.ISE(0) == pytest.approx(ref.ISE(0), rel=1e-6)
    scale = np.max(np.abs(ref.holds), axis=0)
    assert np.all(np.abs(fast.holds - ref.holds) <= 1e-6 * scale)
    if "limit" in kw:
        assert np.max(np.abs(fast.holds[:, 0, 0])) <= 3.0 + 1e-12


def test_result_signals_to_pandas_and_metrics():
    sc = _scenario("pendulum", "roeso_adrc")
    r = simulate(sc)
    df = r.to_pandas()
    assert df.index.name == "t" and len(df) == r.t.size
    assert {"th", "w", "u", "d", "th.y", "th.r", "th.e", "th.u", "th.input", "th.z"} <= set(df)
    np.testing.assert_allclose(df["th.e"], df["th.y"] - df["th.r"], atol=1e-12)
    np.testing.assert_allclose(df["th.y"], df["th"])  # the output is the angle
    m = r.metrics()["th"]
    assert m["final_error"] == pytest.approx(df["th.e"].iloc[-1])
    assert m["IAE"] > 0 and m["peak_error"] >= abs(m["final_error"])


def test_a_batch_refuses_members_that_do_not_share_references():
    # one kernel call reads the first member's references for every member: members with
    # other references would silently run the first one's (found by a lane-engine test)
    from dobadrc.loop import build
    from dobadrc.simulation import run_batch

    pl = pendulum()
    setups = [
        build(Scenario(pl, [Channel(0, 0, 2, scheme="roeso_adrc", beta=4.0, tuning=(5.0, 1.0, 0.3),
                                    reference=RestToRest(0.0, y, 0.5, 2.0, r=3))], (), 3.0))
        for y in (0.3, 0.4)
    ]  # fmt: skip
    with pytest.raises(ValueError, match="they differ in ref_par"):
        run_batch(setups)
    same = [build(setups[0].scenario), build(setups[0].scenario)]
    a, b = run_batch(same)  # equal references in separate arrays are accepted
    assert a.ISE(0) == b.ISE(0) and a.completed
