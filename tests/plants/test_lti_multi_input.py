"""A multi-input, multi-output plant in closed loop against the same loop written here, for
every way to make one: from its matrices, from Python functions, from a python-control
``NonlinearIOSystem``.

Independent reference: ``scipy.integrate.solve_ivp`` (DOP853, rtol 1e-12) of the plant
``x' = A x + B u, y = C x`` given by its matrices and each channel's controller from its own
realisation (``design.system()`` closed with ``u_applied = u``: ``u = H(s) e``), ``e = y - r``,
ISE as states; ``B`` deliberately not symmetric, so that a transposed ``B`` (or ``C``) moves
every number."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from dobadrc import Channel, ConstantReference, Plant, Scenario, SolverSettings, simulate

A = np.array([[0.0, 1.0, 0.0, 0.0], [-2.0, -0.5, 0.3, 0.0],
              [0.0, 0.0, 0.0, 1.0], [0.4, 0.0, -3.0, -0.8]])  # fmt: skip
B = np.array([[0.0, 0.0], [1.5, 0.2], [0.0, 0.0], [-0.3, 0.9]])
C = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]])
R = (0.4, -0.25)


def _reference(channels, t_final):
    Hs = []
    for ch in channels:
        s = ch.design().system().close_loop("u", "u_applied")
        iu = s.index("u")
        Hs.append((s.A, s.B[:, 0], s.C[iu], float(s.D[iu, 0])))
    sizes = [h[0].shape[0] for h in Hs]
    starts = [4 + sum(sizes[:i]) for i in range(len(Hs))]
    n_ctrl = 4 + sum(sizes)

    def rhs(t, z):
        x = z[:4]
        e = C @ x - np.array(R)
        u = np.zeros(2)
        dz = np.zeros_like(z)
        for i, (Ah, bh, ch_, dh) in enumerate(Hs):
            xc = z[starts[i] : starts[i] + sizes[i]]
            u[channels[i].input] = ch_ @ xc + dh * e[i]
            dz[starts[i] : starts[i] + sizes[i]] = Ah @ xc + bh * e[i]
        dz[:4] = A @ x + B @ u
        dz[n_ctrl:] = e**2
        return dz

    z0 = np.zeros(n_ctrl + 2)
    sol = solve_ivp(rhs, (0.0, t_final), z0, method="DOP853", rtol=1e-12, atol=1e-14)
    return sol.y[-2:, -1]


def _f(t, x, u, p):
    return A @ x + B @ u


def _h(t, x, u, p):
    return C @ x


def _plant(kind):
    if kind == "lti":
        return Plant.from_lti((A, B, C, np.zeros((2, 2))))
    if kind == "functions":
        return Plant.from_functions(_f, _h, states=4, inputs=["u1", "u2"], outputs=["y1", "y2"])
    import control

    sys = control.nlsys(_f, _h, states=4, inputs=2, outputs=2, name="twoio")
    return Plant.from_nlsys(sys)


@pytest.mark.parametrize("kind", ["lti", "functions", "nlsys"])
@pytest.mark.parametrize("engine", ["fast", "reference"])
def test_a_two_input_two_output_loop_matches_the_loop_written_here(engine, kind):
    plant = _plant(kind)
    chans = tuple(
        Channel(
            output=i,
            input=i,
            order=2,
            scheme="dob_adrc",
            beta=float(B[2 * i + 1, i]),
            tuning=(3.0, 1.0, 0.25),
            reference=ConstantReference(R[i]),
            feedforward=False,
            name=f"y{i}",
        )  # fmt: skip
        for i in range(2)
    )
    sc = Scenario(plant, chans, t_final=4.0, solver=SolverSettings(rtol=1e-11, atol=1e-13))
    res = simulate(sc, engine, False)
    ref = _reference(chans, 4.0)
    for i in range(2):
        assert res.ISE(f"y{i}") == pytest.approx(ref[i], rel=1e-6)
