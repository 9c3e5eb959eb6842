"""Scale-out overhead of Dask and the write rate of the result store (issue 13).

Run:  python benchmarks/bench_dask.py [--runs 20000] [--chunk 256] [--store-rows 100000]

Prints, measured side by side in this run on this machine:

1. runs per second of a crane Monte Carlo (the default scenario, every physical parameter
   +-10 %, both paper schemes, ``--runs`` runs in all) in this process (the batch kernel on
   all cores, default chunks) and through ``DaskExecutor("local:2")`` (two single-thread
   worker processes, ``--chunk`` runs per task), with the ratio and the overhead of Dask;
   the cluster's start (worker processes loading the compiled engine) is timed apart, as a
   long sweep pays it once.  The rows of the two must agree exactly.
2. the store: rows committed per second (chunks of ``--chunk`` rows, one transaction each),
   bytes per row, and the rate at which a resume finds the stored runs.

Ratios only: machines differ from session to session.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time


def crane_points(runs: int):
    from dobadrc.experiments.crane import CraneScenario
    from dobadrc.plants.crane import UNCERTAIN_PARAMS
    from dobadrc.studies import monte_carlo_points

    crane = CraneScenario()
    sc = crane.to_scenario()
    nominal = dict(zip(sc.plant.param_names, sc.plant_params(), strict=True))
    names = list(UNCERTAIN_PARAMS)
    pts = monte_carlo_points(
        ["roeso_adrc", "dob_adrc"],
        [1.0],
        runs // 2,
        seed=0,
        spread=0.1,
        names=names,
        nominal=nominal,
    )
    return crane, pts


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=20_000)
    ap.add_argument("--chunk", type=int, default=256)
    ap.add_argument("--store-rows", type=int, default=100_000)
    ap.add_argument("--json", help="also write the figures here")
    a = ap.parse_args(argv)
    from dobadrc.experiments.crane import crane_sweep
    from dobadrc.store import DaskExecutor, open_store

    crane, pts = crane_points(a.runs)
    crane_sweep(crane, pts[:8], progress=False)  # load the compiled engine here
    t = time.perf_counter()
    rows_local = crane_sweep(crane, pts, progress=False)
    t_local = time.perf_counter() - t
    print(f"in-process: {len(pts)} runs in {t_local:.1f} s = {len(pts) / t_local:.1f} runs/s")

    t = time.perf_counter()
    with DaskExecutor("local:2") as dask:
        crane_sweep(crane, pts[:8], progress=False, executor=dask, chunk=4)  # workers warm
        t_start = time.perf_counter() - t
        t = time.perf_counter()
        rows_dask = crane_sweep(crane, pts, progress=False, executor=dask, chunk=a.chunk)
        t_dask = time.perf_counter() - t
    print(f"dask local:2: {len(pts)} runs in {t_dask:.1f} s = {len(pts) / t_dask:.1f} runs/s "
          f"(cluster start and warm-up {t_start:.1f} s, once per sweep)")  # fmt: skip
    same = rows_local == rows_dask
    ratio = t_dask / t_local
    print(f"time ratio dask / in-process: {ratio:.3f} (overhead {100 * (ratio - 1):+.1f} %); "
          f"rows identical: {same}")  # fmt: skip

    # ------------------------------------------------------------------ the store
    from dobadrc.studies import SweepJob, SweepPoint

    n = a.store_rows
    template = rows_local[0]
    fake = [SweepPoint("dob_adrc", 1.0, {"m2": 50.0 + 1e-6 * i}) for i in range(n)]
    job = SweepJob(crane.to_scenario(), "fast", 1e-8, 1e-8, ("m2",))
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "s.sqlite")
        with open_store(path) as st:
            t = time.perf_counter()
            st.begin(job, fake)
            t_keys = time.perf_counter() - t
            t = time.perf_counter()
            for k in range(0, n, a.chunk):
                st.add([(st.key_of(i), fake[i], {**template, "m2": fake[i].params["m2"]})
                        for i in range(k, min(n, k + a.chunk))])  # fmt: skip
            t_write = time.perf_counter() - t
            st.finish()
        size = os.path.getsize(path) + sum(os.path.getsize(path + s) for s in ("-wal",)
                                           if os.path.exists(path + s))  # fmt: skip
        with open_store(path) as st:
            t = time.perf_counter()
            found = st.begin(job, fake)
            t_resume = time.perf_counter() - t
    assert len(found) == n
    print(f"store: {n / t_write:.0f} rows/s committed in chunks of {a.chunk} "
          f"({size / n:.0f} bytes per row on disk); keying {n / t_keys:.0f} points/s; "
          f"resume lookup {n / t_resume:.0f} runs/s")  # fmt: skip
    out = {"runs": len(pts), "chunk": a.chunk, "in_process_runs_per_s": len(pts) / t_local,
           "dask_runs_per_s": len(pts) / t_dask, "dask_time_ratio": ratio,
           "dask_start_s": t_start, "rows_identical": same, "store_rows_per_s": n / t_write,
           "store_bytes_per_row": size / n, "keying_points_per_s": n / t_keys,
           "resume_lookup_runs_per_s": n / t_resume, "cpu_count": os.cpu_count(),
           "python": sys.version.split()[0]}  # fmt: skip
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(out, fh, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
