"""PID with a derivative filter: classical form, pole placement, anti-windup, beta scaling.

Independent sources: the formula ``kp + ki/s + kd s/(tf s + 1)`` evaluated directly, and the
closed loop built from the realisation and the integrator chain (:func:`nominal_loop`).
"""

import numpy as np
import pytest

from dobadrc.analysis import nominal_loop
from dobadrc.design import (
    PID,
    ROESOADRC,
    DiscreteController,
    discretize_controller,
    tuning_from_paper,
)

PTS = np.array([0.05j, 0.9j, 2.0 + 3.0j, 50.0j])


@pytest.mark.parametrize("kd, tf", [(0.0, 0.0), (0.8, 0.05), (2.5, 0.4)])
def test_classical_form_is_the_parallel_formula(kd, tf):
    c = PID(2, 1.0, kp=1.3, ki=0.4, kd=kd, tf=tf)
    ref = 1.3 + 0.4 / PTS + (kd * PTS / (tf * PTS + 1.0) if kd else 0.0)
    np.testing.assert_allclose(c.C()(PTS), ref, rtol=1e-13)
    np.testing.assert_allclose(c.e_to_u()(PTS), -ref, rtol=1e-13)
    sys = c.system().close_loop("u", "u_applied")  # the realisation, u_applied = u
    ss = [sys.C[0] @ np.linalg.solve(p * np.eye(sys.nstates) - sys.A, sys.B[:, 0]) + sys.D[0, 0]
          for p in PTS]  # fmt: skip
    np.testing.assert_allclose(ss, -ref, rtol=1e-12)


@pytest.mark.parametrize(
    "n, poles",
    [(1, [-1.0, -2.0]), (1, [-1 + 1j, -1 - 1j]), (2, [-1.0, -2.0, -3.0, -4.0]),
     (2, [-0.5 + 0.5j, -0.5 - 0.5j, -6.0, -7.0])],
)  # fmt: skip
@pytest.mark.parametrize("beta", [0.7, -2.0])
def test_pole_placement_gives_the_requested_poles(n, poles, beta):
    c = PID.from_poles(n, beta, poles)
    A = nominal_loop(c).A
    got = np.sort_complex(np.linalg.eigvals(A))
    np.testing.assert_allclose(got, np.sort_complex(np.array(poles, dtype=complex)), atol=1e-9)


@pytest.mark.parametrize("n", [1, 2])
def test_pid_on_p_o_p_c_is_the_roeso_adrc_loop(n):
    # eq 10: ROESO-ADRC is a PI (n = 1) and a filtered PID (n = 2)
    t = tuning_from_paper(n, 1.4, 0.9, eps=0.3)
    pid = PID.from_tuning(n, 2.0, t)
    np.testing.assert_allclose(pid.e_to_u()(PTS), ROESOADRC(n, 2.0, t).e_to_u()(PTS), rtol=1e-12)


def test_with_beta_keeps_beta_times_gains():
    c = PID(2, 2.0, 1.0, 0.5, 0.3, 0.1).with_beta(4.0)
    assert (c.kp, c.ki, c.kd, c.tf) == (0.5, 0.25, 0.15, 0.1)


def test_back_calculation_limits_windup():
    # saturated for 3 s, then the error reverses: with back-calculation the integral term
    # stays near the limit; without, it winds up to ki * 3 s * e
    def run(kaw):
        c = PID(1, 1.0, kp=1.0, ki=2.0, anti_windup=kaw)
        dc = DiscreteController(discretize_controller(c, 0.01, "zoh"), u_min=-1.0, u_max=1.0)
        for _ in range(300):
            dc.step(-5.0)
        return dc.state[0]

    wound, held = run(0.0), run(5.0)
    assert wound == pytest.approx(-2.0 * 5.0 * 3.0, rel=0.02)  # ki e t: no anti-windup
    assert held == pytest.approx(2.0, abs=0.05)  # ki e + k_aw (5 - i - 1) = 0


def test_auto_tracking_time():
    c = PID(2, 1.0, kp=2.0, ki=0.5, kd=0.5, tf=0.1, anti_windup="auto")
    ti, td = 2.0 / 0.5, 0.5 / 2.0
    assert c.anti_windup == pytest.approx(1.0 / np.sqrt(ti * td))


@pytest.mark.parametrize(
    "call, msg",
    [
        (lambda: PID(2, 1.0, 1.0, 1.0, kd=1.0, tf=0.0), "tf must be > 0 when kd != 0"),
        (lambda: PID.from_poles(3, 1.0, [-1, -2, -3, -4, -5, -6]), "n = 1 or 2 only"),
        (lambda: PID.from_poles(1, 1.0, [-1, -2, -3]), "places 2 poles"),
        (lambda: PID(1, 1.0, float("nan")), "kp must be a finite number"),
        (lambda: PID(1, 1.0, 1.0, anti_windup=-1.0), "anti_windup must be >= 0"),
    ],
)
def test_bad_inputs_are_refused(call, msg):
    with pytest.raises(ValueError, match=msg):
        call()
