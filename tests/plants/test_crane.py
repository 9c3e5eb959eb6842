"""The crane model against an independent sympy Euler-Lagrange derivation and invariants."""

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

from dobadrc.plants.crane import (
    CraneParams,
    crane_iosystem,
    end_effector,
    flat_output_rows,
    holding_inputs,
    input_gains,
    kinetic_energy,
    linearize,
    potential_energy,
    potential_hessian,
    rest_pose,
    state_derivative,
)
from dobadrc.plants.crane._equations import P_KM1, P_RM1

from .table_i import T  # expected values typed from the paper, not CraneParams

P = CraneParams()
PA = P.to_array()  # what the code under test is given


def sympy_crane_equations():
    """Euler-Lagrange equations from positions of the bodies (not from the paper's M(q))."""
    t = sp.symbols("t")
    M, m1, m2, lc1, L1, lc2, I1, I2, k, g = sp.symbols("M m1 m2 lc1 L1 lc2 I1 I2 k g")
    x, th1, th2 = (sp.Function(n)(t) for n in ("x", "th1", "th2"))
    # centres of mass, angles from the upward vertical
    p1 = sp.Matrix([x + lc1 * sp.sin(th1), lc1 * sp.cos(th1)])
    p2 = sp.Matrix([x + L1 * sp.sin(th1) + lc2 * sp.sin(th2), L1 * sp.cos(th1) + lc2 * sp.cos(th2)])
    v1, v2 = p1.diff(t), p2.diff(t)
    T = (
        M * x.diff(t) ** 2 / 2
        + m1 * (v1.T * v1)[0] / 2
        + I1 * th1.diff(t) ** 2 / 2
        + m2 * (v2.T * v2)[0] / 2
        + I2 * th2.diff(t) ** 2 / 2
    )
    V = m1 * g * p1[1] + m2 * g * p2[1] + k * (th2 - th1) ** 2 / 2
    Lag = T - V
    F, tau = sp.symbols("F tau")
    Q = [F, tau, 0]
    qs = [x, th1, th2]
    eqs = [sp.diff(Lag.diff(q.diff(t)), t) - Lag.diff(q) - Qi for q, Qi in zip(qs, Q, strict=True)]
    acc = [q.diff(t, 2) for q in qs]
    Mmat, rhs = sp.linear_eq_to_matrix([sp.expand(e) for e in eqs], acc)
    sol = Mmat.LUsolve(rhs)
    syms = [*(q.diff(t) for q in qs), *qs]
    plain = sp.symbols("xd th1d th2d xx th1x th2x")
    sol = sol.subs(dict(zip(syms, plain, strict=True)))
    args = (M, m1, m2, lc1, L1, lc2, I1, I2, k, g, *plain, F, tau)
    return sp.lambdify(args, list(sol), "numpy")


def test_equations_of_motion_match_sympy_euler_lagrange():
    f = sympy_crane_equations()
    rng = np.random.default_rng(1)
    for _ in range(20):
        s = np.concatenate([rng.uniform(-2, 2, 3), rng.uniform(-3, 3, 3)])
        F, tau = rng.uniform(-500, 500, 2)
        ours = state_derivative(PA, s, F_ext=F, tau_ext=tau, motors=0)[3:]
        ref = np.array(
            f(
                T.M,
                T.m1,
                T.m2,
                T.lc1,
                T.L1,
                T.lc2,
                T.I1,
                T.I2,
                T.k,
                T.g,
                s[3],
                s[4],
                s[5],
                s[0],
                s[1],
                s[2],
                F,
                tau,
            ),
            dtype=float,
        )
        np.testing.assert_allclose(ours, ref, rtol=1e-10, atol=1e-10 * np.max(np.abs(ref)))


def _energy(state, motors=False):
    return kinetic_energy(PA, state, motors) + potential_energy(PA, state[..., :3])


def test_energy_conserved_without_inputs_and_damping():
    s0 = np.array([0.0, 0.05, -0.1, 0.2, 0.0, 0.3])
    sol = solve_ivp(
        lambda t, s: state_derivative(PA, s, motors=0),
        (0, 10),
        s0,
        method="DOP853",
        rtol=1e-12,
        atol=1e-12,
        dense_output=True,
    )
    assert sol.success
    E = _energy(sol.sol(np.linspace(0, 10, 201)).T)
    # the motion is large (the upright pose is unstable) yet the energy stays put
    assert np.ptp(sol.y[1]) > 1.0
    assert np.max(np.abs(E - E[0])) / abs(E[0]) < 1e-8


