"""Sampled-data controllers: discretisation, direct design, the per-sample object."""

import control
import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment

from dobadrc.analysis import max_stable_sample_time, sampled_loop, spectral_radius
from dobadrc.design import (
    DOBADRC,
    ROESOADRC,
    DiscreteController,
    Tuning,
    chain_zoh,
    direct_design,
    discretize,
    discretize_controller,
    polynomial_from_poles,
    tuning_from_paper,
)
from dobadrc.design.discrete import solve_limited

# distinct poles, so eigenvalues can be matched one to one
TUN = Tuning(
    polynomial_from_poles([-6.0, -7 + 3j, -7 - 3j, -9.0]),
    polynomial_from_poles([-1.0, -1.5 + 1j, -1.5 - 1j, -2.0]),
)
TUN2 = Tuning(polynomial_from_poles([-6.0, -8.0]), polynomial_from_poles([-1.0, -2.0]))


def _cl_poly_points(A, roots_z, pts):
    got = np.array([np.linalg.det(z * np.eye(A.shape[0]) - A) for z in pts])
    ref = np.array([np.prod(z - roots_z) for z in pts])
    return np.max(np.abs(got - ref) / np.abs(ref))


def test_chain_zoh_is_matrix_exponential():
    from scipy.linalg import expm

    n, Ts = 4, 0.3
    A = np.eye(n, k=1)
    b = np.zeros(n)
    b[-1] = 1
    Phi, gam = chain_zoh(n, Ts)
    np.testing.assert_allclose(Phi, expm(A * Ts), rtol=1e-14)
    M = expm(np.block([[A, b[:, None]], [np.zeros((1, n + 1))]]) * Ts)  # Van Loan
    np.testing.assert_allclose(gam, M[:n, n], rtol=1e-14)


@pytest.mark.parametrize("scheme", ["roeso_adrc", "dob_adrc"])
@pytest.mark.parametrize("n, tun", [(2, TUN2), (4, TUN), (1, Tuning([1.0, 5.0], [1.0, 1.0]))])
@pytest.mark.parametrize("Ts", [1e-4, 0.01, 0.2, 1.0])
def test_direct_design_poles_are_exactly_mapped(scheme, n, tun, Ts):
    beta = 3.0
    d = direct_design(scheme, n, beta, tuning=tun, Ts=Ts)
    A = sampled_loop(d, n, beta)[0]
    s_roots = np.concatenate(
        [np.roots(tun.p_o), np.roots(tun.p_c)]
        + ([np.roots(tun.p_o)] if scheme == "dob_adrc" else [])
    )
    z = np.exp(s_roots * Ts)
    pts = np.array([0.3 + 0.4j, 1.0 + 1e-3j, -0.5, 0.999])
    assert _cl_poly_points(A, z, pts) < 1e-8


@pytest.mark.parametrize("method", ["zoh", "tustin", "euler"])
@pytest.mark.parametrize("cls", [ROESOADRC, DOBADRC])
def test_emulated_poles_approach_mapped_poles(method, cls):
    c = cls(4, 2.0, TUN)
    s_ref = np.concatenate(
        [np.roots(TUN.p_o), np.roots(TUN.p_c)] + ([np.roots(TUN.p_o)] if cls is DOBADRC else [])
    )
    errs, coef = [], []
    c_ref = np.poly(s_ref).real
    for Ts in (1e-3, 1e-4, 1e-5):
        A = sampled_loop(discretize_controller(c, Ts, method), 4, 2.0)[0]
        s_eq = np.log(np.linalg.eigvals(A).astype(complex)) / Ts  # s-plane equivalents
        cost = np.abs(s_eq[:, None] - s_ref[None, :])
        r, k = linear_sum_assignment(cost)
        errs.append(np.max(cost[r, k]) / np.max(np.abs(s_ref)))
        coef.append(np.max(np.abs(np.poly(s_eq).real - c_ref) / np.abs(c_ref)))
    # They converge monotonically. The clustered (ROESO) and repeated (DOB+ADRC: p_o twice)
    # observer poles make the roots ill-conditioned (DOB pairs split like sqrt(Ts)), so the
    # tight check is on the characteristic polynomial's coefficients, which converge like Ts.
    assert errs[0] > errs[1] > errs[2]
    assert coef[0] > coef[1] > coef[2] and coef[2] < 1e-2  # ZOH 5e-3, Tustin 1e-3 measured
    assert coef[1] / coef[2] > 5  # about one order per decade of Ts


