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
3. ``--tolerances``: per method (Dormand-Prince 5(4), DOP853) and tolerance, the largest
   relative ISE error over the 402-run beta sweep and a 1,000-run Monte Carlo (+-10 % on
   every crane parameter), against DOP853 at rtol = atol = 1e-12, and the time of each sweep
   (best of two); ``--quick``: 102 and 200 runs.

Run: ``python benchmarks/bench_sweep.py [--scipy-points K] [--tolerances [--quick]]``.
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


def _with_tol(sc, rtol, atol, method="dopri5"):
    return sc.replace(solver=replace(sc.solver, rtol=rtol, atol=atol, method=method))


#: (method, rtol = atol) of the tolerance table
TOLERANCES = [("dopri5", 1e-6), ("dopri5", 1e-7), ("dopri5", 3e-8), ("dopri5", 1e-8),
              ("dop853", 1e-4), ("dop853", 3e-5), ("dop853", 1e-5), ("dop853", 3e-6),
              ("dop853", 1e-6), ("dop853", 1e-7)]  # fmt: skip


def tolerances(quick=False, only=None):
    """Item 3's table: per method and tolerance, the largest and median relative ISE error of
    the 402-run beta sweep and of a 1,000-run +-10 % Monte Carlo, against DOP853 at
    rtol = atol = 1e-12 (checked against Dormand-Prince at 1e-11), and the time of each sweep
    (best of two, all cores).  Errors are over the runs that complete in both; runs that end
    otherwise than the reference (status, tracked verdict) are counted.  Runs whose two tight
    references disagree by more than 1e-8 (the Monte Carlo's draws at the edge of losing the
    loop, where the ISE hangs on rounding) are counted and left out."""
    from dobadrc.experiments.crane import CraneScenario, crane_sweep
    from dobadrc.plants.crane import UNCERTAIN_PARAMS
    from dobadrc.studies import grid_points, monte_carlo_points

    base = CraneScenario()
    gen = base.to_scenario()
    nominal = dict(zip(gen.plant.param_names, gen.plant_params(), strict=True))
    nb, nmc = (51, 100) if quick else (201, 500)
    cases = {
        f"beta sweep ({2 * nb} runs)": grid_points(SCHEMES, np.linspace(0.5, 1.5, nb)),
        f"Monte Carlo ({2 * nmc} runs)": monte_carlo_points(
            SCHEMES, [1.0], nmc, seed=0, spread=0.1, names=list(UNCERTAIN_PARAMS), nominal=nominal
        ),
    }

    def errors(rows, ref, skip=()):
        """Relative ISE errors over the runs that completed in both (but ``skip``), and how
        many runs end otherwise than the reference (status or tracked verdict)."""
        err, flips = [], 0
        for i, (r, q) in enumerate(zip(rows, ref, strict=True)):
            if i in skip:
                continue
            flips += (r["status"], r["tracked"]) != (q["status"], q["tracked"])
            if r["status"] == q["status"] == "completed":
                err += [abs(r[k] / q[k] - 1) for k in ("ISE_y1", "ISE_y2")]
        return np.array(err), flips

    KEYS = ("ISE_y1", "ISE_y2")

    def ill_conditioned(check, ref):
        """The runs whose two tight references (different methods) differ by more than 1e-8
        in an ISE or in their verdict: their answer is not fixed to 1e-6 by any tolerance."""
        return {i for i, (r, q) in enumerate(zip(check, ref, strict=True))
                if (r["status"], r["tracked"]) != (q["status"], q["tracked"])
                or (q["status"] == "completed"
                    and max(abs(r[k] / q[k] - 1) for k in KEYS) > 1e-8)}  # fmt: skip

    print("largest (median) relative ISE error against DOP853 at rtol = atol = 1e-12 over the "
          "runs both complete, verdicts that differ, time per sweep (best of two):")  # fmt: skip
    for name, pts in cases.items():
        if only and not name.startswith(only):
            continue
        ref = crane_sweep(_with_tol(base, 1e-12, 1e-12, "dop853"), pts, progress=False)
        check = crane_sweep(_with_tol(base, 1e-11, 1e-11), pts, progress=False)
        done = sum(q["status"] == "completed" for q in ref)
        ill = ill_conditioned(check, ref)
        err, flips = errors(check, ref)
        print(f"  {name}: {done} runs complete at the reference; Dormand-Prince at 1e-11 "
              f"against it: {err.max():.1e}, {flips} verdicts differ; {len(ill)} "
              f"ill-conditioned runs (the two differ by > 1e-8) left out below")  # fmt: skip
        for method, tol in TOLERANCES:
            sc = _with_tol(base, tol, tol, method)
            best = np.inf
            for _ in range(2):
                t0 = time.perf_counter()
                rows = crane_sweep(sc, pts, progress=False)
                best = min(best, time.perf_counter() - t0)
            err, flips = errors(rows, ref, ill)
            mark = "  <= 1e-6" if err.max() <= 1e-6 else ""
            print(f"  {name}, {method} rtol = atol = {tol:g}: {err.max():.1e} "
                  f"({np.median(err):.1e}), {flips} verdicts differ, {best:.2f} s{mark}",
                  flush=True)  # fmt: skip


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scipy-points", type=int, default=4, help="scipy runs (default: 4)")
    ap.add_argument("--tolerances", action="store_true", help="also the tolerance table")
    ap.add_argument("--quick", action="store_true", help="a smaller tolerance table")
    args = ap.parse_args()
    import numba

    print(f"numba threads: {numba.get_num_threads()}; cpu: {os.cpu_count()}")
    sweep_ratio(args.scipy_points)
    if args.tolerances:
        tolerances(args.quick)


if __name__ == "__main__":
    main()
