"""LESO-ADRC (the full-order linear ADRC baseline): separation, classical form, estimates,
discrete versions.

Independent sources: the closed loop is built from the state-space realisation and the
integrator chain only (:func:`nominal_loop`), and the classical form is derived by sympy from
the observer and control-law equations written out in the Laplace domain below.
"""

import control
import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from dobadrc.analysis import nominal_loop, sampled_loop
from dobadrc.design import (
    LESOADRC,
    ROESOADRC,
    DiscreteController,
    LESOTuning,
    design_from_paper,
    direct_design,
    discretize_controller,
    polynomial_from_poles,
)

from .strategies import hurwitz_poles


def _char_poly_error(A, roots, pts):
    """max relative |det(pI - A) - prod(p - roots)| over points p (robust for clustered roots)."""
    got = np.array([np.linalg.det(p * np.eye(A.shape[0]) - A) for p in pts])
    ref = np.array([np.prod(p - roots) for p in pts])
    return np.max(np.abs(got - ref) / np.abs(ref))


@st.composite
def leso_tunings(draw, n):
    p_c = polynomial_from_poles(draw(hurwitz_poles(n)))
    p_o = polynomial_from_poles(draw(hurwitz_poles(n + 1, lo=1.0, hi=8.0)))
    return LESOTuning(p_c, p_o)


@pytest.mark.parametrize("n", [1, 2, 3, 4, 5])
@settings(max_examples=15, deadline=None)
@given(data=st.data())
def test_separation_closed_loop_is_p_o_times_p_c(n, data):
    t = data.draw(leso_tunings(n))
    beta = data.draw(st.sampled_from([0.5, 2.0, -3.0]))
    c = LESOADRC(n, beta, t)
    A = nominal_loop(c).A  # chain + observer + law, from the realisation only
    roots = np.concatenate([np.roots(t.p_o), np.roots(t.p_c)])
    pts = np.array([0.7j, 2.5 + 1j, -0.1 + 5j, 11.0])
    assert _char_poly_error(A, roots, pts) < 1e-8
    np.testing.assert_allclose(c.closed_loop_polynomial(), np.poly(roots).real, rtol=1e-12)


