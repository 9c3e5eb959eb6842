"""Speed of the generic engine (issue: bring your own plant).

Run:  python benchmarks/bench_generic.py [--baseline-rev abb18ef] [--quick]

Prints, on this machine and in this run:

1. the default crane run (fast engine) and the 402-run beta sweep, each against the
   pre-redesign engine measured side by side (the ``--baseline-rev`` commit checked out into
   a temporary git worktree and timed in subprocesses alternating with the new engine's);
2. a pendulum and a two-mass run: fast vs reference (scipy DOP853 on the same RHS) vs
   python-control ``input_output_response`` of the same loop (``Plant.to_nlsys`` plus the
   exported controller), as ratios;
3. the compile time of a new user plant (a plant file never seen before), first process
   and second (cached) process.

Ratios only: machines differ from session to session.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def best(fn, repeat=5):
    t_best = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        t_best = min(t_best, time.perf_counter() - t)
    return t_best


OLD = """
import time, timeit, numpy as np
from dobadrc.simulation import Scenario, simulate, grid_points, run_sweep
sc = Scenario()
simulate(sc, "dob_adrc", record=False)
run_sweep(sc, grid_points(["dob_adrc"], [1.0]), progress=False)
b = min(timeit.repeat(lambda: simulate(sc, "dob_adrc", record=False), number=1, repeat={r}))
pts = grid_points(["roeso_adrc", "dob_adrc"], np.linspace(0.5, 1.5, 201))
t = time.perf_counter(); run_sweep(sc, pts, progress=False); s = time.perf_counter() - t
print(b, s)
"""

NEW = """
import time, timeit, numpy as np
from dobadrc.experiments.crane import CraneScenario, simulate_crane
from dobadrc.experiments.crane import crane_sweep
from dobadrc.studies import grid_points
sc = CraneScenario(disturbance="voltage")
simulate_crane(sc, "dob_adrc", record=False)
crane_sweep(sc, grid_points(["dob_adrc"], [1.0]), progress=False)
b = min(timeit.repeat(lambda: simulate_crane(sc, "dob_adrc", record=False), number=1, repeat={r}))
pts = grid_points(["roeso_adrc", "dob_adrc"], np.linspace(0.5, 1.5, 201))
t = time.perf_counter(); crane_sweep(sc, pts, progress=False); s = time.perf_counter() - t
print(b, s)
"""


def _timed_process(code, pythonpath=None):
    env = dict(os.environ)
    if pythonpath:
        env["PYTHONPATH"] = pythonpath
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    if out.returncode != 0:
        raise RuntimeError(out.stderr[-2000:])
    return [float(v) for v in out.stdout.split()]


def crane_vs_baseline(rev, repeat):
    wt = tempfile.mkdtemp(prefix="dobadrc-baseline-")
    os.rmdir(wt)
    subprocess.run(
        ["git", "-C", ROOT, "worktree", "add", "--detach", wt, rev], check=True, capture_output=True
    )
    try:
        runs = []
        for order in ("old", "new", "old", "new"):
            if order == "old":
                runs.append(("old", _timed_process(OLD.format(r=repeat), os.path.join(wt, "src"))))
            else:
                runs.append(("new", _timed_process(NEW.format(r=repeat))))
    finally:
        subprocess.run(
            ["git", "-C", ROOT, "worktree", "remove", "--force", wt], capture_output=True
        )
    old = np.min([v for k, v in runs if k == "old"], axis=0)
    new = np.min([v for k, v in runs if k == "new"], axis=0)
    print(
        f"crane default run (voltage injection, DOB+ADRC): pre-redesign {old[0] * 1e3:.2f} ms, "
        f"generic {new[0] * 1e3:.2f} ms, ratio generic/old = {new[0] / old[0]:.3f}"
    )
    print(
        f"402-run beta sweep: pre-redesign {old[1]:.2f} s, generic {new[1]:.2f} s, "
        f"ratio generic/old = {new[1] / old[1]:.3f}"
    )


def other_plants(quick):
    import control

    from dobadrc import Channel, RestToRest, Scenario, SineDisturbance, pendulum, simulate, two_mass

    cases = {
        "pendulum": (pendulum(), 2, 4.0, (6.0, 1.0, 0.2)),
        "two_mass": (two_mass(), 4, 5.0 / (0.01 * 0.02), (15.0, 1.0, 0.1)),
    }
    for name, (pl, n, beta, tun) in cases.items():
        ref = RestToRest(0.0, 0.5, 0.5, 2.5, r=n + 1)
        ch = Channel(0, 0, n, scheme="dob_adrc", beta=beta, tuning=tun, reference=ref)
        sc = Scenario(pl, [ch], [SineDisturbance(1, 0.05, 3.0)], 4.0)
        simulate(sc, record=False)
        tf = best(lambda sc=sc: simulate(sc, record=False))
        tr = best(lambda sc=sc: simulate(sc, "reference", record=False), 1)
        if quick and name == "two_mass":
            print(f"{name}: fast {tf * 1e3:.2f} ms, reference {tr:.2f} s ({tr / tf:.0f}x slower)")
            continue
        # python-control: the same loop as an interconnection (exact time-varying sources)
        K = ch.design().system().to_control()
        K = control.ss(
            K.A, K.B, K.C[:1], K.D[:1], inputs=["e", "u_applied"], outputs=["u"], name="K"
        )
        P = pl.to_nlsys(name="P")
        y = pl.outputs[0]
        gain = ch.feedforward_gain()

        def sources(t, x, u, params, ref=ref, n=n, gain=gain):
            r = ref(np.array(t), n)
            return [float(r[0]), gain * float(r[n]), 0.05 * np.sin(3.0 * t)]

        S = control.nlsys(None, sources, inputs=0, outputs=["r", "w0", "w1"], name="S")
        sysc = control.interconnect(
            [S, K, P],
            connections=[
                ["K.e", f"P.{y}", "-S.r"],
                ["K.u_applied", "K.u"],
                [f"P.{pl.inputs[0]}", "K.u", "S.w0"],
                [f"P.{pl.inputs[1]}", "S.w1"],
            ],
            inplist=[],
            outlist=[f"P.{y}"],
        )
        T = np.arange(0, 4.0, 1e-2)
        t0 = time.perf_counter()
        control.input_output_response(sysc, T, 0, solve_ivp_kwargs=dict(rtol=1e-8, atol=1e-8))
        tp = time.perf_counter() - t0
        print(
            f"{name}: fast {tf * 1e3:.2f} ms, reference {tr:.2f} s ({tr / tf:.0f}x slower), "
            f"python-control {tp:.2f} s ({tp / tf:.0f}x slower)"
        )


PLANT = """
import numpy as np
def rhs(t, x, u, p):
    return np.array([x[1], (u[0] - p[1] * x[1] - {k} * np.sin(x[0])) / p[0]])
