"""The compiled Dormand-Prince (``method = "dopri5"``) takes exactly the steps its documented
algorithm takes.

Independent reference: a plain-Python Dormand-Prince 5(4) written here from the published
method (Dormand & Prince 1980 tableau, as in Hairer, Norsett & Wanner, Solving ODEs I,
sec. II.4; error norm the RMS of ``err_i / (atol + rtol max(|s_i|, |s_new,i|))``, as scipy's
RK45 and the integrator's docstring state; step factor ``0.9 err^(-1/5)`` clipped to
[0.2, 5]; Hairer's initial step), run on the same loop right-hand side (the compiled one,
called from Python by the reference engine's adapter).  The number of right-hand-side
evaluations is an exact integer that any change to the error scale, the controller or the
restart at breaks moves; the final state agrees to rounding (the two sum the stages in
another order).

A control shows the comparison has teeth: the same Python integrator with the error scale
taken from the old state only (a deliberate bug from an audit of the suite) takes 5-20 % more
steps on this run, whose states cross zero again and again.
"""

import math

import numpy as np
import pytest

from dobadrc import Channel, ConstantReference, Scenario, SineDisturbance, chain, simulate
from dobadrc.loop import SolverSettings, build
from dobadrc.simulation._reference_engine import _rhs_callable

C = [0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0]
A = [
    [],
    [1 / 5],
    [3 / 40, 9 / 40],
    [44 / 45, -56 / 15, 32 / 9],
    [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729],
    [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656],
]
B = [35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84]
E = [-71 / 57600, 0.0, 71 / 16695, -71 / 1920, 17253 / 339200, -22 / 525, 1 / 40]


def dopri(rhs, s, breaks, rtol, atol, *, old_scale_only=False):
    """Integrate over each stretch between breaks (fresh initial step at each); returns
    ``(s_final, n_rhs)``.  Stages at a stretch's end see its left limit."""
    s = np.array(s, dtype=float)
    n_rhs = 0
    for t, t_end in zip(breaks[:-1], breaks[1:], strict=True):
        t_left = math.nextafter(t_end, -math.inf)
        k0 = rhs(t, s)
        n_rhs += 1
        sc = atol + rtol * np.abs(s)
        d0, d1 = np.sqrt(np.mean((s / sc) ** 2)), np.sqrt(np.mean((k0 / sc) ** 2))
        h = min(1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1, t_end - t)
        while t < t_end:
            h_try, last = h, t + h >= t_end
            if last:
                h = t_end - t
            K = [k0]
            for st in range(1, 6):
                y = s + h * sum(a * k for a, k in zip(A[st], K, strict=False))
                K.append(rhs(min(t + C[st] * h, t_left), y))
            s_new = s + h * sum(b * k for b, k in zip(B, K, strict=False))
            K.append(rhs(t_left if last else t + h, s_new))
            n_rhs += 6
            big = np.abs(s) if old_scale_only else np.maximum(np.abs(s), np.abs(s_new))
            e = h * sum(c * k for c, k in zip(E, K, strict=True))
            err = math.sqrt(np.mean((e / (atol + rtol * big)) ** 2))
            if err <= 1.0:
                t, s, k0 = (t_end if last else t + h), s_new, K[6]
                fac = 5.0 if err == 0.0 else min(5.0, max(0.2, 0.9 * err**-0.2))
                h = (h_try if last and h < h_try else h) * (1.0 if last else fac)
            else:
                h *= max(0.2, 0.9 * err**-0.2)
    return s, n_rhs


@pytest.fixture(scope="module")
def loop():
    """A set point held against a sine load: every state crosses zero again and again, where
    the error scale's ``max(|s|, |s_new|)`` matters most; no break inside the run."""
    ch = Channel(output=0, input=0, order=2, scheme="dob_adrc", beta=1.0,
                 tuning=(4.0, 1.0, 0.2), reference=ConstantReference(0.0))  # fmt: skip
    return Scenario(chain(2), [ch], [SineDisturbance(input=1, amplitude=1.0, omega=3.0)],
                    t_final=6.0, solver=SolverSettings(method="dopri5"))  # fmt: skip


@pytest.mark.parametrize(("rtol", "atol"), [(1e-4, 1e-12), (1e-8, 1e-16)])
def test_compiled_steps_equal_the_documented_algorithm(loop, rtol, atol):
    setup = build(loop)
    rhs, _, _ = _rhs_callable(setup)
    s0 = setup.run.x0[: setup.run.ns]
    s_py, n_py = dopri(rhs, s0, list(setup.breaks), rtol, atol)
    res = simulate(loop, "fast", False, rtol=rtol, atol=atol)
    assert res.status == "completed"
    # equal here (1015 and 5947 evaluations); one step (6) is allowed for a rounding flip of
    # one accept decision on another CPU, as the two sum the stages in another order
    assert abs(res.n_rhs - n_py) <= 6
    np.testing.assert_allclose(res.final_state, s_py, rtol=1e-8, atol=1e-12)
    # the control: the old-state-only scale takes 5-20 % more evaluations on this run
    _, n_bug = dopri(rhs, s0, list(setup.breaks), rtol, atol, old_scale_only=True)
    assert n_bug > 1.04 * n_py
