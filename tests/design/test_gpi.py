"""GPI observers of extension degree m (:mod:`dobadrc.design._gpi`).

Independent references: the LESO (m = 1 must be its matrices to the bit and its run to the
bit); the closed loop assembled here from the chain and the controller's realisation (its
characteristic polynomial must be ``p_o p_c``); the final-value theorem on ``e/xi`` for a
polynomial disturbance (zero below degree m, ``a D_m(0) / p_cl(0)`` at degree m, ``D_m`` the
controller denominator divided by ``s^m``), against long simulations.
"""

import math

import numpy as np
import pytest

from dobadrc import Channel, ConstantReference, Scenario, TabulatedDisturbance, chain, simulate
from dobadrc.design import GPIADRC, LESOADRC, GPITuning
from dobadrc.loop import SolverSettings


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_extension_one_is_the_leso_to_the_bit(n):
    g = GPIADRC.from_paper(n, 1.7, 3.0, 1.0, 0.2, m=1)
    leso = LESOADRC.from_paper(n, 1.7, 3.0, 1.0, 0.2)
    a, b = g.system(), leso.system()
    for k in "ABCD":
        assert np.array_equal(getattr(a, k), getattr(b, k)), k
    runs = [simulate(Scenario(chain(n, beta=1.7), [Channel(output=0, input=0, controller=c,
                                                               reference=ConstantReference(1.0))],
                              t_final=3.0)) for c in (g, leso)]  # fmt: skip
    assert np.array_equal(runs[0].states, runs[1].states)


def _closed_loop(c, n, beta):
    """The nominal chain e^(n) = beta u with u = controller(e), assembled by hand."""
    sys = c.system()
    Ap = np.eye(n, k=1)
    bp = np.zeros(n)
    bp[-1] = beta
    iu = sys.index("u")
    cu = sys.C[iu]
    k = sys.A.shape[0]
    A = np.zeros((n + k, n + k))
    A[:n, :n] = Ap
    A[:n, n:] = np.outer(bp, cu)
    A[n:, :1] += sys.B[:, [0]]  # e = x_1
    A[n:, n:] = sys.A + np.outer(sys.B[:, 1], cu)
    return A


@pytest.mark.parametrize("n, m", [(1, 2), (2, 2), (2, 3), (3, 2), (1, 3)])
def test_the_closed_loop_is_the_product_of_the_designed_polynomials(n, m):
    c = GPIADRC(n, 2.0, GPITuning.from_bandwidths(n, m, 1.5, 6.0))
    got = np.poly(_closed_loop(c, n, 2.0))
    want = c.closed_loop_polynomial()
    np.testing.assert_allclose(got, want, rtol=1e-7)
    assert want.size == 2 * n + m + 1
    H = c.e_to_u()
    assert np.allclose(H.den[-m:], 0.0) and abs(H.den[-m - 1]) > 1e-6  # m integrators


def _final_error(c, n, xi, t_final):
    ch = Channel(output=0, input=0, controller=c, reference=ConstantReference(0.0), name="y")
    sc = Scenario(chain(n, beta=c.beta), [ch], [TabulatedDisturbance(1, xi, dt=0.01)],
                  t_final=t_final, solver=SolverSettings(rtol=1e-11, atol=1e-12))  # fmt: skip
    res = simulate(sc)
    assert res.completed
    return res.signals()["y.e"][-1]


@pytest.mark.parametrize("n", [1, 2])
def test_a_polynomial_disturbance_below_degree_m_leaves_no_steady_error(n):
    a = 0.5
    for m in (1, 2, 3):
        c = GPIADRC(n, 1.0, GPITuning.from_bandwidths(n, m, 2.0, 8.0))
        deg = m - 1  # the largest degree it rejects: t^(m-1)
        e = _final_error(c, n, lambda t, d=deg: a * t**d / math.factorial(d), 30.0)
        assert abs(e) < 1e-7, (m, e)
        # one degree more: a constant error, the final value of e/xi times a / s^(m+1)
        D = c.e_to_u().den
        want = a * D[-m - 1] / c.closed_loop_polynomial()[-1]
        e1 = _final_error(c, n, lambda t, d=m: a * t**d / math.factorial(d), 30.0)
        assert e1 == pytest.approx(want, rel=1e-5), (m, e1, want)
        assert abs(want) > 1e-4


def test_the_design_command_prints_a_gpi_form(capsys):
    import json

    from dobadrc.cli import main

    argv = ["design", "--scheme", "gpi_adrc", "--order", "2", "--extension", "3", "--beta",
            "1.0", "--wn", "3", "--zeta", "1", "--eps", "0.2", "--json"]  # fmt: skip
    assert main(argv) == 0
    d = json.loads(capsys.readouterr().out)
    c = GPIADRC.from_paper(2, 1.0, 3.0, 1.0, 0.2, m=3)
    assert d["scheme"] == "gpi_adrc" and len(d["tuning"]["p_o"]) == 2 + 3 + 1
    np.testing.assert_allclose(d["closed_loop_poly"], c.closed_loop_polynomial())
    z = c.z_xi()  # the estimate follows xi at low frequency: z/xi(0) = 1
    assert abs(z(1e-9j) - 1.0) < 1e-6


def test_a_channel_names_the_extension_degree():
    ch = Channel(output=0, input=0, order=2, scheme="gpi_adrc", beta=1.0, tuning=(3.0, 1.0, 0.2),
                 extension=3)  # fmt: skip
    assert ch.design().m == 3
    assert Channel(output=0, input=0, order=2, scheme="gpi_adrc", beta=1.0,
                   tuning=(3.0, 1.0, 0.2)).design().m == 2  # fmt: skip
    with pytest.raises(ValueError, match="gpi_adrc"):
        Channel(output=0, input=0, order=2, scheme="dob_adrc", beta=1.0, tuning=(3.0, 1.0, 0.2),
                extension=3)  # fmt: skip