def test_energy_decays_with_motors_shorted():
    # E1 = E2 = 0: back-EMF and friction dissipate, dE/dt = -sum c_i v_i^2 <= 0
    s0 = np.array([0.0, 0.05, -0.1, 0.2, 0.0, 0.3])
    sol = solve_ivp(
        lambda t, s: state_derivative(PA, s, motors=1),
        (0, 10),
        s0,
        method="DOP853",
        rtol=1e-11,
        atol=1e-11,
        dense_output=True,
    )
    E = _energy(sol.sol(np.linspace(0, 10, 401)).T, motors=True)
    assert np.all(np.diff(E) <= 1e-9 * abs(E[0]))
    assert E[-1] < E[0] - 1.0


def test_inductance_model_approaches_reduced_model():
    # with a tiny L_m the current model (eq 26) tends to the reduced one (eq 27)
    s0 = np.array([0.0, 0.02, 0.01, 0.0, 0.0, 0.0])
    Pm = P.replace(Lm1=1e-6, Lm2=1e-6)
    pa = Pm.to_array()
    i0 = np.array([10.0 / T.Rm1, 5.0 / T.Rm2])  # steady currents at rest for E = (10, 5)
    r = solve_ivp(
        lambda t, s: state_derivative(pa, s, 10.0, 5.0, motors=1),
        (0, 1),
        s0,
        method="Radau",
        rtol=1e-10,
        atol=1e-10,
    )
    f = solve_ivp(
        lambda t, s: state_derivative(pa, s, 10.0, 5.0, motors=2),
        (0, 1),
        np.concatenate([s0, i0]),
        method="Radau",
        rtol=1e-10,
        atol=1e-10,
    )
    np.testing.assert_allclose(f.y[:6, -1], r.y[:, -1], rtol=1e-4, atol=1e-6)


def test_K_is_hessian_of_V_with_negative_gravity_terms():
    h = 1e-4
    H = np.zeros((3, 3))
    for i in range(3):
        for j in range(3):
            ei, ej = np.eye(3)[i] * h, np.eye(3)[j] * h
            H[i, j] = (
                potential_energy(PA, ei + ej)
                - potential_energy(PA, ei - ej)
                - potential_energy(PA, -ei + ej)
                + potential_energy(PA, -ei - ej)
            ) / (4 * h * h)
    K = potential_hessian(PA)
    np.testing.assert_allclose(K, H, atol=1e-4)
    # SPEC section 2 (eq 23 lost the minus signs): K22 = k - g(m1 lc1 + m2 L1), K33 = k - g m2 lc2
    assert K[1, 1] == pytest.approx(T.k - T.g * (T.m1 * T.lc1 + T.m2 * T.L1), rel=1e-15)
    assert K[2, 2] == pytest.approx(T.k - T.g * T.m2 * T.lc2, rel=1e-15)
    assert K[1, 1] < 0  # the upright pose is unstable


