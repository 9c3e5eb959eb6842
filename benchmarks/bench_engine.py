"""Batch throughput of the fast engine against an earlier batch path, in one process (issue 14,
"must show" 1), and what this machine's vector units offer.

The earlier engine is the package as it was at ``--baseline-rev`` (default ``85cdee7``, the
commit before issue 14's work), extracted from git into ``~/.cache/dobadrc-bench/<rev>`` as a
package of another name (``dobadrc_<rev>``, its absolute imports renamed), so both engines run
side by side on the same runs: a ``--runs``-run crane Monte Carlo (both schemes, +-10 % on
every crane parameter but g, seed 0), each engine timed through its ``run_batch`` on runs
packed beforehand (the batch path: kernel and verdicts) and end to end through its
``crane_sweep`` (design and packing too), best of ``--repeat``, in ``--rounds`` processes per
engine, alternating.  Not in one process: with both packages loaded, whichever was loaded
first ran ~35 % faster in either order (measured, cause not found), which no alternation
cancels.  Prints runs per second of both, their ratio, and the largest relative ISE
difference between the two (the engines must agree; the current one keeps every sum of the
old one, so 0 is expected).

Run: ``python benchmarks/bench_engine.py [--runs 1000] [--repeat 3] [--baseline-rev REV]``.
The first run of a baseline compiles it (numba; a minute or two for revisions before the
compile-cache fix, and again in every process for those).
"""

from __future__ import annotations

import argparse
import gc
import importlib
import json
import os
import platform
import re
import subprocess
import sys
import tarfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
CACHE = os.path.join(os.path.expanduser("~"), ".cache", "dobadrc-bench")
_IMPORT = re.compile(r"(\bfrom\s+|\bimport\s+)dobadrc\b")


def machine() -> dict:
    """CPU, vector units, threads and what numba can vectorise with."""
    import llvmlite
    import numba

    flags = set()
    model = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name") and model in ("", platform.machine()):
                    model = line.split(":", 1)[1].strip()
                if line.startswith("flags"):
                    flags = set(line.split(":", 1)[1].split())
                    break
    except OSError:
        pass
    units = [u for u in ("sse4_2", "avx", "avx2", "fma", "avx512f", "avx512dq") if u in flags]
    width = 8 if "avx512f" in flags else 4 if "avx2" in flags else 2
    return {
        "cpu": model,
        "vector units": " ".join(units) or "unknown",
        "doubles per vector": width,
        "threads": numba.config.NUMBA_NUM_THREADS,
        "numba": numba.__version__,
        "llvmlite": llvmlite.__version__,
        "vector math (SVML)": bool(getattr(numba.config, "USING_SVML", False)),
        "LLVM target": __import__("llvmlite.binding", fromlist=["x"]).get_host_cpu_name(),
    }


def baseline_package(rev: str) -> str:
    """Import name of the package at ``rev`` (extracted and renamed once, then reused)."""
    sha = subprocess.run(
        ["git", "-C", ROOT, "rev-parse", "--short=7", rev], capture_output=True, text=True
    )
    if sha.returncode != 0:
        raise SystemExit(f"bench_engine: no such revision {rev!r}: {sha.stderr.strip()}")
    name = f"dobadrc_{sha.stdout.strip()}"
    where = os.path.join(CACHE, sha.stdout.strip())
    if not os.path.isdir(os.path.join(where, name)):
        os.makedirs(where, exist_ok=True)
        tar = os.path.join(where, "src.tar")
        subprocess.run(["git", "-C", ROOT, "archive", "-o", tar, rev, "src/dobadrc"], check=True)
        with tarfile.open(tar) as tf:
            tf.extractall(where, filter="data")
        os.remove(tar)
        os.rename(os.path.join(where, "src", "dobadrc"), os.path.join(where, name))
        for folder, _, files in os.walk(os.path.join(where, name)):
            for fn in files:
                if fn.endswith(".py"):
                    path = os.path.join(folder, fn)
                    with open(path) as fh:
                        text = fh.read()
                    with open(path, "w") as fh:
                        fh.write(_IMPORT.sub(lambda m: m.group(1) + name, text))
    if where not in sys.path:
        sys.path.insert(0, where)
    return name


def _first(package: str, attr: str, *modules: str):
    """``attr`` from the first of ``modules`` (under ``package``) that has it: the baseline
    keeps the layout of its commit, today's package has its own."""
    for mod in modules:
        try:
            return getattr(importlib.import_module(f"{package}.{mod}"), attr)
        except (ImportError, AttributeError):
            continue
    raise ImportError(f"{package}: no {attr} in {', '.join(modules)}")


