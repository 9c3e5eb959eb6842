"""Fast (compiled Dormand-Prince) and reference (scipy DOP853) engines; batches."""

import numpy as np
import pytest

from dobadrc.simulation import Scenario, grid_points, run_sweep, simulate
from dobadrc.simulation.sweep import SweepPoint, _fast_batch, monte_carlo_points, parse_range


@pytest.mark.parametrize("beta_scale", [1.0, 0.5, 1.5])
@pytest.mark.parametrize("scheme", ["roeso_adrc", "dob_adrc"])
def test_fast_and_reference_agree(scheme, beta_scale):
    sc = Scenario(beta_scale=beta_scale)
    ref = simulate(sc, scheme, "reference", record=False, rtol=1e-11, atol=1e-11)
    fast = simulate(sc, scheme, "fast", record=False)
    assert ref.completed and fast.completed
    assert fast.ISE_y1 == pytest.approx(ref.ISE_y1, rel=1e-6)
    assert fast.ISE_y2 == pytest.approx(ref.ISE_y2, rel=1e-6)
    np.testing.assert_allclose(fast.final_state[:6], ref.final_state[:6], rtol=1e-6, atol=1e-7)


def test_reference_engine_records_and_reports_divergence():
    r = simulate(Scenario(beta_scale=0.2), "roeso_adrc", "reference")
    assert not r.stable and r.t_end < 12.0 and "range" in r.status
    assert r.t[-1] <= r.t_end and np.all(np.isfinite(r.states))


def test_dense_output_tableau_matches_scipy():
    # the kernel's DP5 coefficients are the standard ones (cross-checked with scipy's RK45)
    from scipy.integrate._ivp.rk import RK45

    from dobadrc.simulation import kernel as K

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
    batch = _fast_batch(sc, pts, sc.solver.rtol, sc.solver.atol)
    for p, b in zip(pts, batch, strict=True):
        crane = sc.crane.replace(**p.crane) if p.crane else None
        one = simulate(sc.replace(beta_scale=p.beta_scale), p.scheme, record=False, crane=crane)
        np.testing.assert_allclose(b.final_state, one.final_state, rtol=1e-12, atol=0)


def test_unstable_member_leaves_others_unchanged():
    sc = Scenario()
    good = [SweepPoint("dob_adrc", 1.0), SweepPoint("roeso_adrc", 1.3)]
    alone = _fast_batch(sc, good, sc.solver.rtol, sc.solver.atol)
    mixed = _fast_batch(
        sc, [good[0], SweepPoint("roeso_adrc", 0.2), good[1]], sc.solver.rtol, sc.solver.atol
    )
    assert not mixed[1].stable
    for a, m in zip(alone, (mixed[0], mixed[2]), strict=True):
        np.testing.assert_array_equal(a.final_state, m.final_state)


def test_sweep_rows_csv_and_grids(tmp_path):
    pts = grid_points(["dob_adrc"], [0.5, 1.0], {"k": [700.0, 900.0]})
    assert len(pts) == 4
    path = tmp_path / "s.csv"
    rows = run_sweep(Scenario(), pts, progress=False, csv_path=str(path))
    lines = path.read_text().splitlines()
    assert lines[0].startswith("scheme,beta_scale,k,ISE_y1,ISE_y2,stable")
    assert len(lines) == 5 and not (tmp_path / "s.csv.partial").exists()
    assert {r["k"] for r in rows} == {700.0, 900.0}
    # reference engine gives the same rows within tolerance
    ref = run_sweep(Scenario(), pts[:1], engine="reference", progress=False)
    assert ref[0]["ISE_y1"] == pytest.approx(rows[0]["ISE_y1"], rel=1e-5)
    mc = monte_carlo_points(["dob_adrc"], [1.0], 3, seed=1, spread=0.1)
    assert len(mc) == 3 and all(0.9 * 400 <= p.crane["M"] <= 1.1 * 400 for p in mc)
    assert mc == monte_carlo_points(["dob_adrc"], [1.0], 3, seed=1, spread=0.1)
    np.testing.assert_allclose(parse_range("0.5:1.5:3"), [0.5, 1.0, 1.5])
    for bad in ("1:2", "a:b:c", "1:2:0"):
        with pytest.raises(ValueError):
            parse_range(bad)
    with pytest.raises(ValueError, match="unknown crane parameter"):
        grid_points(["dob_adrc"], [1.0], {"mass": [1.0]})


@pytest.mark.parametrize("scheme", ["roeso_adrc", "dob_adrc"])
@pytest.mark.parametrize("kw", [{}, {"disturbance": "force"}, {"with_motors": False}])
def test_kernel_rhs_equals_independent_numpy_rhs(scheme, kw):
    from dobadrc.simulation import build_run
    from dobadrc.simulation import kernel as K
    from dobadrc.simulation.numpy_rhs import make_numpy_rhs

    setup = build_run(Scenario(**kw), scheme)
    f = make_numpy_rhs(setup)
    rng = np.random.default_rng(0)
    ds = np.empty(K.NS)
    for t in (0.3, 2.5, 5.5, 9.0):
        s = np.zeros(K.NS)
        s[:6] = rng.uniform(-0.5, 0.5, 6)
        s[setup.active[6:]] = rng.uniform(-2, 2, setup.active.size - 6)
        K.loop_rhs(t, s, ds, setup.p, setup.cv, setup.g, *setup.psi)
        np.testing.assert_allclose(ds, f(t, s), rtol=1e-12, atol=1e-9)
