"""The crane's 402-run beta sweep through ``dobadrc sweep`` against a plain scipy loop, and
the tolerances sweeps should use (issue 14: the sweep ratio of "must show" and item 3).

1. ``dobadrc sweep --beta-scales 0.5:1.5:201`` (both schemes: 402 runs, default force
   injection, rtol = atol = 1e-8) as a user runs it: a subprocess, start to finish, after one
   untimed call that leaves numba's cache warm; and the same runs in-process
   (``crane_sweep``: the kernel, no start-up).  Time per run.
2. scipy ``solve_ivp`` RK45 on the closed loop written in numpy (``work_precision.py``'s
   ``numpy_loop``: what a user writes by hand) at rtol = atol = 1e-8, on ``--scipy-points``
   runs of the same sweep (both schemes at both ends of the beta range, then inner points),
   side by side in this process: time per run, and its ISEs against the sweep's rows.
3. ``--tolerances``: the largest relative ISE error over the beta sweep (202 runs) and a
   60-run Monte Carlo (+-10 % on every crane parameter) at several tolerances, against
   rtol = atol = 1e-11, and the time of each sweep (best of two).

Run: ``python benchmarks/bench_sweep.py [--scipy-points K] [--tolerances]``.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import replace

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from work_precision import numpy_loop, solve_split  # noqa: E402

SCHEMES = ("roeso_adrc", "dob_adrc")
BETAS = "0.5:1.5:201"


def _command_time(out):
    cmd = [sys.executable, "-m", "dobadrc", "sweep", "--beta-scales", BETAS, "--out", out]
    subprocess.run(cmd, check=True, capture_output=True)  # warm numba's cache
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True)
    return time.perf_counter() - t0


def _scipy_run(scheme, beta_scale):
    from dobadrc.experiments.crane import CraneScenario

    sc = CraneScenario().to_scenario(scheme).with_channels(beta_scale=beta_scale)
    rhs, s0, breaks = numpy_loop(sc)
    t0 = time.perf_counter()
    s = solve_split(rhs, s0, sc.t_final, breaks, "RK45", 1e-8)
    return time.perf_counter() - t0, s[-2:]


def _points(k):
    betas = np.linspace(0.5, 1.5, 201)
    order = [0, 200] + list(np.linspace(0, 200, max(k // 2, 2), dtype=int)[1:-1])
    return [(s, float(betas[i]), i) for i in order for s in SCHEMES][:k]


def sweep_ratio(k):
    from dobadrc.experiments.crane import CraneScenario, crane_sweep
    from dobadrc.studies import grid_points

    pts = grid_points(SCHEMES, np.linspace(0.5, 1.5, 201))
    crane_sweep(CraneScenario(), pts[:4], progress=False)  # compile / load
    t0 = time.perf_counter()
    rows = crane_sweep(CraneScenario(), pts, progress=False)
    kernel = (time.perf_counter() - t0) / len(rows)
    with tempfile.TemporaryDirectory() as tmp:
        command = _command_time(os.path.join(tmp, "s")) / len(rows)
    times, diffs = [], []
    for scheme, beta, _ in _points(k):
        dt, ise = _scipy_run(scheme, beta)
        row = next(r for r in rows if r["scheme"] == scheme and r["beta_scale"] == beta)
        times.append(dt)
        diffs += [abs(ise[0] / row["ISE_y1"] - 1), abs(ise[1] / row["ISE_y2"] - 1)]
        print(f"  scipy RK45 (numpy RHS, rtol 1e-8), {scheme} beta x {beta:.3f}: {dt:.2f} s",
              flush=True)  # fmt: skip
    scipy = float(np.mean(times))
    print(f"{len(rows)}-run beta sweep (rtol 1e-8), per run:")
    print(f"  dobadrc sweep, the command   {1e3 * command:7.2f} ms  -> {scipy / command:6.0f}x")
    print(f"  its kernel (crane_sweep)     {1e3 * kernel:7.2f} ms  -> {scipy / kernel:6.0f}x")
    print(f"  scipy RK45, numpy RHS        {scipy:7.2f} s   (mean of {len(times)} runs)")
    print(f"  ISEs of scipy against the sweep's rows: largest relative difference {max(diffs):.1e}")


def _with_tol(sc, rtol, atol):
    return sc.replace(solver=replace(sc.solver, rtol=rtol, atol=atol))


def tolerances():
    from dobadrc.experiments.crane import CraneScenario, crane_sweep
    from dobadrc.plants.crane import UNCERTAIN_PARAMS
    from dobadrc.studies import grid_points, monte_carlo_points

    base = CraneScenario()
    gen = base.to_scenario()
    nominal = dict(zip(gen.plant.param_names, gen.plant_params(), strict=True))
    cases = {
        "beta sweep (202 runs)": grid_points(SCHEMES, np.linspace(0.5, 1.5, 101)),
        "Monte Carlo (60 runs)": monte_carlo_points(
            SCHEMES, [1.0], 30, seed=0, spread=0.1, names=list(UNCERTAIN_PARAMS), nominal=nominal
        ),
    }
    tols = [(1e-5, 1e-5), (1e-6, 1e-6), (1e-6, 1e-10), (1e-7, 1e-7), (1e-7, 1e-10),
            (3e-8, 3e-8), (1e-8, 1e-8)]  # fmt: skip
    print("largest (median) relative ISE error against rtol = atol = 1e-11, time per sweep:")
    for name, pts in cases.items():
        ref = crane_sweep(_with_tol(base, 1e-11, 1e-11), pts, progress=False)
        for rtol, atol in tols:
            sc = _with_tol(base, rtol, atol)
            best = np.inf
            for _ in range(2):
                t0 = time.perf_counter()
                rows = crane_sweep(sc, pts, progress=False)
                best = min(best, time.perf_counter() - t0)
            err = [abs(r[k] / q[k] - 1) for r, q in zip(rows, ref, strict=True)
                   if q["status"] == "completed" for k in ("ISE_y1", "ISE_y2")]  # fmt: skip
            print(f"  {name}, rtol {rtol:g} atol {atol:g}: {max(err):.1e} ({np.median(err):.1e}), "
                  f"{best:.2f} s")  # fmt: skip


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scipy-points", type=int, default=4, help="scipy runs (default: 4)")
    ap.add_argument("--tolerances", action="store_true", help="also item 3's table")
    args = ap.parse_args()
    import numba

    print(f"numba threads: {numba.get_num_threads()}; cpu: {os.cpu_count()}")
    sweep_ratio(args.scipy_points)
    if args.tolerances:
        tolerances()


if __name__ == "__main__":
    main()
