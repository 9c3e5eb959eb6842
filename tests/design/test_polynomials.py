"""Tuning polynomials: the paper's eq 16-17 / 32-33 and input validation."""

import numpy as np
import pytest
import sympy as sp

from dobadrc.design import (
    Tuning,
    bandwidth_polynomial,
    hurwitz_polynomial,
    polynomial_from_poles,
    tuning_from_paper,
)


@pytest.mark.parametrize("n", [1, 2, 3, 4, 5, 6])
def test_bandwidth_polynomial_matches_sympy_expansion(n):
    # reference: sympy expansion of (s^2 + 2 zeta w s + w^2)^(n//2) (s + w)^(n%2)  (SPEC section 1)
    s = sp.symbols("s")
    w, zeta = sp.Rational(13, 10), sp.Rational(7, 10)
    q = sp.Poly(sp.expand((s**2 + 2 * zeta * w * s + w**2) ** (n // 2) * (s + w) ** (n % 2)), s)
    ref = np.array([float(c) for c in q.all_coeffs()])
    np.testing.assert_allclose(bandwidth_polynomial(n, 1.3, 0.7), ref, rtol=1e-14)


def test_eps_on_swaps_roles():
    a = tuning_from_paper(4, 2.0, 1.0, eps=0.25, eps_on="observer")
    b = tuning_from_paper(4, 2.0, 1.0, eps=0.25, eps_on="controller")
    np.testing.assert_array_equal(a.p_o, b.p_c)
    np.testing.assert_array_equal(a.p_c, b.p_o)
    # observer roots at wn/eps = 8 rad/s: (s + 8)^4 when zeta = 1 (binomial expansion)
    np.testing.assert_allclose(a.p_o, [1, 32, 384, 2048, 4096])


def test_lambdas_and_gammas_are_lowest_first():
    t = Tuning([1.0, 3.0, 5.0], [1.0, 7.0, 11.0])
    np.testing.assert_array_equal(t.lambdas, [5.0, 3.0])
    np.testing.assert_array_equal(t.gammas, [11.0, 7.0])
    assert t.n == 2


def test_from_poles_roundtrip():
    poles = [-1.0, -2 + 1j, -2 - 1j]
    c = polynomial_from_poles(poles)
    np.testing.assert_allclose(np.sort_complex(np.roots(c)), np.sort_complex(poles), atol=1e-12)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(n=0, wn=1, zeta=1, eps=0.2), "n must be an integer >= 1"),
        (dict(n=2.5, wn=1, zeta=1, eps=0.2), "n must be an integer >= 1"),
        (dict(n="2", wn=1, zeta=1, eps=0.2), "n must be an integer >= 1"),
        (dict(n=2, wn=0, zeta=1, eps=0.2), "wn must be > 0"),
        (dict(n=2, wn=-1, zeta=1, eps=0.2), "wn must be > 0"),
        (dict(n=2, wn=1, zeta=0, eps=0.2), "zeta must be > 0"),
        (dict(n=2, wn=1, zeta=1, eps=0.0), r"eps must be in the open interval \(0, 1\)"),
        (dict(n=2, wn=1, zeta=1, eps=1.0), r"eps must be in the open interval \(0, 1\)"),
        (dict(n=2, wn=float("nan"), zeta=1, eps=0.2), "wn must be a finite number"),
        (dict(n=2, wn=1, zeta=float("inf"), eps=0.2), "zeta must be a finite number"),
        (dict(n=2, wn=1, zeta=1, eps=float("nan")), "eps must be a finite number"),
        (dict(n=2, wn=1, zeta=1, eps=0.2, eps_on="plant"), "eps_on must be one of"),
    ],
)
def test_bad_tuning_input_names_parameter(kwargs, match):
    with pytest.raises(ValueError, match=match):
        tuning_from_paper(**kwargs)


@pytest.mark.parametrize(
    "coeffs, match",
    [
        ([1.0, -1.0, 2.0], "p_o must be Hurwitz"),
        ([1.0, 0.0, 1.0], "p_o must be Hurwitz"),  # roots on the imaginary axis
        ([2.0, 1.0], "p_o must be monic"),
        ([1.0, np.nan], "p_o must be finite"),
        ([1.0], "degree >= 1"),
    ],
)
def test_bad_polynomial(coeffs, match):
    with pytest.raises(ValueError, match=match):
        hurwitz_polynomial(coeffs, "p_o")


def test_tuning_orders_must_match():
    with pytest.raises(ValueError, match="p_c must have degree 2"):
        Tuning([1.0, 2.0, 1.0], [1.0, 1.0])


def test_poles_must_be_conjugate_and_stable():
    with pytest.raises(ValueError, match="conjugate pairs"):
        polynomial_from_poles([-1 + 1j])
    with pytest.raises(ValueError, match="Hurwitz"):
        polynomial_from_poles([0.5, -1.0])


def test_eps_reading_changes_dob_adrc_only():
    # SPEC section 1: ROESO-ADRC depends only on p_o p_c, which both readings share
    # (q(s; wn/eps) q(s; wn) either way), so eps_on changes DOB+ADRC alone
    import numpy as np

    from dobadrc import DOBADRC, ROESOADRC

    for n in (1, 2, 3, 4):
        t_obs = tuning_from_paper(n, 2.0, 0.9, eps=0.3, eps_on="observer")
        t_ctl = tuning_from_paper(n, 2.0, 0.9, eps=0.3, eps_on="controller")
        a, b = ROESOADRC(n, 3.0, t_obs).e_to_u(), ROESOADRC(n, 3.0, t_ctl).e_to_u()
        np.testing.assert_allclose(a.num, b.num, rtol=1e-12)
        np.testing.assert_allclose(a.den, b.den, rtol=1e-12)
        c, d = DOBADRC(n, 3.0, t_obs).e_xi(), DOBADRC(n, 3.0, t_ctl).e_xi()
        assert abs(c(0.7j) - d(0.7j)) > 1e-3 * abs(c(0.7j))
