"""Speed of the closed-loop simulation engines (issue: fast batched engine).

Run:  python benchmarks/bench_engine.py [--quick]

Everything runs in this one process (except the compile-cost probes, which need fresh
interpreters), on the same closed loop: the default scenario of SPEC section 2 with
DOB+ADRC.  It prints wall times, runs per second and ratios against the baselines:

* python-control ``input_output_response`` on an ``nlsys`` wrapping the numpy RHS
  (default tolerance, and rtol 1e-8);
* scipy ``solve_ivp`` RK45 with the numpy RHS (rtol 1e-8), the "plain scipy loop";
* the reference engine (scipy DOP853 on the compiled RHS);
* the fast engine: 1, 100 and 1000 runs, the 402-run beta sweep, 10,000 Monte Carlo runs;
* compilation cost (cold cache, warm cache) and ``dobadrc reproduce`` end to end;
* the fast engine's distance from the arithmetic limit.
Targets (issue): >= 1000x vs solve_ivp RK45; 402 runs < 3 s; 10,000 MC < 60 s; reproduce < 20 s.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np


def timed(fn, repeat=1):
    best = float("inf")
    out = None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def rhs_flops(setup) -> int:
    """Floating-point operations of one RHS call plus the integrator's share per call.

    Counted from the kernel source: FMA = 2 flops, a transcendental (sin, cos, exp) = 20.
    """
    from dobadrc.simulation import kernel as K

    n1, n2 = setup.systems[0].nstates, setup.systems[1].nstates
    refs = 2 * (setup.psi[0].size + setup.psi[1].size + setup.psi[2].size) + 16
    outputs = 2 * 6
    ctrl_out = 2 * (n1 + n2) + 2
    ctrl_state = 2 * (n1 * n1 + n2 * n2) + 4 * (n1 + n2)
    motor = 20
    plant = 4 * 20 + 75  # sin/cos of th1, th2 and the 3x3 cofactor solve
    dist = 4 * 20 + 8
    ise = 4
    rhs = refs + outputs + ctrl_out + ctrl_state + motor + plant + dist + ise
    ns = K.NS
    per_step = sum(2 * st * ns for st in range(1, 6)) + 2 * 6 * ns + 2 * 7 * ns + 5 * ns
    return rhs + per_step // 6


def measure_flop_rate():
    """Scalar double-precision rate of compiled code (8 independent FMA chains), and BLAS."""
    import numba

    @numba.njit(cache=False)
    def fma_loop(n):
        a = np.ones(8)
        x, y = 1.0000001, 0.9999999
        for _ in range(n):
            for k in range(8):
                a[k] = a[k] * x + y * 1e-9
        return a.sum()

    fma_loop(10)
    n = 20_000_000
    dt, _ = timed(lambda: fma_loop(n), 3)
    scalar = 8 * 2 * n / dt
    A = np.random.default_rng(0).random((1000, 1000))
    dt, _ = timed(lambda: A @ A, 3)
    return scalar, 2e9 / dt


def numpy_rhs_run(setup, method="RK45", rtol=1e-8):
    from scipy.integrate import solve_ivp

    from dobadrc.simulation.numpy_rhs import make_numpy_rhs

    f = make_numpy_rhs(setup)
    s = setup.s0.copy()
    calls = 0
    for a, b in zip(setup.breaks[:-1], setup.breaks[1:], strict=True):
        sol = solve_ivp(f, (a, b), s, method=method, rtol=rtol, atol=rtol)
        s = sol.y[:, -1]
        calls += sol.nfev
    return s, calls


def control_run(setup, rtol=None):
    import control

    from dobadrc.simulation.numpy_rhs import make_numpy_rhs

    f = make_numpy_rhs(setup)
    sys_ = control.nlsys(
        lambda t, x, u, params: f(t, x), None, inputs=0, states=len(setup.s0), outputs=len(setup.s0)
    )
    T = setup.t_out
    kw = {} if rtol is None else {"solve_ivp_kwargs": {"rtol": rtol, "atol": rtol}}
    resp = control.input_output_response(sys_, T, 0, X0=setup.s0, **kw)
    return resp.states[:, -1]


def cold_and_cached_compile():
    code = (
        "import time; t=time.perf_counter(); from dobadrc.simulation import simulate; "
        "simulate(record=False); print(time.perf_counter()-t)"
    )
    with tempfile.TemporaryDirectory() as d:
        env = dict(os.environ, NUMBA_CACHE_DIR=d)
        cold = float(
            subprocess.run(
                [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
            ).stdout
        )
        warm = float(
            subprocess.run(
                [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
            ).stdout
        )
    return cold, warm


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="skip the slow baselines and 10k MC")
    args = ap.parse_args()

    import numba

    from dobadrc.simulation import Scenario, build_run, grid_points, run_sweep, simulate
    from dobadrc.simulation import kernel as K
    from dobadrc.simulation.sweep import monte_carlo_points

    print(f"threads: {numba.get_num_threads()}  (cores: {os.cpu_count()})")
    sc = Scenario()
    scheme = "dob_adrc"
    setup = build_run(sc, scheme)
    simulate(sc, scheme, record=False)  # compile / load cache

    t_fast, fast = timed(lambda: simulate(sc, scheme, record=False), 5)
    print(
        f"\nfast engine, 1 run: {t_fast * 1e3:.2f} ms, {fast.n_rhs} RHS calls, "
        f"{t_fast / fast.n_rhs * 1e9:.0f} ns per call (integrator included)"
    )
    rows = {}
    t_ref, ref = timed(lambda: simulate(sc, scheme, "reference", record=False), 1)
    rows["reference engine (scipy DOP853, compiled RHS)"] = (t_ref, ref.ISE_y1)
    if not args.quick:
        t_np, (s_np, calls) = timed(lambda: numpy_rhs_run(setup), 1)
        rows[f"scipy solve_ivp RK45, numpy RHS, rtol 1e-8 ({calls} calls)"] = (t_np, s_np[K.S_ISE1])
        t_c, s_c = timed(lambda: control_run(setup), 1)
        rows["python-control input_output_response, default tol"] = (t_c, s_c[K.S_ISE1])
        t_c8, s_c8 = timed(lambda: control_run(setup, 1e-8), 1)
        rows["python-control input_output_response, rtol 1e-8"] = (t_c8, s_c8[K.S_ISE1])
    print(
        f"\n{'one default run (' + scheme + ')':<62s}{'time [s]':>10s}{'fast is x faster':>18s}"
        f"{'ISE_y1 rel. diff':>18s}"
    )
    for name, (t, ise) in rows.items():
        print(f"{name:<62s}{t:10.3f}{t / t_fast:18.0f}{abs(ise - fast.ISE_y1) / fast.ISE_y1:18.1e}")
    print(f"{'fast engine (compiled DP5(4), rtol 1e-8)':<62s}{t_fast:10.4f}{1:18.0f}{0:18.1e}")

    print("\nfast engine batches (beta scales spread over [0.5, 1.5], both schemes):")
    for n in (1, 100, 1000):
        pts = grid_points(["roeso_adrc", "dob_adrc"], np.linspace(0.5, 1.5, max(1, n // 2)))[:n]
        dt, res = timed(lambda pts=pts: run_sweep(sc, pts, progress=False), 1)
        print(
            f"  {n:5d} runs: {dt:7.3f} s  {n / dt:8.1f} runs/s  "
            f"({sum(r['stable'] for r in res)} stable)"
        )
    pts = grid_points(["roeso_adrc", "dob_adrc"], np.linspace(0.5, 1.5, 201))
    dt, res = timed(lambda: run_sweep(sc, pts, progress=False), 1)
    print(f"  402-run sweep (2 schemes x 201 scales): {dt:.2f} s (target < 3 s)")
    if not args.quick:
        pts = monte_carlo_points(["dob_adrc"], [1.0], 10_000, seed=0, spread=0.1)
        dt, res = timed(lambda: run_sweep(sc, pts, progress=False), 1)
        print(
            f"  10,000 Monte Carlo runs (all parameters +-10 %): {dt:.1f} s (target < 60 s), "
            f"{sum(r['stable'] for r in res)} stable"
        )

    cold, warm = cold_and_cached_compile()
    print(
        f"\ncompilation: cold cache {cold:.1f} s, cached {warm:.2f} s "
        "(import + first run, fresh interpreter)"
    )
    with tempfile.TemporaryDirectory() as d:
        t = time.perf_counter()
        subprocess.run(
            [sys.executable, "-m", "dobadrc", "reproduce", "--out", d],
            check=True,
            capture_output=True,
        )
        print(
            f"dobadrc reproduce end to end (imports, cached compile, plots): "
            f"{time.perf_counter() - t:.1f} s (target < 20 s)"
        )

    flops = rhs_flops(setup)
    scalar, blas = measure_flop_rate()
    achieved = flops * fast.n_rhs / t_fast
    print(
        f"\narithmetic: ~{flops} flops per RHS call (integrator share included), "
        f"{achieved / 1e9:.2f} GFLOP/s achieved on one core"
    )
    print(
        f"  measured limits: compiled scalar FMA {scalar / 1e9:.2f} GFLOP/s, "
        f"BLAS dgemm {blas / 1e9:.1f} GFLOP/s (all cores, vectorised)"
    )
    print(
        f"  fast engine at {achieved / scalar:.0%} of the scalar limit: one run cannot go "
        f"below {flops * fast.n_rhs / scalar * 1e3:.2f} ms at this step count"
    )


if __name__ == "__main__":
    main()