@pytest.mark.parametrize("scheme", ["roeso_adrc", "dob_adrc"])
@pytest.mark.parametrize("method", ["zoh", "tustin", "euler"])
def test_stability_limit_independent_check(scheme, method):
    c = (ROESOADRC if scheme == "roeso_adrc" else DOBADRC)(
        4, 80.0, tuning_from_paper(4, 12, 1.5, eps=0.3)
    )
    r = max_stable_sample_time(c, method)
    ts = r["max_stable_sample_time"]
    assert np.isfinite(ts)
    # independent check: python-control's own feedback of the discretised controller and the
    # ZOH-sampled plant beta / s^4 (c2d), poles at the limit (reported from the stable side)
    # and 1e-6 relative above it (the limit's stated accuracy)
    for factor, stable in ((0.999, True), (1.0, True), (1 + 1e-6, False)):
        T = ts * factor
        P = control.c2d(
            control.ss(np.eye(4, k=1), [[0], [0], [0], [80.0]], [[1, 0, 0, 0]], 0), T, "zoh"
        )  # python-control's ZOH of beta/s^4 (not chain_zoh)
        d = discretize_controller(c, T, method)
        Ap, Bp, Cp = P.A, P.B[:, 0], P.C[0]
        g = 1.0 / (1.0 - d.D[0, 1])  # u = g (C x_c + D_e e): the algebraic loop solved
        ku_x, ku_e = g * d.C[0], g * d.D[0, 0] * Cp
        top = np.hstack([Ap + np.outer(Bp, ku_e), np.outer(Bp, ku_x)])
        bot = np.hstack(
            [
                np.outer(d.Gamma[:, 0], Cp) + np.outer(d.Gamma[:, 1], ku_e),
                d.Phi + np.outer(d.Gamma[:, 1], ku_x),
            ]
        )
        loop = control.ss(
            np.vstack([top, bot]), np.zeros((top.shape[1], 1)), np.zeros((1, top.shape[1])), 0, T
        )
        rho = np.max(np.abs(np.linalg.eigvals(loop.A)))
        assert (rho < 1.0) == stable, (T, rho)


def test_no_limit_is_claimed_where_the_discretisation_cannot_be_evaluated():
    # LESO-ADRC n = 5 (wn 12, eps 0.1), Tustin: from Ts ~ 4.4e-5 s the bilinear solve is near
    # singular and the discretisation refuses; the loop is stable on every Ts evaluated
    from dobadrc.design import design_from_paper

    c = design_from_paper("leso_adrc", 5, 1.0, wn=12.0, zeta=1.0, eps=0.1)
    r = max_stable_sample_time(c, "tustin")
    assert r["max_stable_sample_time"] is None
    assert "cannot be evaluated" in r["evaluation_error"]
    edge = r["evaluation_stops_at"]
    with pytest.raises(ValueError, match="cannot be evaluated"):
        discretize_controller(c, edge * (1 + 1e-6), "tustin")
    assert np.isfinite(discretize_controller(c, edge * (1 - 1e-6), "tustin").Phi).all()
    d = discretize_controller(c, r["stable_up_to"], "tustin")
    assert spectral_radius(sampled_loop(d, 5, 1.0)[0]) < 1.0


def test_direct_design_has_no_limit():
    c = DOBADRC(4, 80.0, tuning_from_paper(4, 12, 1.5, eps=0.3))
    assert max_stable_sample_time(c, "direct")["max_stable_sample_time"] == np.inf


def test_step_equals_forced_response_of_exported_system():
    rng = np.random.default_rng(3)
    for method in ("zoh", "tustin", "euler", "direct"):
        d = discretize_controller(DOBADRC(2, 2.0, TUN2), 0.01, method)
        dc = DiscreteController(d)
        e = rng.normal(size=200)
        u_app = rng.normal(size=200)  # an external applied input (e.g. from a limiter)
        u = np.array([dc.step(ek, uk) for ek, uk in zip(e, u_app, strict=True)])
        sys = d.to_control()
        assert sys.dt == 0.01 and sys.input_labels == ["e", "u_applied"]
        resp = control.forced_response(sys, np.arange(200) * 0.01, np.vstack([e, u_app]))
        np.testing.assert_allclose(u, resp.outputs[0], rtol=1e-12, atol=1e-12)


def test_algebraic_loop_solved_exactly():
    d = discretize_controller(ROESOADRC(2, 2.0, TUN2), 0.01, "tustin")
    assert d.D[0, 1] != 0.0  # Tustin: u_applied feeds through
    dc = DiscreteController(d)
    u = dc.step(0.3)
    # the command satisfies u = C x0 + D [e, u] with x0 = 0
    assert u == pytest.approx(d.D[0, 0] * 0.3 + d.D[0, 1] * u, rel=1e-14)
    # with limits: the applied input is clipped and the command is consistent with it
    assert solve_limited(5.0, 0.5, -1.0, 1.0) == (5.5, 1.0)
    assert solve_limited(0.4, 0.5, -1.0, 1.0) == (0.8, 0.8)