class Engine:
    """One version of the package: its crane Monte Carlo and its sweep."""

    def __init__(self, package: str, runs: int):
        self.name = package
        crane_mod = importlib.import_module(f"{package}.experiments.crane")
        self.sweep = _first(package, "crane_sweep", "experiments.crane",
                            "experiments.crane.reproduce")  # fmt: skip
        names = _first(package, "UNCERTAIN_PARAMS", "plants.crane", "plants.crane.plant",
                       "plants.crane_plant")  # fmt: skip
        monte_carlo_points = _first(package, "monte_carlo_points", "studies", "simulation")
        build = _first(package, "build", "loop", "simulation")
        self.crane = crane_mod.CraneScenario()
        sc = self.crane.to_scenario()
        nominal = dict(zip(sc.plant.param_names, sc.plant_params(), strict=True))
        schemes = ["roeso_adrc", "dob_adrc"]
        self.points = monte_carlo_points(
            schemes, [1.0], runs // 2, seed=0, spread=0.1, names=names, nominal=nominal
        )
        self.sweep(self.crane, self.points[:4], progress=False)  # compile or load the kernel
        point_scenario = _first(package, "point_scenario", "studies", "studies.sweep",
                                "simulation.sweep")  # fmt: skip
        self.run_batch = _first(package, "run_batch", "simulation", "simulation.engines")
        self.batches = [  # packed once: the batch path alone is timed on these
            [build(point_scenario(sc, p)) for p in self.points if p.scheme == s] for s in schemes
        ]

    def run(self):
        """Seconds for the whole sweep (design, packing, kernel, verdicts), and its rows."""
        t = time.perf_counter()
        rows = self.sweep(self.crane, self.points, progress=False)
        return time.perf_counter() - t, rows

    def batch(self):
        """Seconds of the batch path alone: ``run_batch`` (kernel and results) per scheme."""
        t = time.perf_counter()
        for setups in self.batches:
            self.run_batch(setups)
        return time.perf_counter() - t


def _ises(rows):
    return np.array([[r[k] for k in sorted(r) if k.startswith("ISE_")] for r in rows], float)


def _child(package, runs, repeat):
    """This process: one engine, best times of ``repeat`` sweeps and batch paths, as JSON."""
    eng = Engine(package, runs)
    gc.collect()
    gc.freeze()  # the packed runs stay out of the collector's passes
    best = {"sweep": np.inf, "batch": np.inf}
    for _ in range(repeat):
        dt, rows = eng.run()
        best["sweep"] = min(best["sweep"], dt)
        best["batch"] = min(best["batch"], eng.batch())
    print(json.dumps({**best, "n": len(eng.points), "ise": _ises(rows).tolist()}))


def _timed(package, a):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    cmd = [sys.executable, __file__, "--child", package, "--runs", str(a.runs),
           "--repeat", str(a.repeat)]  # fmt: skip
    out = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if out.returncode != 0:
        raise SystemExit(f"bench_engine: {package} failed:\n{out.stderr[-3000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--repeat", type=int, default=3, help="timings per process")
    ap.add_argument("--rounds", type=int, default=2, help="processes per engine, alternating")
    ap.add_argument("--baseline-rev", default="85cdee7")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    sys.path.insert(0, os.path.join(ROOT, "src"))
    if a.child:
        if a.child != "dobadrc":
            baseline_package(a.child.split("_", 1)[1])
        return _child(a.child, a.runs, a.repeat)
    print("machine:")
    for k, v in machine().items():
        print(f"  {k:22s} {v}")
    old_name = baseline_package(a.baseline_rev)
    best = {}
    res = {}
    for i in range(a.rounds):  # alternating processes, each engine first in every other round
        for name in ("dobadrc", old_name) if i % 2 else (old_name, "dobadrc"):
            res[name] = r = _timed(name, a)
            for k in ("sweep", "batch"):
                best[name, k] = min(best.get((name, k), np.inf), r[k])
    n = res["dobadrc"]["n"]
    a_old, a_new = np.array(res[old_name]["ise"]), np.array(res["dobadrc"]["ise"])
    diff = np.max(np.abs(a_new - a_old) / np.abs(a_old))
    print(f"{n}-run crane Monte Carlo, runs/s, best of {a.rounds} processes x {a.repeat}:")
    print(f"  {'':34s} {'batch path':>11s} {'whole sweep':>12s}")
    for label, e in ((f"previous ({a.baseline_rev})", old_name), ("this checkout", "dobadrc")):
        print(f"  {label:34s} {n / best[e, 'batch']:11.1f} {n / best[e, 'sweep']:12.1f}")
    ratio = {k: best[old_name, k] / best["dobadrc", k] for k in ("batch", "sweep")}
    print(f"  {'ratio':34s} {ratio['batch']:10.2f}x {ratio['sweep']:11.2f}x"
          "   (issue 14 asks 3x with wide vector units)")  # fmt: skip
    print(f"  largest relative ISE difference between the two: {diff:.1e}")
    print("  (batch path: run_batch on runs packed beforehand, kernel and verdicts; whole sweep:")
    print("   crane_sweep, with the designs and packing of every run in Python)")


if __name__ == "__main__":
    main()