def out(t, x, u, p):
    return np.array([x[0]])
"""

LOAD = """
import time, sys
t = time.perf_counter()
sys.path.insert(0, {d!r})
from dobadrc import Plant, Channel, ConstantReference, Scenario, simulate
import userplant as m
pl = Plant.from_functions(m.rhs, m.out, states=2, inputs=1, outputs=1,
                          params={{"J": 0.2, "b": 0.1}})
ch = Channel(0, 0, 2, scheme="dob_adrc", beta=5.0, tuning=(4.0, 1.0, 0.3),
             reference=ConstantReference(0.5))
simulate(Scenario(pl, [ch], (), 2.0), record=False)
print(time.perf_counter() - t)
"""


def compile_cost():
    d = tempfile.mkdtemp(prefix="dobadrc-userplant-")
    with open(os.path.join(d, "userplant.py"), "w") as fh:
        fh.write(PLANT.format(k=np.random.default_rng().uniform(1, 2)))
    cold = _timed_process(LOAD.format(d=d))[0]
    warm = _timed_process(LOAD.format(d=d))[0]
    print(
        f"new user plant, import to first result: first process (compiles the plant; the "
        f"engine is cached) {cold:.2f} s, second process (all cached) {warm:.2f} s"
    )


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline-rev", default="abb18ef", help="pre-redesign commit")
    ap.add_argument("--quick", action="store_true")
    a = ap.parse_args()
    print(f"machine: {os.cpu_count()} cores, python {sys.version.split()[0]}")
    crane_vs_baseline(a.baseline_rev, 3 if a.quick else 10)
    other_plants(a.quick)
    compile_cost()


if __name__ == "__main__":
    main()
