"""The compiled DOP853 (``SolverSettings.method = "dop853"``) takes exactly the steps of the
published method.

Independent references:

* scipy's ``DOP853`` (``scipy.integrate``), stepped here on the same loop right-hand side (the
  compiled one, called from Python by the reference engine's adapter, with the left limit at
  each break): on a loop whose step sequence does not hang on rounding, the number of
  right-hand-side evaluations is equal, an exact integer that any change to the tableau, the
  error norm, the step controller or the initial step moves;
* a plain-Python DOP853 written here from the method's description (Hairer, Norsett & Wanner,
  Solving ODEs I, sec. II.10 and ``dop853.f``; error norm, controller and initial step as
  scipy documents them), summing the stages in the kernel's order: on the crane, whose steps
  do hang on rounding (scipy's BLAS dot products give other steps from ~0.1 s on), its
  evaluations and final state are the kernel's to the bit;
* the tableau itself against scipy's ``dop853_coefficients``, every number bit for bit.
"""

import math
from dataclasses import replace

import numpy as np
import pytest

from dobadrc import (
    Channel,
    ConstantReference,
    Scenario,
    SineDisturbance,
    StepDisturbance,
    chain,
    simulate,
)
from dobadrc.loop import build
from dobadrc.simulation import _dop853_tableau as T
from dobadrc.simulation._finish import recorded_times
from dobadrc.simulation._reference_engine import _rhs_callable, left_limit


def test_tableau_is_scipys_bit_for_bit():
    from scipy.integrate._ivp import dop853_coefficients as d

    for name in ("A", "B", "C", "D", "E3", "E5"):
        assert np.array_equal(getattr(T, name), getattr(d, name)), name
    # a consistency check the transcription must meet: the weights sum to 1, c_i = sum_j a_ij
    assert math.isclose(T.B.sum(), 1.0, rel_tol=1e-14)
    np.testing.assert_allclose(T.A[: T.N_STAGES].sum(axis=1), T.C[: T.N_STAGES], atol=1e-14)


def _dense_steps(t_out, steps) -> int:
    """How many accepted steps ``(t_old, t_new]`` hold a recorded sample (the compiled engine
    evaluates the interpolant's 3 extra stages for those only)."""
    return sum(bool(np.any((t_out > a) & (t_out <= b))) for a, b in steps)


def _seq(K, w):
    """``sum_j w_j K_j`` summed in order j = 0, 1, ... (the kernel's order)."""
    acc = np.zeros(K.shape[1])
    for j, wj in enumerate(w):
        acc = acc + K[j] * wj
    return acc


def dop853(rhs, s, breaks, rtol, atol, *, e3_weight=0.01):
    """DOP853 over each stretch between breaks (fresh initial step at each); returns
    ``(s_final, n_rhs, accepted steps)``; stages at a stretch's end see its left limit."""
    s = np.array(s, dtype=float)
    n, ns = 0, s.size
    steps = []
    A, B, C, E3, E5 = T.A, T.B, T.C, T.E3, T.E5
    for t, t_end in zip(breaks[:-1], breaks[1:], strict=True):
        f = left_limit(rhs, t_end)
        f0 = f(t, s)
        sc = atol + np.abs(s) * rtol
        d0, d1 = math.sqrt(np.sum((s / sc) ** 2) / ns), math.sqrt(np.sum((f0 / sc) ** 2) / ns)
        h0 = min(1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1, t_end - t)
        f1 = f(t + h0, s + h0 * f0)
        d2 = math.sqrt(np.sum(((f1 - f0) / sc) ** 2) / ns) / h0
        h1 = max(1e-6, h0 * 1e-3) if max(d1, d2) <= 1e-15 else (0.01 / max(d1, d2)) ** (1 / 8)
        h = min(100 * h0, h1, t_end - t)
        n += 2
        rejected = False
        while t < t_end:
            t_new = t_end if t + h >= t_end else t + h
            h = t_new - t
            K = np.zeros((T.N_STAGES + 1, ns))
            K[0] = f0
            for st in range(1, T.N_STAGES):
                K[st] = f(t + C[st] * h, s + _seq(K[:st], A[st, :st]) * h)
            s_new = s + h * _seq(K[: T.N_STAGES], B)
            K[T.N_STAGES] = f(t + h, s_new)
            n += T.N_STAGES
            scale = atol + np.maximum(np.abs(s), np.abs(s_new)) * rtol
            e5 = float(np.sum((_seq(K, E5) / scale) ** 2))
            e3 = float(np.sum((_seq(K, E3) / scale) ** 2))
            err = 0.0 if e5 == e3 == 0.0 else abs(h) * e5 / math.sqrt((e5 + e3_weight * e3) * ns)
            if err < 1.0:
                fac = 10.0 if err == 0.0 else min(10.0, 0.9 * err ** (-1 / 8))
                h *= min(1.0, fac) if rejected else fac
                steps.append((t, t_new))
                t, s, f0, rejected = t_new, s_new, K[T.N_STAGES], False
            else:
                h *= max(0.2, 0.9 * err ** (-1 / 8))
                rejected = True
    return s, n, steps


def _loop(dist):
    ch = Channel(output=0, input=0, order=2, scheme="dob_adrc", beta=1.0,
                 tuning=(4.0, 1.0, 0.2), reference=ConstantReference(0.0))  # fmt: skip
    sc = Scenario(chain(2), [ch], dist, t_final=6.0)
    return sc.replace(solver=replace(sc.solver, method="dop853"))


