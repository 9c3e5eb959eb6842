"""Mutation testing of the core modules: does the suite catch small deliberate bugs?

Each mutant is one textual change in one source file (the kinds of bug issue 19 lists: a
polynomial coefficient, a Table I value, a verdict threshold, the one-sample delay, a swapped
feedforward, a summary count, the limit solver, a metric, a code-generator constant).  For
every mutant the package is copied into a temporary folder, the change applied, and a fast
subset of the suite run against the copy (``PYTHONPATH`` first, its own numba cache); the
mutant is *killed* when a test fails, *survived* otherwise.

Run (not in CI; about 2-4 minutes per mutant on a 2-core machine, most of it numba
compiling the mutated engine)::

    python benchmarks/mutation.py                 # all mutants
    python benchmarks/mutation.py --only 3,7      # some of them
    python benchmarks/mutation.py --list          # what they are

Prints one line per mutant and the score; exit status 0 (a survivor is a finding, not an
error).
"""

from __future__ import annotations

import argparse
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]

#: (file under src/dobadrc, exact text, replacement, what the bug is)
MUTANTS = [
    ("references.py", "    r: int = 4\n", "    r: int = 3\n",
     "reference: the Bezier blend's smoothness r = 4 -> 3"),
    ("plants/crane.py", "I1: float = 0.5", "I1: float = 0.55", "Table I: I1 +10 %"),
    ("simulation/_result.py", "self.spectral_abscissa < 0.0", "self.spectral_abscissa < 1.0",
     "verdict: the operating-point stability threshold"),
    ("design/sample_step.py", "u_app = min(max(pending, lo), hi)",
     "u_app = min(max(base, lo), hi)", "sampled: the one-sample delay dropped"),
    ("simulation/loop_rhs.py", "v.u[v.ch_in[c]] += v.ff[c] * rn + uc",
     "v.u[v.ch_in[c]] += v.ff[nch - 1 - c] * rn + uc", "feedforward gains swapped"),
    ("cli/_sweep.py", 'ok = [row for row in r if row["stable"]]', "ok = list(r)",
     "sweep summary: every run counted stable"),
    ("design/sample_step.py", "u_app = hi if u > hi else lo", "u_app = lo if u > hi else hi",
     "limits: the saturated side swapped"),
    ("simulation/_metrics.py", '"ITAE": float(trapezoid(t * np.abs(e), t))',
     '"ITAE": float(trapezoid(np.abs(e), t))', "metrics: ITAE without its time weight"),
    ("design/_polynomials.py", "fast = bandwidth_polynomial(n, wn / eps, zeta)",
     "fast = bandwidth_polynomial(n, wn * eps, zeta)", "tuning: eps multiplies wn"),
    ("design/_polynomials.py", "quad = np.array([1.0, 2.0 * zeta * w, w * w])",
     "quad = np.array([1.0, zeta * w, w * w])", "tuning: damping term halved"),
    ("codegen/_c_source.py", "static const {R} D_U = {_num(D0[1], real)};",
     "static const {R} D_U = {_num(-D0[1], real)};", "C export: sign of D_u"),
    ("design/discrete.py", 'm = "zoh" if method == "zoh" else "bilinear"', 'm = "zoh"',
     "discretisation: tustin silently ZOH"),
    ("experiments/crane/_scenario.py", "reference=RestToRest(0.0, y_f[0], self.t0, self.tf, 4)",
     "reference=RestToRest(0.0, y_f[0], self.t0, self.tf, 3)",
     "crane: the y1 reference polynomial's order"),
]  # fmt: skip

