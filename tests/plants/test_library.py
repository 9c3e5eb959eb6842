"""The built-in plants against independent derivations (sympy Lagrangians, Markov parameters,
python-control), their equilibria, and the LTI/function constructors."""

import control
import numpy as np
import pytest
import sympy as sp

from dobadrc.plants import Plant, chain, dc_motor, lti_matrices, pendulum, two_mass

RNG = np.random.default_rng(7)


def _jacobians(pl, x, u):
    """Central-difference A, B of the plant's f at (x, u)."""
    d = 1e-6
    A = np.column_stack([(pl.f(0, x + d * e, u) - pl.f(0, x - d * e, u)) / (2 * d)
                         for e in np.eye(pl.nx)])  # fmt: skip
    B = np.column_stack([(pl.f(0, x, u + d * e) - pl.f(0, x, u - d * e)) / (2 * d)
                         for e in np.eye(pl.nu)])  # fmt: skip
    return A, B


def test_pendulum_matches_sympy_lagrangian():
    th, w, u, d = sp.symbols("th w u d")
    m, ell, b, g = 1.3, 0.7, 0.2, 9.81
    t = sp.symbols("t")
    q = sp.Function("q")(t)
    # angle from the downward vertical: T = m l^2 q'^2 / 2, V = -m g l cos q
    L = m * ell**2 * sp.diff(q, t) ** 2 / 2 + m * g * ell * sp.cos(q)
    eom = sp.diff(sp.diff(L, sp.diff(q, t)), t) - sp.diff(L, q) - (u + d - b * sp.diff(q, t))
    qdd = sp.solve(eom, sp.diff(q, t, 2))[0]
    qdd = qdd.subs(sp.diff(q, t), w).subs(q, th)
    fn = sp.lambdify((th, w, u, d), qdd)
    pl = pendulum(m=m, l=ell, b=b, g=g)
    for _ in range(5):
        x = RNG.uniform(-3, 3, 2)
        uu = RNG.uniform(-2, 2, 2)
        np.testing.assert_allclose(pl.f(0, x, uu), [x[1], fn(*x, *uu)], rtol=1e-12)


def test_dc_motor_transfer_function_and_beta():
    J, b, K, R, L = 0.02, 0.05, 0.03, 2.0, 0.1
    pl = dc_motor(J, b, K, R=R, L=L)
    A, B = _jacobians(pl, np.zeros(3), np.zeros(2))
    C = np.array([[1.0, 0, 0]])
    # th/V = K / (s ((J s + b)(L s + R) + K^2))  (textbook DC-motor position model)
    want = control.tf([K], np.polymul([1, 0], np.polyadd(np.polymul([J, b], [L, R]), [K**2])))
    got = control.ss2tf(A, B[:, :1], C, 0)
    s = 1j * np.array([0.3, 2.0, 20.0])
    np.testing.assert_allclose(got(s), want(s), rtol=1e-7)
    # relative degree 3, beta = K / (J L) (Markov parameter C A^2 B)
    assert abs(C @ B[:, 0]) < 1e-12 and abs(C @ A @ B[:, 0]) < 1e-9
    assert (C @ A @ A @ B[:, 0])[0] == pytest.approx(K / (J * L), rel=1e-7)