def test_linear_model_flat_outputs():
    lin = linearize(P)
    r1, r3 = flat_output_rows(P)
    A, B = lin["A"], lin["B"]
    C1 = np.concatenate([r1, np.zeros(3)])
    C3 = np.concatenate([r3, np.zeros(3)])
    # y1'' = F exactly: C1 A^2 x + C1 A B u ... Markov parameters of y1 against (F, tau)
    np.testing.assert_allclose(C1 @ B, 0, atol=1e-12)
    np.testing.assert_allclose(C1 @ A @ B, [1.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(C1 @ A @ A, 0, atol=1e-9)  # no state feedback into y1''
    # y2: relative degree 4 from tau, Markov parameter C A^3 B = beta22 (independent of eq 25 route)
    for k in range(3):
        np.testing.assert_allclose(C3 @ np.linalg.matrix_power(A, k) @ B[:, 1], 0, atol=1e-9)
    beta22_markov = C3 @ np.linalg.matrix_power(A, 3) @ B[:, 1]
    assert input_gains(P)["beta22"] == pytest.approx(beta22_markov, rel=1e-12)
    # and the high-frequency gain of y2/tau from python-control: lim s^4 G(s)
    import control

    G = control.ss(A, B[:, [1]], C3[None, :], 0)
    w = 1e5
    assert (G(1j * w) * (1j * w) ** 4).real == pytest.approx(beta22_markov, rel=1e-6)
    # and the eq 28 gains
    g = input_gains(P)
    assert g["beta11_star"] == pytest.approx(T.km2 / (T.Rm2 * T.rt))
    assert g["beta22_star"] == pytest.approx(g["beta22"] * T.km1 / T.Rm1)


def test_input_gains_are_the_same_on_every_cpu():
    # independent: sympy solves M(0) x = e_tau in exact rationals of the same floats; the
    # gains must be that exact value rounded once (LAPACK's solve differs in the last bits
    # between CPUs, and the crane preset stores the betas)
    from dobadrc.plants.crane._statics import _mass_matrix_full

    M0 = sp.Matrix(3, 3, [sp.Rational(float(v)) for v in _mass_matrix_full(PA, (0, 0, 0)).ravel()])
    k = sp.Matrix(1, 3, [sp.Rational(float(v)) for v in potential_hessian(PA)[2]])
    exact = -(k * M0.LUsolve(sp.Matrix([0, 1, 0])))[0]
    g = input_gains(P)
    assert g["beta22"] == float(exact)
    assert g["beta22_star"] == float(exact) * (PA[P_KM1] / PA[P_RM1])


def test_linearisation_matches_finite_differences_at_rest_pose():
    q = rest_pose(P, 2.5, 2.5)
    hold = holding_inputs(P, q)
    lin = linearize(P, q, inputs="voltages")
    s0 = np.concatenate([q, np.zeros(3)])
    f0 = state_derivative(PA, s0, hold["E1"], hold["E2"])
    np.testing.assert_allclose(f0, 0, atol=1e-10)
    h = 1e-6
    J = np.column_stack(
        [
            (
                state_derivative(PA, s0 + h * e, hold["E1"], hold["E2"])
                - state_derivative(PA, s0 - h * e, hold["E1"], hold["E2"])
            )
            / (2 * h)
            for e in np.eye(6)
        ]
    )
    np.testing.assert_allclose(lin["A"], J, atol=1e-6)
    Ju = np.column_stack(
        [
            (
                state_derivative(PA, s0, hold["E1"] + h, hold["E2"])
                - state_derivative(PA, s0, hold["E1"] - h, hold["E2"])
            )
            / (2 * h),
            (
                state_derivative(PA, s0, hold["E1"], hold["E2"] + h)
                - state_derivative(PA, s0, hold["E1"], hold["E2"] - h)
            )
            / (2 * h),
        ]
    )
    np.testing.assert_allclose(lin["B"], Ju, atol=1e-7)


def test_final_pose():
    q = rest_pose(P, 2.5, 2.5)
    # paper section III-A prints (0.139, 0.593, 0.974), a rounded approximation
    np.testing.assert_allclose(q, [0.139, 0.593, 0.974], atol=2e-3)
    X, Y = end_effector(PA, q)
    assert abs(X - 2.5) < 1e-9 and abs(Y - 2.5) < 1e-9
    h = holding_inputs(P, q)
    assert abs(h["link2_balance_residual"]) < 1e-9
    assert h["F"] == 0.0 and h["E2"] == 0.0
    # holding torque balances gravity and spring on link 1: tau = dV/dth1
    a = T.m1 * T.lc1 + T.m2 * T.L1
    assert h["tau"] == pytest.approx(-a * T.g * np.sin(q[1]) - T.k * (q[2] - q[1]), rel=1e-12)
    assert h["E1"] == pytest.approx(h["tau"] * T.Rm1 / T.km1)


@pytest.mark.parametrize("target", [(2.5, 3.6), (0.0, -4.0), (1.0, float("nan"))])
def test_unreachable_target_raises(target):
    with pytest.raises(ValueError, match="out of reach|finite"):
        rest_pose(P, *target)


def test_batched_equals_single():
    rng = np.random.default_rng(7)
    S = rng.uniform(-1, 1, (50, 6))
    E1, E2 = rng.uniform(-100, 100, 50), rng.uniform(-100, 100, 50)
    batch = state_derivative(PA, S, E1, E2)
    for i in range(50):
        single = state_derivative(PA, S[i], E1[i], E2[i])
        np.testing.assert_allclose(batch[i], single, rtol=1e-14, atol=0)
    S8 = rng.uniform(-1, 1, (4, 5, 8))
    b8 = state_derivative(PA, S8, 3.0, 4.0, motors=2)
    np.testing.assert_allclose(
        b8[2, 3], state_derivative(PA, S8[2, 3], 3.0, 4.0, motors=2), rtol=1e-14
    )


def test_params_validation_and_replace():
    assert P.replace(m2=60.0).m2 == 60.0
    with pytest.raises(ValueError, match="unknown crane parameter"):
        P.replace(mass=1.0)
    with pytest.raises(ValueError, match="k must be > 0"):
        CraneParams(k=-1.0)
    with pytest.raises(ValueError, match="finite"):
        CraneParams(m1=float("nan"))
    with pytest.raises(ValueError, match="motors must be"):
        state_derivative(PA, np.zeros(6), motors=3)


def test_iosystem_matches_state_derivative():
    import control

    sys = crane_iosystem(P)
    assert sys.input_labels == ["E1", "E2"] and sys.output_labels[:2] == ["y1", "y2"]
    x = np.array([0.1, 0.02, -0.03, 0.0, 0.1, 0.0])
    np.testing.assert_allclose(
        sys._rhs(0.0, x, np.array([1.0, 2.0])), state_derivative(PA, x, 1.0, 2.0)
    )
    T = np.linspace(0, 0.5, 6)
    resp = control.input_output_response(sys, T, np.zeros((2, T.size)), X0=np.zeros(6))
    np.testing.assert_allclose(resp.outputs, 0, atol=1e-12)  # upright rest is an equilibrium
