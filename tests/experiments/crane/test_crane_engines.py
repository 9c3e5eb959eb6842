"""Fast (compiled Dormand-Prince) and reference (scipy DOP853) engines on the crane; batches."""

import numpy as np
import pytest

from dobadrc.experiments.crane import CraneScenario as Scenario
from dobadrc.experiments.crane import crane_sweep
from dobadrc.experiments.crane import simulate_crane as simulate
from dobadrc.studies import SweepPoint, grid_points, monte_carlo_points, parse_range
from dobadrc.studies._sweep import _fast_batch


@pytest.mark.parametrize("beta_scale", [1.0, 0.5, 1.5])
@pytest.mark.parametrize("scheme", ["roeso_adrc", "dob_adrc"])
def test_fast_and_reference_agree(scheme, beta_scale):
    sc = Scenario(beta_scale=beta_scale)
    ref = simulate(sc, scheme, "reference", record=False, rtol=1e-10, atol=1e-10)
    fast = simulate(sc, scheme, "fast", record=False, rtol=1e-10, atol=1e-10)
    assert ref.completed and fast.completed
    assert fast.ISE("y1") == pytest.approx(ref.ISE("y1"), rel=1e-6)
    assert fast.ISE("y2") == pytest.approx(ref.ISE("y2"), rel=1e-6)
    np.testing.assert_allclose(fast.final_state[:6], ref.final_state[:6], rtol=1e-6, atol=1e-7)


def test_reference_engine_records_and_reports_divergence():
    r = simulate(Scenario(beta_scale=0.2), "roeso_adrc", "reference")
    assert not r.stable and r.t_end < 12.0 and "range" in r.status
    assert r.t[-1] <= r.t_end and np.all(np.isfinite(r.states))


def test_dense_output_tableau_matches_scipy():
    # the kernel's DP5 coefficients are the standard ones (cross-checked with scipy's RK45)
    from scipy.integrate._ivp.rk import RK45

    from dobadrc.simulation import _integrator as K

    np.testing.assert_allclose(K._P, RK45.P, rtol=1e-15)
    np.testing.assert_allclose(K._E, RK45.E, rtol=1e-15)
    np.testing.assert_allclose(K._B, RK45.B, rtol=1e-15)


def test_dense_output_matches_step_endpoints():
    sc = Scenario()
    r = simulate(sc, "dob_adrc", record=True)
    r2 = simulate(sc.replace(T=7.3), "dob_adrc", record=False)
    # the state at t = 7.3 from dense output equals a run ending exactly there
    k = np.argmin(np.abs(r.t - 7.3))
    assert abs(r.t[k] - 7.3) < 1e-12
    np.testing.assert_allclose(r.states[k, :6], r2.final_state[:6], rtol=1e-6, atol=1e-8)


def test_batch_member_equals_single_run():
    sc = Scenario()
    pts = [
        SweepPoint("roeso_adrc", 0.8),
        SweepPoint("dob_adrc", 1.2),
        SweepPoint("dob_adrc", 1.0, {"m2": 55.0}),
    ]
    batch = _fast_batch(sc.to_scenario(), pts, None, None)
    for p, b in zip(pts, batch, strict=True):
        crane = sc.crane.replace(**p.params) if p.params else None
        one = simulate(sc.replace(beta_scale=p.beta_scale), p.scheme, record=False, crane=crane)
        np.testing.assert_array_equal(b.final_state, one.final_state)


def test_unstable_member_leaves_others_unchanged():
    sc = Scenario().to_scenario()
    good = [SweepPoint("dob_adrc", 1.0), SweepPoint("roeso_adrc", 1.3)]
    alone = _fast_batch(sc, good, None, None)
    mixed = _fast_batch(sc, [good[0], SweepPoint("roeso_adrc", 0.2), good[1]], None, None)
    assert not mixed[1].stable
    for a, m in zip(alone, (mixed[0], mixed[2]), strict=True):
        np.testing.assert_array_equal(a.final_state, m.final_state)


def test_sweep_rows_csv_and_grids(tmp_path):
    pts = grid_points(["dob_adrc"], [0.5, 1.0], {"k": [700.0, 900.0]})
    assert len(pts) == 4
    path = tmp_path / "s.csv"
    rows = crane_sweep(Scenario(), pts, progress=False, csv_path=str(path))
    lines = path.read_text().splitlines()
    assert lines[0].startswith("scheme,beta_scale,k,ISE_y1,ISE_y2,stable")
    assert len(lines) == 5 and not (tmp_path / "s.csv.partial").exists()
    assert {r["k"] for r in rows} == {700.0, 900.0}
    # reference engine gives the same rows within tolerance
    ref = crane_sweep(Scenario(), pts[:1], engine="reference", progress=False)
    assert ref[0]["ISE_y1"] == pytest.approx(rows[0]["ISE_y1"], rel=1e-5)
    nominal = Scenario().crane.as_dict()
    mc = monte_carlo_points(
        ["dob_adrc"], [1.0], 3, seed=1, spread=0.1, names=["M", "k"], nominal=nominal
    )
    assert len(mc) == 3 and all(0.9 * 400 <= p.params["M"] <= 1.1 * 400 for p in mc)
    assert mc == monte_carlo_points(
        ["dob_adrc"], [1.0], 3, seed=1, spread=0.1, names=["M", "k"], nominal=nominal
    )
    np.testing.assert_allclose(parse_range("0.5:1.5:3"), [0.5, 1.0, 1.5])
    for bad in ("1:2", "a:b:c", "1:2:0"):
        with pytest.raises(ValueError):
            parse_range(bad)
    with pytest.raises(ValueError, match="unknown plant parameter"):
        grid_points(["dob_adrc"], [1.0], {"mass": [1.0]}, plant=Scenario().plant())


