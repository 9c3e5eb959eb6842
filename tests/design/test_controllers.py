"""ROESO-ADRC, DO and DOB+ADRC: state-space realisations against the paper's formulas.

The realisations (dobadrc.design) come from the observer equations (eq 3, 7, 11, 13); the
formulas checked here are the paper's eq 8-10, 12, 14, 15, and the loops are closed with the
nominal chain from the state-space matrices alone (dobadrc.analysis.nominal_loop).
"""

import control
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dobadrc.analysis import nominal_loop
from dobadrc.design import (
    DOBADRC,
    ROESOADRC,
    DisturbanceObserver,
    Tuning,
    make_controller,
    tuning_from_paper,
)

from .strategies import tunings

OMEGA = np.logspace(-2, 2, 41)
RTOL = 1e-9


def rel_err(a, b):
    return np.max(np.abs(a - b) / np.maximum(np.abs(b), 1e-300))


def char_poly_rel_err(A, poly, points):
    """max |det(sI - A) - p(s)| / |p(s)| at complex points (LU determinant, robust to repeats)."""
    eye = np.eye(A.shape[0])
    got = np.array([np.linalg.det(s * eye - A) for s in points])
    return rel_err(got, np.polyval(poly, points))


POINTS = np.array([0.5j, 1.0 + 2.0j, -0.1 + 0.7j, 3.0j, 0.2])


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data(), n=st.integers(1, 5), beta=st.floats(0.2, 30.0))
def test_state_space_loops_reproduce_paper_formulas(data, n, beta):
    tuning = data.draw(tunings(n))
    s = 1j * OMEGA
    roeso = ROESOADRC(n, beta, tuning)
    loop = nominal_loop(roeso)
    H = loop.frequency_response(OMEGA)[:, :, 0]
    assert rel_err(H[:, loop.index("e")], roeso.e_xi()(s)) < RTOL  # eq 8
    assert rel_err(H[:, loop.index("z")], roeso.L()(s)) < RTOL  # eq 12
    assert rel_err(1 - H[:, loop.index("z")], roeso.one_minus_L()(s)) < RTOL  # eq 6
    assert char_poly_rel_err(loop.A, np.polymul(tuning.p_o, tuning.p_c), POINTS) < RTOL  # eq 9

    dob = DOBADRC(n, beta, tuning)
    loop = nominal_loop(dob)
    H = loop.frequency_response(OMEGA)[:, :, 0]
    L = dob.L()(s)
    assert rel_err(H[:, loop.index("e")], (1 - L) * roeso.e_xi()(s)) < RTOL
    assert rel_err(H[:, loop.index("z_do")], L) < RTOL  # eq 12
    assert rel_err(H[:, loop.index("zeta_hat")], L * (1 - L)) < RTOL  # eq 14
    resid = 1 - H[:, loop.index("z_do")] - H[:, loop.index("zeta_hat")]
    assert rel_err(resid, (1 - L) ** 2) < RTOL  # eq 15
    p = np.polymul(tuning.p_o, np.polymul(tuning.p_o, tuning.p_c))
    assert char_poly_rel_err(loop.A, p, POINTS) < RTOL


@settings(max_examples=25, deadline=None)
@given(data=st.data(), n=st.integers(1, 5), beta=st.floats(0.2, 30.0))
def test_state_space_controller_equals_classical_C(data, n, beta):
    tuning = data.draw(tunings(n))
    s = 1j * OMEGA
    for ctrl in (ROESOADRC(n, beta, tuning), DOBADRC(n, beta, tuning)):
        sys = ctrl.system().close_loop("u", "u_applied")
        H = sys.frequency_response(OMEGA)[:, sys.index("u"), 0]
        # classical form: beta u = -C(s) e
        assert rel_err(-beta * H, ctrl.C()(s)) < RTOL, ctrl.scheme


