"""``dobadrc._roots.brentq`` against ``scipy.optimize.brentq`` (the reference it ports): the
same root to the last bit, the same iterations and function calls, the same errors."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import optimize

from dobadrc._roots import brentq

finite = st.floats(-10.0, 10.0, allow_nan=False)


def _scipy(f, a, b, **kw):
    root, res = optimize.brentq(f, a, b, full_output=True, **kw)
    return root, res.iterations, res.function_calls


@settings(max_examples=300, deadline=None)
@given(
    st.lists(finite, min_size=1, max_size=5),
    st.floats(0.1, 5.0),
    st.floats(-3.0, 3.0),
    # scipy's defaults (xtol 2e-12, rtol 4 eps), those of the crane and margins, a loose pair
    st.sampled_from([(2e-12, 4 * np.finfo(float).eps), (1e-15, 1e-15), (1e-6, 1e-10)]),
)
def test_same_root_iterations_and_calls_as_scipy(roots, k, shift, tols):
    # a polynomial with real roots times a positive factor, and a transcendental term
    def f(x):
        v = math.exp(k * math.sin(x)) * math.prod(x - r for r in roots)
        return v + 1e-3 * shift * math.tanh(x)

    a, b = -11.0, 11.5
    if f(a) * f(b) > 0:
        b = 12.5
    if f(a) * f(b) > 0:
        with pytest.raises(ValueError, match="different signs"):
            brentq(f, a, b)
        return
    xtol, rtol = tols
    try:
        want = _scipy(f, a, b, xtol=xtol, rtol=rtol)
    except RuntimeError:  # e.g. a triple root at 0: neither converges in 100 iterations
        with pytest.raises(RuntimeError, match="no convergence"):
            brentq(f, a, b, xtol=xtol, rtol=rtol)
        return
    ours = brentq(f, a, b, xtol=xtol, rtol=rtol, full_output=True)
    assert ours == want
    assert brentq(f, a, b, xtol=xtol, rtol=rtol) == ours[0]


def test_the_crane_rest_pose_residual_gives_scipys_root():
    # the equation the crane's rest pose solves (plants.crane_statics), in scipy's words
    from dobadrc.plants.crane import CraneParams, rest_pose

    p = CraneParams()
    bgk = p.m2 * p.g * p.lc2 / p.k
    Y = 0.72

    def resid(th2):
        return p.L1 * np.cos(th2 - bgk * np.sin(th2)) + p.L2 * np.cos(th2) - Y

    grid = np.linspace(0.0, np.pi, 4001)
    r = resid(grid)
    i = np.nonzero(np.sign(r[:-1]) != np.sign(r[1:]))[0][0]
    kw = dict(xtol=1e-15, rtol=4 * np.finfo(float).eps)
    want = optimize.brentq(resid, grid[i], grid[i + 1], **kw)
    assert brentq(resid, grid[i], grid[i + 1], **kw) == want
    assert abs(rest_pose(p, 0.0, Y)[2]) == want


def test_endpoint_roots_errors_and_non_convergence_match_scipy():
    # a root at an end: scipy leaves its iteration count unset there (garbage), so the root
    # and the two calls are compared
    assert brentq(lambda x: x, 0.0, 1.0, full_output=True) == (0.0, 0, 2)
    assert _scipy(lambda x: x, 0.0, 1.0)[::2] == (0.0, 2)
    assert brentq(lambda x: x - 1.0, 0.0, 1.0) == 1.0
    for kw, msg in (({"xtol": 0.0}, "xtol too small"), ({"rtol": 1e-17}, "rtol too small")):
        with pytest.raises(ValueError, match=msg):
            optimize.brentq(lambda x: x, -1.0, 1.0, **kw)
        with pytest.raises(ValueError, match=msg):
            brentq(lambda x: x, -1.0, 1.0, **kw)
    with pytest.raises(ValueError, match="NaN"):
        brentq(lambda x: math.nan if x > 0.2 else x, -1.0, 1.0)
    with pytest.raises(RuntimeError, match="no convergence in 3"):
        brentq(lambda x: x**3 - 0.3, -1.0, 1.0, maxiter=3)
    with pytest.raises(RuntimeError):
        optimize.brentq(lambda x: x**3 - 0.3, -1.0, 1.0, maxiter=3)


def test_a_crane_run_imports_neither_scipy_optimize_nor_scipy_signal():
    # the reason for the port: a crane run (every command, every sweep worker) starts
    # without the 0.3 s of scipy.optimize and the 1.4 s of scipy.signal
    import subprocess
    import sys

    code = (
        "import sys\n"
        "from dobadrc.experiments.crane import CraneScenario, simulate_crane\n"
        "simulate_crane(CraneScenario(), 'dob_adrc', record=False)\n"
        "print(sorted(m for m in ('scipy.optimize', 'scipy.signal') if m in sys.modules))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