def sympy_leso_e_to_u(n, ell, k):
    """u/e of LESO-ADRC, from x^' = A x^ + b beta u + l (e - x^_1) and the law (Laplace)."""
    s, E, beta = sp.symbols("s E beta")
    X = sp.symbols(f"x1:{n + 2}")  # x^_1 .. x^_(n+1)
    U = sp.Symbol("U")
    eqs = []
    for i in range(n + 1):
        nxt = X[i + 1] if i < n else 0
        drive = beta * U if i == n - 1 else 0
        eqs.append(sp.Eq(s * X[i], nxt + drive + ell[i] * (E - X[0])))
    eqs.append(sp.Eq(beta * U, -(sum(k[i] * X[i] for i in range(n)) + X[n])))
    sol = sp.solve(eqs, list(X) + [U], dict=True)[0]
    return sp.together(sol[U] / E), s, beta


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_e_to_u_equals_sympy_derivation(n):
    t = LESOTuning.from_bandwidths(n, wc=1.5, wo=6.0)
    ell = [sp.nsimplify(v, rational=True) for v in t.observer_gains]
    k = [sp.nsimplify(v, rational=True) for v in t.gains]
    H, s, beta = sympy_leso_e_to_u(n, ell, k)
    H = H.subs(beta, sp.Rational(2))
    num, den = sp.fraction(sp.cancel(H))
    den_p = sp.Poly(den, s)
    lead = den_p.LC()
    num_c = np.array([float(v / lead) for v in sp.Poly(num, s).all_coeffs()])
    den_c = np.array([float(v / lead) for v in den_p.all_coeffs()])
    ours = LESOADRC(n, 2.0, t).e_to_u()
    np.testing.assert_allclose(ours.den, den_c, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(ours.num, num_c, rtol=1e-12)
    # strictly proper of order n + 1, with an integrator (den(0) = 0)
    assert den_p.degree() == n + 1 and sp.Poly(num, s).degree() <= n and den_p.eval(0) == 0


@pytest.mark.parametrize("n", [1, 2, 4])
def test_state_space_with_u_applied_equals_transfer_function(n):
    c = LESOADRC(n, 1.7, LESOTuning.from_paper(n, 1.2, 0.8, 0.25))
    sys = c.system().close_loop("u", "u_applied")
    pts = np.array([0.2j, 1.0j, 3.0 + 2.0j, 40.0j])
    ss = [sys.C[0] @ np.linalg.solve(p * np.eye(sys.nstates) - sys.A, sys.B[:, 0]) for p in pts]
    np.testing.assert_allclose(ss, c.e_to_u()(pts), rtol=1e-10)
    np.testing.assert_allclose(-1.7 * c.e_to_u()(pts), c.C()(pts), rtol=1e-13)


@pytest.mark.parametrize("n", [1, 2, 3])
def test_constant_disturbance_estimate_converges(n):
    c = LESOADRC(n, 2.0, LESOTuning.from_bandwidths(n, wc=1.0, wo=5.0))
    loop = nominal_loop(c).to_control()
    t = np.linspace(0.0, 30.0, 3001)
    xi = 0.7 * np.ones_like(t)
    r = control.forced_response(loop, t, xi)
    z = r.outputs[list(loop.output_labels).index("z")]
    e = r.outputs[0]
    assert abs(z[-1] - 0.7) < 1e-6  # z -> xi
    assert abs(e[-1]) < 1e-6  # and the error returns to zero (e/xi has a zero at s = 0)
    np.testing.assert_allclose(c.z_xi()(1e-9), 1.0, rtol=1e-8)


def test_e_xi_matches_the_nominal_loop():
    c = LESOADRC(3, 1.3, LESOTuning.from_bandwidths(3, 2.0, 7.0))
    loop = nominal_loop(c)
    pts = np.array([0.1j, 1.0j, 9.0j])
    ref = [
        loop.C[0] @ np.linalg.solve(p * np.eye(loop.nstates) - loop.A, loop.B[:, 0]) for p in pts
    ]
    np.testing.assert_allclose(c.e_xi()(pts), ref, rtol=1e-10)


@pytest.mark.parametrize("n", [1, 2, 3, 4])
@pytest.mark.parametrize("Ts", [1e-4, 0.01, 0.2])
def test_direct_design_poles_are_exp_s_ts(n, Ts):
    t = LESOTuning.from_poles(
        polynomial_from_poles_list(n, -1.0), polynomial_from_poles_list(n + 1, -5.0)
    )
    d = direct_design("leso_adrc", n, 2.5, tuning=t, Ts=Ts)
    A = sampled_loop(d, n, 2.5)[0]
    roots_z = np.exp(np.concatenate([np.roots(t.p_o), np.roots(t.p_c)]) * Ts)
    pts = np.array([0.3, 1.0 + 0.4j, -0.5j, 1.7])
    assert _char_poly_error(A, roots_z, pts) < 1e-9


def polynomial_from_poles_list(m, base):
    """m distinct real poles base, 1.3 base, 1.3^2 base, ..."""
    return [base * 1.3**i for i in range(m)]


@pytest.mark.parametrize("method", ["zoh", "tustin", "euler"])
def test_discretisations_converge_to_the_continuous_controller(method):
    c = LESOADRC(2, 2.0, LESOTuning.from_bandwidths(2, 1.0, 5.0))
    w = 0.5
    ref = c.e_to_u()(1j * w)
    errs = []
    for Ts in (1e-2, 1e-3):
        H = discretize_controller(c, Ts, method).frequency_response([w])[0]
        h = H[0, 0] / (1.0 - H[0, 1])  # close u_applied = u
        errs.append(abs(h - ref) / abs(ref))
    # first order in Ts for zoh/euler (their e path is delayed half a sample), second for tustin
    assert errs[1] < errs[0] / 9.0 and errs[1] < 2e-3


def test_limited_loop_recovers_with_the_observer_fed_the_applied_input():
    # e' = beta u + xi (n = 1, exact ZOH); a large initial error saturates the input
    beta, xi, Ts = 1.0, 0.3, 0.01
    c = LESOADRC(1, beta, LESOTuning.from_bandwidths(1, 1.0, 4.0))
    dc = DiscreteController(discretize_controller(c, Ts, "zoh"), u_min=-1.0, u_max=1.0)
    S = dc.system
    e = 5.0
    for _ in range(4000):
        dc.step(e)
        u_app = dc.u_prev
        assert -1.0 <= u_app <= 1.0
        e += Ts * (beta * u_app + xi)
    z = S.C[S.index("z")] @ dc.state + S.D[S.index("z")] @ [e, u_app]
    assert abs(e) < 1e-6 and z == pytest.approx(xi, abs=1e-6)


def test_matched_bandwidth_shares_controller_poles_with_roeso():
    leso = design_from_paper("leso_adrc", 2, 1.0, wn=1.0, zeta=1.0, eps=0.2)
    roeso = design_from_paper("roeso_adrc", 2, 1.0, wn=1.0, zeta=1.0, eps=0.2)
    np.testing.assert_array_equal(leso.tuning.p_c, roeso.tuning.p_c)
    # the LESO polynomial: q(s; wn/eps) of degree 3 = (s^2 + 10 s + 25)(s + 5)
    np.testing.assert_allclose(leso.tuning.p_o, np.polymul([1, 10, 25], [1, 5]), rtol=1e-15)
    assert isinstance(roeso, ROESOADRC)


@pytest.mark.parametrize(
    "call, msg",
    [
        (lambda: LESOTuning.from_bandwidths(2, 1.0, 0.0), "wo must be > 0"),
        (lambda: LESOTuning.from_bandwidths(0, 1.0, 2.0), "order must be an integer >= 1"),
        (lambda: LESOTuning([1.0, 1.0], [1.0, 1.0]), "must have degree 2"),
        (lambda: LESOADRC(2, 1.0, LESOTuning.from_bandwidths(1, 1, 2)), "order 1, but n = 2"),
        (lambda: LESOADRC(1, 0.0, LESOTuning.from_bandwidths(1, 1, 2)), "beta must be nonzero"),
    ],
)
def test_bad_inputs_are_refused(call, msg):
    with pytest.raises(ValueError, match=msg):
        call()
