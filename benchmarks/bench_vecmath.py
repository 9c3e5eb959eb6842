"""dobadrc's vectorisable ``sin``/``cos``/``exp`` against libm's, side by side: time per
value over 4,096 values in one loop (numba; ``sin``/``cos`` on [-pi, pi], ``exp`` on
[-10, 10]), best of 7 repeats of 200 calls, and the ratio.

Run: ``python benchmarks/bench_vecmath.py``.
"""

from __future__ import annotations

import math
import time

import numba
import numpy as np

from dobadrc import _vecmath as V


def _loop(f):
    @numba.njit(cache=False)
    def run(x, out):
        for i in range(x.size):
            out[i] = f(x[i])

    return run


def _per_value(fn, x):
    out = np.empty_like(x)
    fn(x, out)
    best = math.inf
    for _ in range(7):
        t0 = time.perf_counter()
        for _ in range(200):
            fn(x, out)
        best = min(best, (time.perf_counter() - t0) / 200 / x.size)
    return best


def main():
    rng = np.random.default_rng(0)
    trig = rng.uniform(-math.pi, math.pi, 4096)
    cases = [("sin", V.sin_fast, math.sin, trig), ("cos", V.cos_fast, math.cos, trig),
             ("exp", V.exp_fast, math.exp, rng.uniform(-10.0, 10.0, 4096))]  # fmt: skip
    print(f"{'':4} {'dobadrc [ns]':>13} {'libm [ns]':>10} {'ratio':>6}")
    for name, own, libm, x in cases:
        a, b = _per_value(_loop(own), x), _per_value(_loop(libm), x)
        print(f"{name:4} {1e9 * a:13.2f} {1e9 * b:10.2f} {b / a:6.2f}x")


if __name__ == "__main__":
    main()
