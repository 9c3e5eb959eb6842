"""``sin``, ``cos`` and ``exp`` as branch-free numba functions that LLVM vectorises across a
loop of independent values (libm's calls do not vectorise: each is an opaque call).

Error bounds (``tests/test_vecmath.py`` measures them against mpmath at 40 digits):

============  =======================  ===========  ========
function      domain                   bound [ulp]  measured
============  =======================  ===========  ========
``sin_fast``  ``|x| <= REDUCE_LIMIT``  1            0.75
``cos_fast``  ``|x| <= REDUCE_LIMIT``  1            0.75
``exp_fast``  every double             1            0.90
============  =======================  ===========  ========

``sin``/``cos`` outside ``|x| <= REDUCE_LIMIT`` (and at inf, NaN) defer to libm, which is
then within 1 ulp; the ``*_into`` array forms run the branch-free loop over every element,
then fix those up.  Special values are libm's: ``sin(-0.0) = -0.0``, ``sin(inf) = nan``,
``exp(-inf) = 0``, ``exp(inf) = inf``, ``exp(nan) = nan``; ``exp`` overflows to ``inf`` above
709.78 and underflows through the subnormals to 0 below -745.13.

Method: Cody-Waite reduction (``x = k pi/2 + r`` with pi/2 in three 33-bit parts and a tail, exact
for ``|k| < 2^20``; ``x = k ln 2 + r`` with ln 2 in two parts) and the minimax polynomials of
fdlibm's ``__kernel_sin``/``__kernel_cos`` (Sun Microsystems, 1993) on ``|r| <= pi/4``; for
``exp``, Taylor's polynomial of degree 13 on ``|r| <= ln(2)/2`` (remainder below 5e-18) and
``2^k`` built from its bits.  The nearest integer is taken with the 1.5 * 2^52 addition,
because ``math.floor`` returns an integer in numba and that conversion stops LLVM from
vectorising the loop.

References: W. J. Cody, W. Waite, Software Manual for the Elementary Functions, Prentice-Hall
1980; J.-M. Muller, Elementary Functions, 3rd ed., Birkhauser 2016, ch. 11.
"""

from __future__ import annotations

import math

import numba
from llvmlite import ir
from numba.core import types
from numba.extending import intrinsic

__all__ = [
    "REDUCE_LIMIT",
    "cos",
    "cos_fast",
    "cos_into",
    "exp",
    "exp_fast",
    "exp_into",
    "sin",
    "sin_fast",
    "sin_into",
]

_inline = numba.njit(cache=True, error_model="numpy", inline="always")
_jit = numba.njit(cache=True, error_model="numpy")

#: ``sin``/``cos`` reduce in-line for ``|x|`` up to here (k < 2^19 quarter turns)
REDUCE_LIMIT = 8.0e5

_ROUND = 6755399441055744.0  # 1.5 * 2^52: (v + _ROUND) - _ROUND rounds v to an integer
_TWO_OVER_PI = 6.36619772367581382433e-01
_PIO2_1 = 1.57079632673412561417e00  # first 33 bits of pi/2
_PIO2_2 = 6.07710050630396597660e-11  # next 33 bits
_PIO2_3 = 2.02226624871116645580e-21  # next 33 bits
_PIO2_3T = 8.47842766036889956997e-32  # pi/2 - (the three above)
_S1, _S2, _S3 = -1.66666666666666324348e-01, 8.33333333332248946124e-03, -1.98412698298579493134e-04
_S4, _S5, _S6 = 2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10
_C1, _C2, _C3 = 4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05
_C4, _C5, _C6 = -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11
_INV_LN2 = 1.44269504088896338700e00
_LN2_HI = 6.93147180369123816490e-01  # ln 2 in 32 bits: k * _LN2_HI is exact
_LN2_LO = 1.90821492927058770002e-10
_EXP_HI, _EXP_LO = 709.9, -745.5  # the reduction's clamp: beyond, inf and 0


@intrinsic
def _bits_to_float(typingctx, v):
    """The float64 whose IEEE bits are the int64 ``v`` (a bit cast, vectorisable)."""
    sig = types.float64(types.int64)

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.DoubleType())

    return sig, codegen


@intrinsic
def _float_to_bits(typingctx, v):
    """The int64 holding the IEEE bits of the float64 ``v`` (a bit cast, vectorisable)."""
    sig = types.int64(types.float64)

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(64))

    return sig, codegen


@_inline
def _kernel_sin(r, y, z):
    """fdlibm's ``__kernel_sin(r, y)``: ``sin(r + y)`` for ``|r| <= pi/4``, ``|y| << |r|``."""
    v = z * r
    p = _S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6)))
    return r - ((z * (0.5 * y - v * p) - y) - v * _S1)


@_inline
def _kernel_cos(r, y, z):
    """fdlibm's ``__kernel_cos(r, y)``: ``cos(r + y)`` for ``|r| <= pi/4``."""
    q = z * z * (_C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * (_C5 + z * _C6)))))
    hz = 0.5 * z
    w = 1.0 - hz
    return w + (((1.0 - w) - hz) + (q - r * y))


@_inline
def _two_diff(a, b):
    """``(s, e)`` with ``s = fl(a - b)`` and ``a - b = s + e`` exactly (Knuth's TwoSum)."""
    s = a - b
    bb = s - a
    return s, (a - (s - bb)) - (b + bb)


