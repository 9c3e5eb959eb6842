"""Work-precision of every engine a user would pick for the crane's default DOB+ADRC run
(issue 14, item 2): ISE error against a reference at rtol 1e-12, against time per run.

Engines, each over rtol = atol in 1e-4 .. 1e-10:

* ``fast dop853``, ``fast dopri5``   dobadrc's engine with each of its methods, one run
  (``simulate(..., record=False)``);
* ``fast ... x1000``    the same run in a batch of 1,000 on all cores (time per run);
* ``scipy-RK45/DOP853/LSODA (numpy)``  ``solve_ivp`` on the closed loop written in numpy
  (plant ``Plant.f``, each controller's state space, references, SPEC's disturbances, ISE
  as a state): what a user writes by hand;
* ``scipy-DOP853 (compiled)``  ``solve_ivp`` on dobadrc's compiled right-hand side (the
  reference engine);
* ``python-control``  ``input_output_response`` of the same loop as one ``nlsys``
  (python-control's ``solve_ivp`` path, RK45), ISE as a state.

Every scipy-based run is split at the disturbance step (t = 5 s), as the fast engine is, so
that no engine is penalised for a discontinuity the others are told about.  The reference
ISE is the fast engine at rtol 1e-12 and is checked against scipy DOP853 (compiled) at 1e-12.

Prints a table (time per run, relative ISE error) and, per accuracy level, the speed-up of
the fast engine (batch) against the fastest alternative reaching that accuracy; writes
``work_precision.csv`` and ``work_precision.png`` into ``--out`` (default: the current
folder).  Run: ``python benchmarks/work_precision.py [--quick] [--out DIR]``.
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import time
from dataclasses import replace

import numpy as np

RTOLS = (1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10)
#: slow engines are not run below this rtol (minutes per run)
SLOW_FLOOR = {"python-control": 1e-8, "scipy-LSODA (numpy)": 1e-9}


def crane_scenario():
    from dobadrc.experiments.crane import CraneScenario

    return CraneScenario().to_scenario("dob_adrc")


def _reference_fn(ref, n):
    """``t -> (r, r^(n))`` of a RestToRest reference, its polynomial prepared once (as a
    careful hand-written right-hand side would)."""
    from dobadrc.references import bezier_psi_coefficients

    c = bezier_psi_coefficients(ref.r)
    dn = np.polyder(c, n) if n < c.size else np.zeros(1)
    a, b, lo, hi = ref.initial, ref.final - ref.initial, ref.t0, ref.tf
    T = hi - lo

    def r(t):
        if t <= lo:
            return a, 0.0
        if t >= hi:
            return a + b, 0.0
        tau = (t - lo) / T
        return a + b * np.polyval(c, tau), b * np.polyval(dn, tau) / T**n

    return r


def numpy_loop(sc):
    """``(rhs, s0, breaks)``: the closed loop of ``sc`` as a numpy right-hand side."""
    pl = sc.plant
    p = sc.plant_params()
    chans = []
    for ch in sc.channels:
        sysc = ch.design().system()
        A, B, C, D = (np.asarray(m, float) for m in (sysc.A, sysc.B, sysc.C, sysc.D))
        chans.append((ch, A, B, C[0], D[0], ch.feedforward_gain(), A.shape[0],
                      _reference_fn(ch.reference, ch.order)))  # fmt: skip
    nx = len(pl.states)
    s0 = np.concatenate([sc.initial_state()[:nx], np.zeros(sum(c[6] for c in chans)),
                         np.zeros(len(chans))])  # fmt: skip
    dists = sc.disturbances

    def dist(d, t):
        name = type(d).__name__
        if name == "SpecWaveform":
            w = math.exp(-(math.sin(0.2 * t) ** 2)) * math.sin(4 * t) * math.cos(t)
            return d.amplitude * w + (d.step if t >= d.step_time else 0.0)
        if name == "StepDisturbance":
            return d.amplitude if t >= d.time else 0.0
        if name == "SineDisturbance":
            return d.amplitude * math.sin(d.omega * t + d.phase) if t >= d.start else 0.0
        raise ValueError(name)

    def rhs(t, s):
        x = s[:nx]
        y = pl.h(t, x, np.zeros(pl.nu), p)
        u = np.zeros(pl.nu)
        ds = np.empty_like(s)
        o = nx
        for c, (ch, A, B, Cu, Du, ff, m, ref) in enumerate(chans):
            r, rn = ref(t)
            e = y[ch.output] - r
            xc = s[o : o + m]
            uc = (Cu @ xc + Du[0] * e) / (1.0 - Du[1])  # u_applied = u (no limits)
            ds[o : o + m] = A @ xc + B[:, 0] * e + B[:, 1] * uc
            u[ch.input] += ff * rn + uc
            ds[-len(chans) + c] = e * e
            o += m
        for d in dists:
            u[d.input] += dist(d, t)
        ds[:nx] = pl.f(t, x, u, p)
        return ds

    breaks = sorted({d.step_time if hasattr(d, "step_time") else getattr(d, "time", 0.0)
                     for d in dists} - {0.0})  # fmt: skip
    return rhs, s0, [b for b in breaks if 0 < b < sc.t_final]


def solve_split(rhs, s0, t_final, breaks, method, rtol):
    """``solve_ivp`` over [0, t_final] restarted at ``breaks``; returns the final state."""
    from scipy.integrate import solve_ivp

    from dobadrc.simulation._reference_engine import left_limit

    s, a = s0, 0.0
    for b in [*breaks, t_final]:
        # the left limit at the stretch's end (a disturbance step switching on at b)
        r = solve_ivp(left_limit(rhs, b), (a, b), s, method=method, rtol=rtol, atol=rtol)
        if not r.success:
            raise RuntimeError(r.message)
        s, a = r.y[:, -1], b
    return s


def python_control_run(sc, rhs, s0, rtol):
    import control

    sys = control.nlsys(lambda t, x, u, params: rhs(t, x), lambda t, x, u, params: x[-2:],
                        inputs=0, outputs=2, states=s0.size, name="loop")  # fmt: skip
    res = control.input_output_response(sys, [0.0, sc.t_final], 0, X0=s0,
                                        solve_ivp_kwargs=dict(rtol=rtol, atol=rtol))  # fmt: skip
    return res.outputs[:, -1]


def timed(fn, budget=2.0, repeat=3):
    """Best time of up to ``repeat`` calls (fewer when one call takes over ``budget`` s)."""
    best, value = math.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        value = fn()
        dt = time.perf_counter() - t0
        best = min(best, dt)
        if dt > budget:
            break
    return best, value


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="rtol 1e-4, 1e-6, 1e-8 only")
    ap.add_argument("--out", default=".")
    ap.add_argument("--batch", type=int, default=1000)
    args = ap.parse_args()
    rtols = (1e-4, 1e-6, 1e-8) if args.quick else RTOLS

    from dobadrc.loop import build
    from dobadrc.simulation import run_batch, simulate

    sc = crane_scenario()
    ref = simulate(sc, record=False, rtol=1e-12, atol=1e-12)
    ise_ref = np.array([ref.ISE(0), ref.ISE(1)])
    chk = simulate(sc, "reference", record=False, rtol=1e-12, atol=1e-12)
    print(f"reference ISE (fast, rtol 1e-12) {ise_ref}; scipy DOP853 compiled at 1e-12 differs "
          f"by {np.max(np.abs(np.array([chk.ISE(0), chk.ISE(1)]) / ise_ref - 1)):.1e}",
          flush=True)  # fmt: skip
    rhs, s0, breaks = numpy_loop(sc)
    s_np = solve_split(rhs, s0, sc.t_final, breaks, "DOP853", 1e-10)
    print(f"the numpy loop (DOP853, rtol 1e-10) differs by "
          f"{np.max(np.abs(s_np[-2:] / ise_ref - 1)):.1e}", flush=True)  # fmt: skip

    def err(ise):
        return float(np.max(np.abs(np.asarray(ise) / ise_ref - 1)))

    by_method = {m: sc.replace(solver=replace(sc.solver, method=m)) for m in ("dop853", "dopri5")}
    engines = {}
    for m, scm in by_method.items():
        engines[f"fast {m}"] = lambda r, scm=scm: (lambda res: [res.ISE(0), res.ISE(1)])(
            simulate(scm, record=False, rtol=r, atol=r))  # fmt: skip
        engines[f"fast {m} x{args.batch}"] = m  # timed as a batch below
    engines |= {
        "scipy-DOP853 (compiled)": lambda r: (lambda res: [res.ISE(0), res.ISE(1)])(
            simulate(sc, "reference", record=False, rtol=r, atol=r)),
        "scipy-RK45 (numpy)": lambda r: solve_split(rhs, s0, sc.t_final, breaks, "RK45", r)[-2:],
        "scipy-DOP853 (numpy)": lambda r: solve_split(rhs, s0, sc.t_final, breaks, "DOP853",
                                                      r)[-2:],
        "scipy-LSODA (numpy)": lambda r: solve_split(rhs, s0, sc.t_final, breaks, "LSODA",
                                                     r)[-2:],
        "python-control": lambda r: python_control_run(sc, rhs, s0, r),
    }  # fmt: skip
    rows = []
    for r in rtols:
        for name, fn in engines.items():
            if r < SLOW_FLOOR.get(name, 0.0):
                continue
            if isinstance(fn, str):
                setups = [build(by_method[fn])] * args.batch
                t0 = time.perf_counter()
                out = run_batch(setups, rtol=r, atol=r)
                dt = (time.perf_counter() - t0) / args.batch
                ise = [out[0].ISE(0), out[0].ISE(1)]
            else:
                dt, ise = timed(lambda fn=fn, r=r: fn(r))
            rows.append(
                {"engine": name, "rtol": r, "time_per_run_s": dt, "ise_rel_error": err(ise)}
            )
            print(f"rtol {r:.0e}  {name:26s} {dt * 1e3:10.2f} ms/run   ISE error {err(ise):.2e}",
                  flush=True)  # fmt: skip
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "work_precision.csv"), "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print("\nspeed-up of the fast engine (batch) at equal accuracy: for each accuracy the fast "
          "batch reaches, against the fastest alternative that reaches it too")  # fmt: skip
    ours = [x for x in rows if x["engine"].startswith("fast ") and " x" in x["engine"]]
    others = [x for x in rows if not x["engine"].startswith("fast")]
    for o in ours:
        acc = o["ise_rel_error"]
        ok = [x for x in others if x["ise_rel_error"] <= max(acc, 1e-15)]
        if not ok:
            print(f"  ISE error {acc:.1e} (rtol {o['rtol']:.0e}): no alternative reaches it")
            continue
        best = min(ok, key=lambda x: x["time_per_run_s"])
        gain = best["time_per_run_s"] / o["time_per_run_s"]
        print(f"  {o['engine']}: ISE error <= {acc:.1e} (rtol {o['rtol']:.0e}): {gain:8.0f}x "
              f"faster than {best['engine']} at rtol {best['rtol']:.0e}")  # fmt: skip
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 5))
    for name in engines:
        pts = sorted((x["ise_rel_error"], x["time_per_run_s"]) for x in rows if x["engine"] == name)
        if pts:
            ax.loglog([max(a, 1e-16) for a, _ in pts], [b for _, b in pts], "o-", label=name)
    ax.set_xlabel("relative ISE error (reference: rtol 1e-12)")
    ax.set_ylabel("time per run [s]")
    ax.set_title("crane, DOB+ADRC, 12 s: work against precision")
    ax.legend(fontsize=8)
    fig.savefig(os.path.join(args.out, "work_precision.png"), dpi=110, bbox_inches="tight")


if __name__ == "__main__":
    main()