#: the test file about each mutant's behaviour (``--own``: run only that one); the crane pins
#: are the own test of the two crane-only behaviours (two channels' feedforward, the crane's
#: reference order)
OWN = {
    "reference: the Bezier blend": "tests/test_references.py",
    "Table I: I1": "tests/plants/test_table_i.py",
    "verdict: the operating-point": "tests/simulation/test_verdicts.py",
    "sampled: the one-sample delay": "tests/simulation/test_sampled_options.py",
    "feedforward gains swapped": "tests/experiments/crane/test_pins.py",
    "sweep summary: every run": "tests/simulation/test_verdicts.py",
    "limits: the saturated side": "tests/codegen/test_export_c.py",
    "metrics: ITAE": "tests/plants/test_table_i.py",
    "tuning: eps multiplies wn": "tests/design/test_polynomials.py",
    "tuning: damping term halved": "tests/design/test_polynomials.py",
    "C export: sign of D_u": "tests/codegen/test_export_c.py",
    "discretisation: tustin silently ZOH": "tests/design/test_discrete.py",
    "crane: the y1 reference polynomial's order": "tests/experiments/crane/test_pins.py",
}

#: the fast subset (each behaviour above has a test about it in these files)
TESTS = [  # the decisive and fast ones first: -x stops at the first failure
    "tests/plants/test_table_i.py",
    "tests/test_references.py",
    "tests/experiments/crane/test_pins.py",
    "tests/simulation/test_verdicts.py",
    "tests/simulation/test_sampled_options.py",
    "tests/codegen/test_export_c.py",
    "tests/cli/test_sweep.py",
    "tests/experiments/crane/test_crane_sampled.py",
    "tests/simulation/test_generic_engine.py",
    "tests/plants/test_crane.py",
    "tests/design",
]


def _run_mutant(k, path, old, new, tests, timeout):
    with tempfile.TemporaryDirectory(prefix=f"mutant{k}-") as tmp:
        src = pathlib.Path(tmp) / "src"
        shutil.copytree(ROOT / "src", src, ignore=shutil.ignore_patterns("__pycache__", "*.nb*"))
        target = src / "dobadrc" / path
        text = target.read_text()
        if text.count(old) != 1:
            return "stale", f"{old!r} occurs {text.count(old)} times in {path}"
        target.write_text(text.replace(old, new))
        env = dict(os.environ, PYTHONPATH=str(src), NUMBA_CACHE_DIR=str(pathlib.Path(tmp) / "nb"))
        cmd = [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *tests]
        try:
            p = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True,
                               timeout=timeout)  # fmt: skip
        except subprocess.TimeoutExpired:
            return "killed", "timeout"
        if p.returncode == 0:
            return "survived", p.stdout.strip().splitlines()[-1]
        failed = [ln for ln in p.stdout.splitlines() if ln.startswith("FAILED")]
        return "killed", (failed[0][7:] if failed else p.stdout.strip().splitlines()[-1])[:120]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", help="comma-separated mutant numbers (1-based)")
    ap.add_argument("--list", action="store_true", help="list the mutants and exit")
    ap.add_argument("--timeout", type=float, default=1800, help="per mutant [s]")
    ap.add_argument("--own", action="store_true",
                    help="run only the test file about each mutant's behaviour (OWN)")  # fmt: skip
    args = ap.parse_args(argv)
    chosen = range(1, len(MUTANTS) + 1)
    if args.only:
        chosen = [int(v) for v in args.only.split(",")]
    if args.list:
        for k in chosen:
            path, _, _, what = MUTANTS[k - 1]
            print(f"{k:2d}  {path:28s} {what}")
        return 0
    killed = total = 0
    for k in chosen:
        path, old, new, what = MUTANTS[k - 1]
        t0 = time.perf_counter()
        tests = [v for key, v in OWN.items() if what.startswith(key)] if args.own else TESTS
        verdict, detail = _run_mutant(k, path, old, new, tests, args.timeout)
        total += verdict != "stale"
        killed += verdict == "killed"
        print(f"{k:2d} {verdict:8s} {time.perf_counter() - t0:6.0f} s  {what}: {detail}",
              flush=True)  # fmt: skip
    print(f"mutation score: {killed}/{total} killed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