@_inline
def _reduce(x):
    """``(r, y, quadrant)`` with ``x = k pi/2 + r + y`` (``r + y`` to twice the precision),
    ``|r| <= pi/4``, ``quadrant = k mod 4``."""
    v = x * _TWO_OVER_PI + _ROUND
    kf = v - _ROUND
    # k times each 33-bit part is exact (k < 2^20) and so is x - k p1 (Sterbenz); every
    # further difference keeps its rounding error, so r + y is right even where x is next
    # to a multiple of pi/2 and r is tiny (the tail decides 58 pi/2: 1e4 ulp without it)
    # and where it is not (2 ulp at 7e5 with the errors dropped)
    h = x - kf * _PIO2_1
    h, e1 = _two_diff(h, kf * _PIO2_2)
    h, e2 = _two_diff(h, kf * _PIO2_3)
    h, e3 = _two_diff(h, kf * _PIO2_3T)
    lo = (e1 + e2) + e3
    r = h + lo
    # k mod 4 from v's low mantissa bits (v = 1.5 2^52 + k): a float-to-int conversion has
    # no vector instruction before AVX-512 and would leave the loop scalar
    return r, (h - r) + lo, _float_to_bits(v) & 3


@_inline
def sin_fast(x):
    """``sin(x)`` [rad] within 1 ulp for ``|x| <= REDUCE_LIMIT``, branch-free (no libm)."""
    r, y, q = _reduce(x)
    z = r * r
    s, c = _kernel_sin(r, y, z), _kernel_cos(r, y, z)
    v = c if q & 1 else s
    v = -v if q & 2 else v
    return x if x == 0.0 else v  # sin(-0.0) = -0.0


@_inline
def cos_fast(x):
    """``cos(x)`` [rad] within 1 ulp for ``|x| <= REDUCE_LIMIT``, branch-free (no libm)."""
    r, y, q = _reduce(x)
    z = r * r
    s, c = _kernel_sin(r, y, z), _kernel_cos(r, y, z)
    v = s if q & 1 else c
    return -v if (q + 1) & 2 else v


@_inline
def exp_fast(x):
    """``exp(x)`` within 1 ulp for every double (inf, NaN and subnormal results included),
    branch-free (no libm)."""
    xc = min(max(x, _EXP_LO), _EXP_HI)
    v = xc * _INV_LN2 + _ROUND
    kf = v - _ROUND
    r = (xc - kf * _LN2_HI) - kf * _LN2_LO
    p = 1.0 / 6227020800.0
    p = 1.0 / 479001600.0 + r * p
    p = 1.0 / 39916800.0 + r * p
    p = 1.0 / 3628800.0 + r * p
    p = 1.0 / 362880.0 + r * p
    p = 1.0 / 40320.0 + r * p
    p = 1.0 / 5040.0 + r * p
    p = 1.0 / 720.0 + r * p
    p = 1.0 / 120.0 + r * p
    p = 1.0 / 24.0 + r * p
    p = 1.0 / 6.0 + r * p
    p = 0.5 + r * p
    p = 1.0 + (r + r * (r * p))
    # 2^k as 2^k1 2^(k - k1), k1 = k/2 rounded, each a normal number even where 2^k is not;
    # the integers read from mantissa bits (as in _reduce), no float-to-int conversion
    base = _float_to_bits(_ROUND)
    k = _float_to_bits(v) - base
    k1 = _float_to_bits(kf * 0.5 + _ROUND) - base
    s1 = _bits_to_float((k1 + 1023) << 52)
    s2 = _bits_to_float((k - k1 + 1023) << 52)
    v = p * s1 * s2
    return x if x != x else v


@_inline
def sin(x):
    """``sin(x)`` [rad]: :func:`sin_fast`, libm's beyond ``REDUCE_LIMIT`` and at inf, NaN."""
    return sin_fast(x) if abs(x) <= REDUCE_LIMIT else math.sin(x)


@_inline
def cos(x):
    """``cos(x)`` [rad]: :func:`cos_fast`, libm's beyond ``REDUCE_LIMIT`` and at inf, NaN."""
    return cos_fast(x) if abs(x) <= REDUCE_LIMIT else math.cos(x)


@_inline
def exp(x):
    """``exp(x)``: :func:`exp_fast` (every double)."""
    return exp_fast(x)


@_jit
def sin_into(x, out):
    """``out[i] = sin(x[i])``: the vectorised loop over all, then libm where it must."""
    n = x.size
    for i in range(n):
        out[i] = sin_fast(x[i])
    for i in range(n):
        if not abs(x[i]) <= REDUCE_LIMIT:
            out[i] = math.sin(x[i])


@_jit
def cos_into(x, out):
    """``out[i] = cos(x[i])``: the vectorised loop over all, then libm where it must."""
    n = x.size
    for i in range(n):
        out[i] = cos_fast(x[i])
    for i in range(n):
        if not abs(x[i]) <= REDUCE_LIMIT:
            out[i] = math.cos(x[i])


@_jit
def exp_into(x, out):
    """``out[i] = exp(x[i])`` (vectorised)."""
    for i in range(x.size):
        out[i] = exp_fast(x[i])