def test_limits_rate_delay_reset_state_bumpless():
    d = discretize_controller(ROESOADRC(2, 2.0, TUN2), 0.01, "zoh")
    dc = DiscreteController(d, u_min=-1.0, u_max=1.0, rate=10.0)
    dc.step(100.0)
    assert abs(dc.u_prev) == pytest.approx(0.1)  # rate 10/s * 0.01 s from 0
    dc.reset()
    assert np.all(dc.state == 0) and dc.u_prev == 0.0
    dc.state = np.ones(d.nstates)
    with pytest.raises(ValueError):
        dc.state = np.ones(d.nstates + 1)
    delayed = DiscreteController(d, delay=True)
    first = delayed.step(1.0)
    assert delayed.u_prev == 0.0 and delayed.pending == first  # applied one sample later
    b = DiscreteController(d)
    b.bumpless(0.0, 0.7)
    outs = [b.step(0.0) for _ in range(5)]
    np.testing.assert_allclose(outs, 0.7, rtol=1e-9)  # starts at u0 and stays there
    with pytest.raises(ValueError):
        DiscreteController(d, u_min=1.0, u_max=0.0)
    with pytest.raises(ValueError):
        DiscreteController(d, observer_input="x")


def test_tustin_prewarp_matches_at_w0():
    c = ROESOADRC(2, 1.0, TUN2)
    lin = c.system().close_loop("u", "u_applied")
    w0, Ts = 5.0, 0.1
    d = discretize(lin, Ts, "tustin", prewarp=w0)
    H_d = d.frequency_response([w0])[0, 0, 0]
    H_c = lin.frequency_response([w0])[0, 0, 0]
    assert H_d == pytest.approx(H_c, rel=1e-10)
    with pytest.raises(ValueError, match="prewarp"):
        discretize(lin, Ts, "zoh", prewarp=w0)
    with pytest.raises(ValueError, match="w0\\*Ts < pi"):
        discretize(lin, Ts, "tustin", prewarp=40.0)
    with pytest.raises(ValueError, match="Ts"):
        discretize(lin, -1.0)
    with pytest.raises(ValueError, match="discretization must be one of"):
        discretize_controller(c, 0.1, "bilinear")


def test_spectral_radius_inf_on_nan():
    assert spectral_radius(np.array([[np.nan]])) == np.inf


def _mp_tustin_radius(controller, Ts, dps=60):
    """max |z| of the Tustin-sampled loop on the ZOH chain e'' = beta u, built from the
    controller's transfer function in mpmath arithmetic (no state space, no float64 rounding
    in the loop matrix): 1 - G(z) H(z) = 0 with G = beta Ts^2 (z + 1) / (2 (z - 1)^2)."""
    import mpmath

    mpmath.mp.dps = dps

    def mul(p, q):
        out = [mpmath.mpf(0)] * (len(p) + len(q) - 1)
        for i, a in enumerate(p):
            for j, b in enumerate(q):
                out[i + j] += a * b
        return out

    def add(p, q):
        n = max(len(p), len(q))
        p = [mpmath.mpf(0)] * (n - len(p)) + p
        q = [mpmath.mpf(0)] * (n - len(q)) + q
        return [a + b for a, b in zip(p, q, strict=True)]

    def power(p, k):
        out = [mpmath.mpf(1)]
        for _ in range(k):
            out = mul(out, p)
        return out

    h = controller.e_to_u()
    num = [mpmath.mpf(float(c)) for c in h.num]
    den = [mpmath.mpf(float(c)) for c in h.den]
    m = len(den) - 1
    k = 2 / mpmath.mpf(Ts)
    zm1, zp1 = [mpmath.mpf(1), mpmath.mpf(-1)], [mpmath.mpf(1), mpmath.mpf(1)]

    def tustin(p):  # p(k (z-1)/(z+1)) (z+1)^m
        out = [mpmath.mpf(0)]
        deg = len(p) - 1
        for i, c in enumerate(p):
            j = deg - i
            term = mul(power(zm1, j), power(zp1, m - j))
            out = add(out, [c * k**j * t for t in term])
        return out

    Hn, Hd = tustin(num), tustin(den)
    beta = mpmath.mpf(controller.beta)
    Gn = [beta * mpmath.mpf(Ts) ** 2 / 2 * c for c in zp1]
    Gd = power(zm1, 2)
    char = add(mul(Gd, Hd), [-c for c in mul(Gn, Hn)])
    roots = mpmath.polyroots(char, maxsteps=500, extraprec=400)
    return max(abs(r) for r in roots)


@pytest.mark.parametrize(
    "scheme, wn, eps",
    [("dob_adrc", 4.0, 1e-4), ("roeso_adrc", 4.0, 1e-4), ("dob_adrc", 200.0, 0.05)],
)
def test_max_stable_ts_agrees_with_a_high_precision_scan(scheme, wn, eps):
    # issue 10: at eps = 1e-4 the search used to claim 2.5e-9 s (rounding of |eig| near 1)
    from dobadrc.design import design_from_paper

    c = design_from_paper(scheme, 2, 1.0, wn=wn, zeta=1.0, eps=eps)
    r = max_stable_sample_time(c, "tustin")
    ts = r["max_stable_sample_time"]
    assert ts > 1e3 * r["scan"][0]  # not a glitch at the bottom of the scan
    # independent: the loop's characteristic polynomial in 60-digit arithmetic
    assert _mp_tustin_radius(c, 1.01 * ts) > 1
    for t in np.geomspace(r["scan"][0], 0.99 * ts, 8):
        assert _mp_tustin_radius(c, t) < 1, t