def test_two_mass_lagrangian_and_relative_degree():
    J1, J2, k, c, b1, b2 = 0.01, 0.03, 7.0, 0.0, 0.02, 0.01
    pl = two_mass(J1, J2, k, c=c, b1=b1, b2=b2)
    # sympy: T = (J1 w1^2 + J2 w2^2)/2, V = k (th1 - th2)^2 / 2, damping b1, b2, inputs u, tau_L
    t = sp.symbols("t")
    q1, q2 = sp.Function("q1")(t), sp.Function("q2")(t)
    u, tl = sp.symbols("u tl")
    L = (J1 * sp.diff(q1, t) ** 2 + J2 * sp.diff(q2, t) ** 2) / 2 - k * (q1 - q2) ** 2 / 2
    e1 = sp.diff(sp.diff(L, sp.diff(q1, t)), t) - sp.diff(L, q1) - (u - b1 * sp.diff(q1, t))
    e2 = sp.diff(sp.diff(L, sp.diff(q2, t)), t) - sp.diff(L, q2) - (tl - b2 * sp.diff(q2, t))
    sol = sp.solve([e1, e2], [sp.diff(q1, t, 2), sp.diff(q2, t, 2)])
    syms = sp.symbols("a1 v1 a2 v2")
    rep = {sp.diff(q1, t): syms[1], sp.diff(q2, t): syms[3], q1: syms[0], q2: syms[2]}
    f1 = sp.lambdify((*syms, u, tl), sol[sp.diff(q1, t, 2)].subs(rep))
    f2 = sp.lambdify((*syms, u, tl), sol[sp.diff(q2, t, 2)].subs(rep))
    for _ in range(5):
        x, uu = RNG.uniform(-1, 1, 4), RNG.uniform(-1, 1, 2)
        np.testing.assert_allclose(
            pl.f(0, x, uu), [x[1], f1(*x, *uu), x[3], f2(*x, *uu)], rtol=1e-12, atol=1e-12
        )
    A, B = _jacobians(pl, np.zeros(4), np.zeros(2))
    C = np.array([[0, 0, 1.0, 0]])
    mk = [(C @ np.linalg.matrix_power(A, i) @ B[:, 0])[0] for i in range(4)]
    assert max(abs(v) for v in mk[:3]) < 1e-6 and mk[3] == pytest.approx(k / (J1 * J2), rel=1e-6)


@pytest.mark.parametrize("n", [1, 2, 5])
def test_chain_is_eq2(n):
    pl = chain(n, 3.0)
    A, B = _jacobians(pl, np.zeros(n), np.zeros(2))
    C = np.eye(n)[:1]
    mk = C @ np.linalg.matrix_power(A, n - 1) @ B
    np.testing.assert_allclose(mk, [[3.0, 1.0]], atol=1e-9)  # y^(n) = beta u + xi


@pytest.mark.parametrize("make", [pendulum, dc_motor, two_mass, lambda: chain(3)])
def test_equilibria_are_rest_states(make):
    pl = make()
    x, u = pl.equilibrium(np.array([0.3]), pl.params, [0])
    np.testing.assert_allclose(pl.f(0, x, u), 0.0, atol=1e-10)
    assert pl.h(0, x, u)[0] == pytest.approx(0.3)


def test_from_lti_and_from_functions():
    sys = control.ss([[0, 1], [-2, -0.5]], [[0], [1]], [[1, 0]], 0)
    pl = Plant.from_lti(sys)
    A, B, C = lti_matrices(pl)
    np.testing.assert_array_equal(A, sys.A)
    x, u = RNG.normal(size=2), RNG.normal(size=1)
    np.testing.assert_allclose(pl.f(0, x, u), sys.A @ x + sys.B @ u)
    assert pl.param_names[:2] == ("A[0,0]", "A[0,1]") and pl.compiled
    assert Plant.from_lti(control.tf([1.0], [1.0, 1.0])).nx == 1
    with pytest.raises(ValueError, match="D must be zero"):
        Plant.from_lti(([[0.0]], [[1.0]], [[1.0]], [[0.5]]))
    with pytest.raises(ValueError, match="continuous"):
        Plant.from_lti(control.ss(0.5, 1, 1, 0, dt=0.1))
    with pytest.raises(ValueError, match="shape"):
        Plant.from_functions(lambda t, x, u, p: np.zeros(3), lambda t, x, u, p: x[:1],
                             states=2, inputs=1, outputs=1)  # fmt: skip
    with pytest.raises(ValueError, match="unknown plant parameter"):
        pendulum().with_params(mass=2.0)
