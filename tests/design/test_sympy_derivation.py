"""Independent symbolic derivation of the classical controller C(s) (paper eq 3, 7 -> eq 10).

The observer is written in the Laplace domain exactly as eq 3 (with the unmeasured
innovation e_2 = s e), the control law as eq 7, and sympy solves for beta u / e.  No code of
dobadrc is used for the derivation; the numeric C(s) must agree.
"""

import numpy as np
import pytest
import sympy as sp

from dobadrc.design import DOBADRC, ROESOADRC, tuning_from_paper


def sympy_roeso_C(n, lam, gam):
    s, E, beta = sp.symbols("s E beta")
    ehat = sp.symbols(f"eh2:{n + 1}")  # eh2..ehn
    Z, BU = sp.symbols("Z BU")  # BU = beta*u
    e2 = s * E  # the unmeasured derivative of eq 3
    w = list(ehat) + [Z]
    eqs = []
    innov = (e2 - w[0]) if n >= 2 else (s * E - BU - Z)
    for k in range(n):
        # lam indices: eq 3 uses lambda_{n-1} on the first row ... lambda_0 on the z row
        gain = lam[n - 1 - k]
        nxt = w[k + 1] if k + 1 < n else 0
        if n >= 2 and k == n - 2:
            nxt = BU + Z
        eqs.append(sp.Eq(s * w[k], nxt + gain * innov))
    law = -(gam[0] * E + sum(gam[k] * ehat[k - 1] for k in range(1, n)) + Z)
    eqs.append(sp.Eq(BU, law))
    sol = sp.solve(eqs, list(w) + [BU], dict=True)[0]
    return sp.simplify(-sol[BU] / E), s


@pytest.mark.parametrize("n", [2, 4])
def test_C_matches_sympy(n):
    t = tuning_from_paper(n, 1.3, 0.9, eps=0.35)
    lam = [sp.nsimplify(v, rational=True) for v in t.lambdas]
    gam = [sp.nsimplify(v, rational=True) for v in t.gammas]
    C_sym, s = sympy_roeso_C(n, lam, gam)
    num, den = sp.fraction(sp.together(C_sym))
    f = sp.lambdify(s, C_sym, "numpy")
    pts = np.array([0.3j, 1.1j, 2.0 + 1.0j, 7.0j])
    ours = ROESOADRC(n, 2.0, t).C()(pts)
    np.testing.assert_allclose(ours, f(pts), rtol=1e-9)
    # eq 10 structure: a pole at s = 0 and degree n over degree n
    assert sp.Poly(den, s).degree() == n and sp.Poly(num, s).degree() == n
    assert sp.Poly(den, s).eval(0) == 0
    # and the state-space controller (eta coordinates, no de/dt) agrees too
    sys = ROESOADRC(n, 2.0, t).system().close_loop("u", "u_applied")
    H = sys.C[0] @ np.linalg.solve(pts[0] * np.eye(n) - sys.A, sys.B[:, 0]) + sys.D[0, 0]
    np.testing.assert_allclose(-2.0 * H, f(pts[0]), rtol=1e-9)


@pytest.mark.parametrize("n", [2, 4])
def test_dobadrc_C_from_sympy_loop_identity(n):
    # independent: the DOB+ADRC loop has e/xi = (1-L) * S_ROESO (eq 15 argument), and with
    # plant 1/s^n this fixes C_tot = 1/((1-L) S) - s^n; sympy builds that from p_o, p_c.
    t = tuning_from_paper(n, 1.0, 1.0, eps=0.3)
    s = sp.symbols("s")
    po = sp.Poly([sp.nsimplify(c, rational=True) for c in t.p_o], s).as_expr()
    lam0 = sp.nsimplify(t.lambdas[0], rational=True)
    C_roeso, _ = sympy_roeso_C(
        n,
        [sp.nsimplify(v, rational=True) for v in t.lambdas],
        [sp.nsimplify(v, rational=True) for v in t.gammas],
    )
    C_roeso = C_roeso.subs(sp.Symbol("s"), s)
    S = 1 / (s**n + C_roeso)
    one_minus_L = 1 - lam0 / po
    C_tot = sp.simplify(1 / (one_minus_L * S) - s**n)
    f = sp.lambdify(s, C_tot, "numpy")
    pts = np.array([0.3j, 1.1j, 2.0 + 1.0j, 7.0j])
    np.testing.assert_allclose(DOBADRC(n, 1.0, t).C()(pts), f(pts), rtol=1e-9)