@pytest.mark.parametrize("scheme", ["roeso_adrc", "dob_adrc"])
@pytest.mark.parametrize("kw", [{}, {"disturbance": "voltage"}, {"with_motors": False}])
def test_loop_rhs_equals_independent_numpy_rhs(scheme, kw):
    """The compiled loop RHS against one written here from the design objects and the
    crane's numpy ``state_derivative`` (independent of the engine's arrays)."""
    from dobadrc.loop import build
    from dobadrc.loop._rhs import loop_rhs_arrays, make_work
    from dobadrc.plants.crane import state_derivative

    sc = Scenario(**kw)
    setup = build(sc.to_scenario(scheme))
    f, h = setup.scenario.plant.kernels()
    l1, l2 = setup.systems
    ch1, ch2 = setup.scenario.channels
    p = setup.run.p
    r1, r3 = p[-6:-3], p[-3:]
    off = setup.run.off
    rng = np.random.default_rng(0)
    w = make_work(setup.shared, setup.run.ns)
    for t in (0.3, 2.5, 5.5, 9.0):
        s = np.zeros(setup.run.ns)
        s[:6] = rng.uniform(-0.5, 0.5, 6)
        s[6 : off[2]] = rng.uniform(-2, 2, off[2] - 6)
        ds = np.empty_like(s)
        loop_rhs_arrays(t, s, ds, f, h, setup.shared, setup.run, w)
        # independent evaluation
        q = s[:3]
        e1 = r1 @ q - ch1.reference(t)[0]
        e2 = r3 @ q - ch2.reference(t)[0]
        x1, x2 = s[off[0] : off[1]], s[off[1] : off[2]]
        u1 = l1.C[0] @ x1 + l1.D[0, 0] * e1
        u2 = l2.C[0] @ x2 + l2.D[0, 0] * e2
        E2 = ch1.reference(t, 2)[2] / ch1.effective_beta + u1
        E1 = ch2.reference(t, 4)[4] / ch2.effective_beta + u2
        w_ = np.exp(-(np.sin(0.2 * t) ** 2)) * np.sin(4 * t) * np.cos(t)
        d1, d2 = 10 * w_ + 5 * (t >= 5), w_ + 0.5 * (t >= 5)
        F = tau = 0.0
        if not sc.with_motors:
            F, tau = E2 + d1, E1 + d2
        elif sc.disturbance == "voltage":
            E1, E2 = E1 + d2, E2 + d1
        else:
            F, tau = d1, d2
        want = np.zeros_like(s)
        want[:6] = state_derivative(p, s[:6], E1, E2, F, tau, motors=sc.motor_model)
        want[off[0] : off[1]] = l1.A @ x1 + l1.B @ [e1, u1]
        want[off[1] : off[2]] = l2.A @ x2 + l2.B @ [e2, u2]
        want[off[2] :] = e1 * e1, e2 * e2
        np.testing.assert_allclose(ds, want, rtol=1e-12, atol=1e-9)


def test_batch_results_do_not_depend_on_batch_size_chunks_or_threads():
    # issue 14: a Monte Carlo's rows are the same bits whatever the batch layout: all 12 runs
    # in one kernel call on 1 or 2 threads, in chunks of 5, or each run alone
    import numba

    base = Scenario(T=7.0).to_scenario()
    nominal = dict(zip(base.plant.param_names, base.plant_params(), strict=True))
    pts = monte_carlo_points(
        ("roeso_adrc", "dob_adrc"), [1.0], 6, seed=5, spread=0.1, names=["m2", "k"], nominal=nominal
    )

    def key(results):
        return [(r.status, r.n_rhs, r.final_state.tobytes()) for r in results]

    threads = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one_thread = key(_fast_batch(base, pts, None, None))
    finally:
        numba.set_num_threads(threads)
    whole = key(_fast_batch(base, pts, None, None))
    chunks = [
        x for i in range(0, len(pts), 5) for x in key(_fast_batch(base, pts[i : i + 5], None, None))
    ]
    alone = [x for p in pts for x in key(_fast_batch(base, [p], None, None))]
    assert len(whole) == 12 and whole == one_thread == chunks == alone


def test_a_diverging_member_does_not_disturb_its_neighbours():
    # one kernel call: stable, diverging (beta scale 0.1: DOB+ADRC's interval starts at
    # 0.398, docs/guide/schemes.rst), stable; each member the same bits as the run alone
    base = Scenario(T=6.0).to_scenario()
    pts = [SweepPoint("dob_adrc", s) for s in (1.0, 0.1, 1.5)]
    together = _fast_batch(base, pts, None, None)
    assert [r.completed for r in together] == [True, False, True]
    assert together[1].status != "completed"
    for p, r in zip(pts, together, strict=True):
        alone = _fast_batch(base, [p], None, None)[0]
        assert (r.status, r.n_rhs, r.t_end) == (alone.status, alone.n_rhs, alone.t_end)
        assert r.final_state.tobytes() == alone.final_state.tobytes()
