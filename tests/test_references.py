"""References: rest-to-rest Bezier (SPEC section 2), constant, tabulated."""

import numpy as np
import pytest
import sympy as sp

from dobadrc.references import RestToRest, bezier_psi_coefficients


def test_psi4_is_the_spec_polynomial():
    tau = sp.symbols("tau")
    ref = sp.Poly(sp.expand(tau**5 * (126 - 420 * tau + 540 * tau**2 - 315 * tau**3 + 70 * tau**4)))
    np.testing.assert_array_equal(bezier_psi_coefficients(4), [float(c) for c in ref.all_coeffs()])


@pytest.mark.parametrize("r", [1, 2, 3, 4, 5, 7])
def test_family_boundary_conditions_sympy(r):
    tau = sp.symbols("tau")
    c = bezier_psi_coefficients(r)
    psi = sum(sp.Integer(int(v)) * tau ** (c.size - 1 - i) for i, v in enumerate(c))
    assert psi.subs(tau, 0) == 0 and psi.subs(tau, 1) == 1
    for k in range(1, r + 1):
        d = sp.diff(psi, tau, k)
        assert d.subs(tau, 0) == 0 and d.subs(tau, 1) == 0


def test_values_and_derivatives():
    ref = RestToRest(2.0, 7.0, t0=1.0, tf=6.0)
    t = np.array([0.0, 1.0, 6.0, 12.0])
    y = ref(t, 4)
    np.testing.assert_allclose(y[0], [2.0, 2.0, 7.0, 7.0])
    np.testing.assert_allclose(y[1:], 0.0, atol=1e-12)
    # midpoint: psi(1/2) = 1/2 by symmetry
    assert ref(np.array(3.5))[0] == pytest.approx(4.5)
    # derivatives match central finite differences
    tt = np.linspace(1.3, 5.7, 9)
    h = 1e-5
    for k in range(1, 5):
        fd = (ref(tt + h, k - 1)[k - 1] - ref(tt - h, k - 1)[k - 1]) / (2 * h)
        np.testing.assert_allclose(ref(tt, k)[k], fd, rtol=1e-6, atol=1e-6)


def test_default_blend_is_specs_psi():
    # SPEC (Manoeuvre): y* = y_i + (y_f - y_i) psi(tau), psi = tau^5 (126 - 420 tau + 540
    # tau^2 - 315 tau^3 + 70 tau^4); the default RestToRest is that blend (r = 4)
    ref = RestToRest(2.0, 7.0, t0=1.0, tf=6.0)
    t = np.linspace(1.0, 6.0, 11)
    tau = (t - 1.0) / 5.0
    psi = tau**5 * (126 - 420 * tau + 540 * tau**2 - 315 * tau**3 + 70 * tau**4)
    np.testing.assert_allclose(ref(t)[0], 2.0 + 5.0 * psi, rtol=0, atol=1e-12)
    # and its fourth derivative: (y_f - y_i) psi^(4)(tau) / (tf - t0)^4 (sympy)
    u = sp.symbols("u")
    spec = u**5 * (126 - 420 * u + 540 * u**2 - 315 * u**3 + 70 * u**4)
    d4 = sp.lambdify(u, sp.diff(spec, u, 4))
    np.testing.assert_allclose(ref(t[1:-1], 4)[4], 5.0 * d4(tau[1:-1]) / 5.0**4, rtol=1e-10)


def test_bad_inputs():
    with pytest.raises(ValueError, match="tf > t0"):
        RestToRest(0, 1, t0=2.0, tf=1.0)
    with pytest.raises(ValueError, match="smoothness"):
        RestToRest(0, 1, r=-1)
    with pytest.raises(ValueError, match="finite"):
        RestToRest(float("nan"), 1)