def test_estimates_of_states_on_chain():
    # e_k^/xi = (s^(k-1) e - e~_k)/xi; the state error e~_2 / xi = s / p_o (eq 6, first line)
    n, beta = 4, 3.0
    t = tuning_from_paper(n, 1.0, 1.0, eps=0.3)
    c = ROESOADRC(n, beta, t)
    loop = nominal_loop(c)
    H = loop.frequency_response(OMEGA)[:, :, 0]
    s = 1j * OMEGA
    e = H[:, loop.index("e")]
    err2 = s * e - H[:, loop.index("e2_hat")]
    assert rel_err(err2, s / np.polyval(t.p_o, s)) < RTOL


def test_C_structure_eq10_integral_action():
    # eq 10: denominator s (s^(n-1) + ...): a pole at 0, numerator of degree n
    for n in (1, 2, 3, 4, 5):
        c = ROESOADRC(n, 1.0, tuning_from_paper(n, 2.0, 0.8, eps=0.2)).C()
        assert c.den[-1] == 0.0 and c.den.size == n + 1 and c.num.size == n + 1
        d = DOBADRC(n, 1.0, tuning_from_paper(n, 2.0, 0.8, eps=0.2)).C()
        # DOB+ADRC: double integrator, biproper, order 2n
        assert d.den.size == 2 * n + 1 and d.num.size == 2 * n + 1
        np.testing.assert_allclose(d.den[-2:], 0.0, atol=1e-12 * np.max(np.abs(d.den)))


def test_dob_wiring_pitfall_step_disturbance():
    # SPEC section 1: inner observer fed u instead of v loses constant-disturbance rejection.
    n, beta = 2, 1.5
    t = tuning_from_paper(n, 1.0, 1.0, eps=0.3)
    t_end = 60.0
    T = np.linspace(0, t_end, 6001)
    finals = {}
    for wiring in ("v", "u"):
        loop = nominal_loop(DOBADRC(n, beta, t, inner_observer_input=wiring))
        sys = control.ss(loop.A, loop.B, loop.C[:1], loop.D[:1])
        resp = control.forced_response(sys, T, np.ones_like(T))
        finals[wiring] = abs(resp.outputs[-1])
    assert finals["v"] < 1e-8
    # analytic: with u fed to both observers, beta*u cancels 2 L xi; at DC e = -xi/gamma_0
    assert finals["u"] == pytest.approx(1.0 / t.gammas[0], rel=1e-6)


def test_roeso_depends_only_on_product_dob_does_not():
    a = tuning_from_paper(4, 1.0, 1.0, eps=0.2, eps_on="observer")
    b = tuning_from_paper(4, 1.0, 1.0, eps=0.2, eps_on="controller")
    s = 1j * OMEGA
    assert rel_err(ROESOADRC(4, 2.0, a).C()(s), ROESOADRC(4, 2.0, b).C()(s)) < 1e-12
    sa = ROESOADRC(4, 2.0, a).system().close_loop("u", "u_applied").frequency_response(OMEGA)
    sb = ROESOADRC(4, 2.0, b).system().close_loop("u", "u_applied").frequency_response(OMEGA)
    assert rel_err(sa[:, 0, 0], sb[:, 0, 0]) < 1e-9
    da, db = DOBADRC(4, 2.0, a).C()(s), DOBADRC(4, 2.0, b).C()(s)
    assert rel_err(da, db) > 1e-2


def test_python_control_export_same_response():
    t = tuning_from_paper(3, 1.5, 0.9, eps=0.25)
    s = 1j * OMEGA
    for ctrl in (ROESOADRC(3, 2.0, t), DOBADRC(3, 2.0, t), DisturbanceObserver(3, 2.0, t)):
        lin = ctrl.system()
        ss = lin.to_control()
        assert isinstance(ss, control.StateSpace)
        assert ss.input_labels == ["e", "u_applied"]
        assert ss.output_labels == list(lin.outputs)
        ours = lin.frequency_response(OMEGA)
        theirs = ss(s)  # python-control evaluation, shape (ny, nu, nw)
        assert rel_err(np.moveaxis(theirs, -1, 0), ours) < 1e-10
    # transfer functions
    c = ROESOADRC(3, 2.0, t)
    tf = c.C().to_control(inputs="e", outputs="beta_u_neg")
    assert isinstance(tf, control.TransferFunction)
    assert rel_err(tf(s), c.C()(s)) < 1e-12
    # python-control's own feedback loop reproduces eq 8: e/xi = 1/(1 + P C) with P = 1/s^3
    plant = control.tf([1.0], [1.0, 0.0, 0.0, 0.0])
    loop = control.feedback(plant, tf)
    assert rel_err(loop(s), c.e_xi()(s)) < 1e-8