LOOPS = {
    "sine load": [SineDisturbance(input=1, amplitude=1.0, omega=3.0)],
    "step load at 2.5 s": [StepDisturbance(input=1, amplitude=1.0, time=2.5)],
}


def _scipy_dop853(setup, rtol, atol, t_out):
    """scipy's DOP853 stepped over each stretch: ``(s_final, n_rhs as the kernel counts)``."""
    from scipy.integrate import DOP853

    rhs, _, _ = _rhs_callable(setup)
    s = setup.run.x0[: setup.run.ns].copy()
    n, steps = 0, []
    for a, b in zip(setup.breaks[:-1], setup.breaks[1:], strict=True):
        sol = DOP853(left_limit(rhs, b), a, s, b, rtol=rtol, atol=atol)
        while sol.status == "running":
            t0 = sol.t
            sol.step()
            steps.append((t0, sol.t))
        n += sol.nfev
        s = sol.y
    return s, n + 3 * _dense_steps(t_out, steps)


@pytest.mark.parametrize("name", list(LOOPS))
@pytest.mark.parametrize(("rtol", "atol", "record"), [(1e-4, 1e-12, False), (1e-9, 1e-14, True)])
def test_compiled_steps_equal_scipys_dop853(name, rtol, atol, record):
    loop = _loop(LOOPS[name])
    setup = build(loop)
    s_ref, n_ref = _scipy_dop853(setup, rtol, atol, recorded_times(setup, record))
    res = simulate(loop, "fast", record, rtol=rtol, atol=atol)
    assert res.status == "completed"
    # equal here (986 .. 8462 evaluations); one step (12) is allowed for a rounding flip of
    # one accept decision on another CPU, as scipy sums the stages in BLAS's order
    assert abs(res.n_rhs - n_ref) <= 12
    np.testing.assert_allclose(res.final_state, s_ref, rtol=1e-9, atol=1e-12)


def test_recorded_samples_are_scipys_dense_output():
    """The interpolant of order 7 at the recorded samples equals scipy's (the reference
    engine records ``solve_ivp(method="DOP853").sol``) to rounding; a wrong row of D or
    sign in the recurrence is off by far more than the tolerance."""
    loop = _loop(LOOPS["step load at 2.5 s"])
    a = simulate(loop, "fast", True, rtol=1e-9, atol=1e-14)
    b = simulate(loop, "reference", True, rtol=1e-9, atol=1e-14)
    assert a.states.shape == b.states.shape
    scale = np.max(np.abs(b.states), axis=0)
    assert np.max(np.abs(a.states - b.states) / scale) < 1e-10


@pytest.fixture(scope="module")
def crane():
    from dobadrc.experiments.crane import CraneScenario

    sc = CraneScenario().to_scenario("dob_adrc")
    return sc.replace(solver=replace(sc.solver, method="dop853", norm_size=None))


def test_crane_steps_equal_the_documented_method_to_the_bit(crane):
    rtol = atol = 1e-6
    setup = build(crane)
    rhs, _, _ = _rhs_callable(setup)
    s_py, n_py, steps = dop853(rhs, setup.run.x0[: setup.run.ns], list(setup.breaks), rtol, atol)
    n_py += 3 * _dense_steps(recorded_times(setup, False), steps)
    res = simulate(crane, "fast", False, rtol=rtol, atol=atol)
    assert res.status == "completed"
    assert res.n_rhs == n_py  # 16,193 evaluations on this machine
    np.testing.assert_allclose(res.final_state, s_py, rtol=1e-12, atol=1e-12)
    # the control: the error norm's e3 weight of 1 instead of 0.01 (a misread of the method)
    # takes other steps
    _, n_bug, _ = dop853(rhs, setup.run.x0[: setup.run.ns], list(setup.breaks), rtol, atol,
                         e3_weight=1.0)  # fmt: skip
    assert abs(n_bug - n_py) > 100


def test_a_batch_member_equals_the_same_run_alone(crane):
    from dobadrc.simulation import run_batch

    betas = (0.8, 1.0, 1.25)
    scs = [crane.replace(channels=[replace(ch, beta_scale=b) for ch in crane.channels])
           for b in betas]  # fmt: skip
    batch = run_batch([build(s) for s in scs], False)
    for s, r in zip(scs, batch, strict=True):
        alone = simulate(s, "fast", False)
        assert r.n_rhs == alone.n_rhs
        assert np.array_equal(r.final_state, alone.final_state)


def test_the_method_is_a_config_key(tmp_path):
    from dobadrc.config import load_config

    base = (
        't_final = 1.0\n[plant]\nkind = "chain"\norder = 2\n[plant.params]\nbeta = 2.0\n'
        "[[channel]]\norder = 2\nbeta = 2.0\nwn = 4.0\nzeta = 1.0\neps = 0.25\n"
    )
    p = tmp_path / "a.toml"
    p.write_text(base + '[solver]\nmethod = "dop853"\n')
    assert load_config(p).solver.method == "dop853"
    p.write_text(base + '[solver]\nmethod = "rk4"\n')
    with pytest.raises(ValueError, match="method must be one of dopri5, dop853"):
        load_config(p)
