"""The vectorisable ``sin``, ``cos`` and ``exp`` (``dobadrc._vecmath``) are right to 1 ulp,
keep libm's special values, and vectorise.

Independent reference: mpmath at 40 significant digits, rounded to the nearest double only
to find the ulp; the error is measured in units of that ulp (a subnormal's ulp is 2^-1074).
Seeded random samples over each range, plus the doubles nearest to k pi/2, where the
reduction cancels (``r`` of 1e-18 at 58 pi/2: a reduction without the tail of pi/2 is 1e4
ulp off there).  Measured on this machine: 0.75 ulp for ``sin``/``cos``, 0.90 ulp for
``exp`` in the normal range and 1.0 ulp of a subnormal."""

import math
import platform
import re

import mpmath
import numba
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dobadrc import _vecmath as V

mpmath.mp.dps = 40


def _ulp_errors(got, x, f):
    out = []
    for g, xi in zip(got, x, strict=True):
        ref = f(mpmath.mpf(float(xi)))
        rf = float(ref)
        if rf == 0.0:
            out.append(0.0 if g == 0.0 else abs(g) / 5e-324)
            continue
        ulp = math.ulp(rf) if abs(rf) >= 2.2250738585072014e-308 else 5e-324
        out.append(float(abs(mpmath.mpf(float(g)) - ref)) / ulp)
    return np.array(out)


def _near_multiples_of_pi_over_2(ks):
    return np.array([float(k * mpmath.pi / 2) for k in ks])


RNG = np.random.default_rng(20261222)
CASES = {
    "sin": (V.sin_into, mpmath.sin, [
        RNG.uniform(-math.pi, math.pi, 2000),
        RNG.uniform(-1e4, 1e4, 2000),
        RNG.uniform(-V.REDUCE_LIMIT, V.REDUCE_LIMIT, 2000),
        _near_multiples_of_pi_over_2(list(range(1, 1500)) + [58, 2**18, 2**19 - 7, 509295]),
        np.geomspace(1e-300, 1e-8, 300),
    ]),
    "cos": (V.cos_into, mpmath.cos, [
        RNG.uniform(-math.pi, math.pi, 2000),
        RNG.uniform(-1e4, 1e4, 2000),
        RNG.uniform(-V.REDUCE_LIMIT, V.REDUCE_LIMIT, 2000),
        _near_multiples_of_pi_over_2(list(range(1, 1500)) + [2**18 + 1, 509295]),
    ]),
    "exp": (V.exp_into, mpmath.exp, [
        RNG.uniform(-1.0, 1.0, 2000),
        RNG.uniform(-745.13, 709.78, 3000),
        RNG.uniform(-745.13, -708.0, 1000),  # subnormal results
        -np.geomspace(1e-300, 1e-3, 200),
        np.geomspace(1e-300, 1e-3, 200),
    ]),
}  # fmt: skip


@pytest.mark.parametrize("name", list(CASES))
def test_within_one_ulp_against_mpmath(name):
    fn, ref, ranges = CASES[name]
    for x in ranges:
        out = np.empty_like(x)
        fn(x, out)
        err = _ulp_errors(out, x, ref)
        assert err.max() <= 1.0, (name, x[np.argmax(err)], err.max())


SPECIAL = np.array([0.0, -0.0, math.inf, -math.inf, math.nan, 1e300, -1e22, 2.0**60,
                    V.REDUCE_LIMIT * 1.5, 5e-324, -1e-310, 709.78, 709.79, -745.13, -745.14,
                    -708.5])  # fmt: skip


@pytest.mark.parametrize(("fn", "ref"), [(V.sin_into, math.sin), (V.cos_into, math.cos),
                                         (V.exp_into, math.exp)])  # fmt: skip
def test_special_values_are_libms(fn, ref):
    out = np.empty_like(SPECIAL)
    fn(SPECIAL, out)
    for x, got in zip(SPECIAL, out, strict=True):
        try:
            want = ref(x)
        except (ValueError, OverflowError):  # Python's math raises where C returns nan/inf
            want = math.nan if math.isinf(x) and ref is not math.exp else math.inf
        if math.isnan(want):
            assert math.isnan(got), (ref.__name__, x, got)
        elif ref is math.exp or abs(x) > V.REDUCE_LIMIT or x == 0.0:
            # the same value and sign (libm's own beyond the limit; exact at 0, inf)
            assert got == want and math.copysign(1, got) == math.copysign(1, want), (x, got)
        else:
            assert abs(got - want) <= math.ulp(want), (ref.__name__, x, got, want)


def test_the_scalar_forms_equal_the_array_forms_bit_for_bit():
    """A value alone (``sin(x)`` inside one run) and in an array (a batch) are the same
    bits, fix-up lanes included."""

    @numba.njit
    def scalar(x, out, which):
        for i in range(x.size):
            out[i] = V.sin(x[i]) if which == 0 else V.cos(x[i]) if which == 1 else V.exp(x[i])

    x = np.concatenate([RNG.uniform(-2e6, 2e6, 500), RNG.uniform(-800, 800, 500), SPECIAL])
    for which, fn in enumerate((V.sin_into, V.cos_into, V.exp_into)):
        a, b = np.empty_like(x), np.empty_like(x)
        scalar(x, a, which)
        fn(x, b)
        assert np.array_equal(a.view(np.int64), b.view(np.int64))


@pytest.mark.skipif(platform.machine() not in ("x86_64", "AMD64"), reason="reads x86 code")
@pytest.mark.parametrize("which", ["sin_fast", "cos_fast", "exp_fast"])
def test_a_loop_over_values_vectorises(which):
    """The machine code multiplies packed doubles (``mulpd``: 2, 4 or 8 lanes at once);
    the control, libm's ``sin`` in the same loop, has LLVM's vector ``llvm.sin`` intrinsic
    in its IR but no packed arithmetic in its code: each lane is a call."""
    f = getattr(V, which)

    @numba.njit(cache=False)
    def own(x, out):
        for i in range(x.size):
            out[i] = f(x[i])

    @numba.njit(cache=False)
    def libm(x, out):
        for i in range(x.size):
            out[i] = math.sin(x[i])

    x = np.linspace(-3.0, 3.0, 64)
    out = np.empty_like(x)
    packed = re.compile(r"\bv?mulpd\b")
    own(x, out)
    libm(x, out)
    assert packed.search(own.inspect_asm(own.signatures[0]))
    control = libm.inspect_asm(libm.signatures[0])
    assert not packed.search(control) and re.search(r"\$sin\b", control)


@settings(max_examples=300, deadline=None)
@given(st.floats(min_value=-V.REDUCE_LIMIT, max_value=V.REDUCE_LIMIT))
def test_sin_squared_plus_cos_squared_is_one(x):
    s, c = np.empty(1), np.empty(1)
    V.sin_into(np.array([x]), s)
    V.cos_into(np.array([x]), c)
    # near 1 the doubles are 2^-53 apart below and 2^-52 above: measured, at most 2 * 2^-53
    # (the double above 1) over 6e6 seeded values on the three ranges; 4 * 2^-53 allows the
    # next one
    assert abs(s[0] ** 2 + c[0] ** 2 - 1.0) <= 4 * 2.0**-53