def test_do_is_the_filter_L_times_inverse_plant():
    # eq 11: z = L(s) (s^n e - beta u); check both input channels of the realisation
    n, beta = 3, 2.5
    t = tuning_from_paper(n, 1.0, 1.0, eps=0.4)
    do = DisturbanceObserver(n, beta, t).system()
    H = do.frequency_response(OMEGA)
    s = 1j * OMEGA
    L = t.lambdas[0] / np.polyval(t.p_o, s)
    # at low frequency s^n L is tiny and the realisation's terms of order lambda cancel:
    # compare to 1e-9 of the largest term (|D| = lambda_{n-1}) rather than of the value
    np.testing.assert_allclose(H[:, 0, 0], L * s**n, rtol=RTOL, atol=RTOL * t.p_o[1])
    assert rel_err(H[:, 0, 1], -beta * L) < RTOL


def test_no_feedthrough_from_u_applied():
    # the observers read u_applied but the command does not depend on it instantaneously,
    # so the u_applied = u loop is never algebraic
    t = tuning_from_paper(4, 1.0, 1.0, eps=0.3)
    for ctrl in (ROESOADRC(4, 2.0, t), DOBADRC(4, 2.0, t)):
        sys = ctrl.system()
        assert sys.D[sys.index("u"), 1] == 0.0


@pytest.mark.parametrize("beta", [0.0, float("nan"), float("inf")])
def test_bad_beta(beta):
    t = tuning_from_paper(2, 1.0, 1.0, eps=0.3)
    with pytest.raises(ValueError, match="beta must be"):
        ROESOADRC(2, beta, t)
    with pytest.raises(ValueError, match="beta must be"):
        DOBADRC(2, beta, t)


def test_order_mismatch_and_bad_scheme():
    t = tuning_from_paper(2, 1.0, 1.0, eps=0.3)
    with pytest.raises(ValueError, match="tuning has order 2"):
        ROESOADRC(3, 1.0, t)
    with pytest.raises(ValueError, match="scheme must be one of"):
        make_controller("lqr", 2, 1.0, tuning=t)
    with pytest.raises(ValueError, match="inner_observer_input"):
        DOBADRC(2, 1.0, t, inner_observer_input="x")
    with pytest.raises(ValueError, match="tuning must be"):
        ROESOADRC(2, 1.0, "tuning")  # type: ignore[arg-type]
    assert isinstance(make_controller("dob_adrc", 2, 1.0, tuning=t), DOBADRC)
    assert Tuning(t.p_o, t.p_c).n == 2


def test_named_transfer_and_estimate_sensitivities():
    # LinearSystem.transfer (ss2tf) against the frequency response of the same realisation,
    # and z/xi of every design on the nominal loop against its z_xi() formula (eq 12)
    t = tuning_from_paper(2, 1.0, 1.0, eps=0.4)
    s = 1j * OMEGA
    for ctrl, zname in ((ROESOADRC(2, 2.0, t), "z"), (DOBADRC(2, 2.0, t), "z_do")):
        loop = nominal_loop(ctrl)
        tf = loop.transfer(zname, "xi")
        H = loop.frequency_response(OMEGA)[:, loop.index(zname), 0]
        assert rel_err(tf(s), H) < 1e-8
        assert rel_err(H, ctrl.z_xi()(s)) < RTOL
    assert rel_err(DisturbanceObserver(2, 2.0, t).z_xi()(s), ROESOADRC(2, 2.0, t).L()(s)) == 0
