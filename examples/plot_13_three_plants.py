"""
Three plants of your own, through every command
===============================================

Demonstrates ``dobadrc run``, ``robust --margins --png``, ``compare --config`` and ``tune``
on three plants an engineer brings, each given as a config file (the commands are called
through :func:`dobadrc.cli.main`, exactly as from a shell):

* a **quadrotor altitude loop**, ``m z'' = T - m g - c z'``, with a thrust limit
  ``[0, 14]`` N on the continuous channel (saturation switched at located events) and its
  hover thrust as the operating point;
* a **thermal lag** ``1 / ((10 s + 1)(5 s + 1)(2 s + 1))`` given as ``num``/``den``, whose
  starting tuning puts the observer at 16 rad/s (32 times its fastest pole): the tuner
  brings it within 10x of that pole;
* a **mass-spring-damper with Coulomb friction**, ``m x'' = F - k x - c x' - F_c
  tanh(x' / 1 cm/s)``, sampled at 1 ms with sensor noise (2 um per sample) and a 1 um
  quantiser.

Each runs, is linearised at its operating point for its margins, is compared against every
scheme, and is tuned (a short search here: see the tuning page for the full one).  The
numbers printed are the ones the "three plants" page of the guide states.
"""

import contextlib
import csv
import io
import json
import os
import tempfile

import matplotlib.pyplot as plt

from dobadrc import load_config, simulate
from dobadrc.cli import main

QUAD_PY = """
import numpy as np

def rhs(t, x, u, p):
    return np.array([x[1], u[0] / p[0] - 9.81 - p[1] / p[0] * x[1]])

def out(t, x, u, p):
    return np.array([x[0]])
"""
MSD_PY = """
import numpy as np

def rhs(t, x, u, p):
    m, k, c, fc = p[0], p[1], p[2], p[3]
    return np.array([x[1], (u[0] - k * x[0] - c * x[1] - fc * np.tanh(x[1] / 0.01)) / m])

def out(t, x, u, p):
    return np.array([x[0]])
"""
CONFIGS = {
    "quadrotor": (
        "quad.py",
        QUAD_PY,
        """
t_final = 10.0
[plant]
kind = "python"
file = "quad.py"
rhs = "rhs"
output = "out"
states = ["z", "vz"]
inputs = ["thrust"]
outputs = ["z"]
[plant.params]
m = 1.0
c = 0.3
[plant.operating_point]
x = [1.0, 0.0]
u = [9.81]
[[channel]]
name = "z"
order = 2
beta = 1.0
wn = 3.0
zeta = 1.0
eps = 0.2
limit = [0.0, 14.0]
[channel.reference]
final = 1.0
t0 = 0.0
tf = 2.0
""",
    ),
    "thermal_lag": (
        None,
        None,
        """
t_final = 60.0
[plant]
kind = "tf"
num = [1.0]
den = [100.0, 80.0, 17.0, 1.0]
[[channel]]
name = "T"
order = 3
beta = 0.01
wn = 2.0
zeta = 1.0
eps = 0.125
[channel.reference]
final = 1.0
t0 = 0.0
tf = 20.0
""",
    ),
    "mass_spring": (
        "msd.py",
        MSD_PY,
        """
t_final = 3.0
[plant]
kind = "python"
file = "msd.py"
rhs = "rhs"
output = "out"
states = ["x", "v"]
inputs = ["force"]
outputs = ["x"]
[plant.params]
m = 0.5
k = 200.0
c = 2.0
fc = 1.5
[[channel]]
name = "x"
order = 2
beta = 2.0
wn = 40.0
zeta = 1.0
eps = 0.25
sample_time = 0.001
[channel.reference]
final = 0.01
t0 = 0.0
tf = 0.5
[channel.noise]
std = 2e-6
quantization = 1e-6
seed = 1
""",
    ),
}

folder = tempfile.mkdtemp(prefix="three-plants-")
results = {}
for name, (py, code, toml) in CONFIGS.items():
    if py:
        with open(os.path.join(folder, py), "w") as fh:
            fh.write(code)
    cfg = os.path.join(folder, f"{name}.toml")
    with open(cfg, "w") as fh:
        fh.write(toml)
    out = os.path.join(folder, name)
    main(["run", cfg, "--out", os.path.join(out, "run"), "--no-plot"])
    summary = json.load(open(os.path.join(out, "run", "summary.json")))
    text = io.StringIO()
    with contextlib.redirect_stdout(text):  # the margins as JSON
        main(["robust", "--config", cfg, "--margins", "--png", os.path.join(out, "loop.png"),
              "--json"])  # fmt: skip
    (margins,) = json.loads(text.getvalue())["channel_margins"].values()
    main(["compare", "--config", cfg, "--out", os.path.join(out, "compare")])
    with open(os.path.join(out, "compare", "compare.csv")) as fh:
        compared = {r["scheme"]: float(r["ISE"]) for r in csv.DictReader(fh)
                    if r["variant"] == "continuous"}  # fmt: skip
    main(["tune", "--config", cfg, "--samples", "8", "--final-samples", "16", "--maxiter", "1",
          "--popsize", "2", "--min-phase-margin", "30", "--out", os.path.join(out, "tune"),
          "--no-plot"])  # fmt: skip
    tuned = json.load(open(os.path.join(out, "tune", "tune.json")))
    results[name] = (cfg, summary, tuned, margins, compared)

# %%
# The numbers, plant by plant: the run's specs, the tuner's observer and noise gain.
for name, (_, summary, tuned, margins, compared) in results.items():
    (ch,) = summary["channels"].values()
    (t,) = tuned["channels"]
    print(
        f"{name}: tracked {summary['tracked']}, ISE {ch['ISE']:.4g}, overshoot "
        f"{ch['overshoot']:.3g}, settling {ch['settling_time_s']:.3g} s, peak input "
        f"{ch['peak_input']:.4g}, RMS input {ch['rms_input']:.4g}"
    )
    print(
        f"  loop on the plant: phase margin {margins['phase_margin_deg']:.4g} deg at "
        f"{margins['crossover_rad_s']:.4g} rad/s, disk margin {margins['disk_margin']:.4g}"
    )
    print("  compare, continuous ISE: " + ", ".join(f"{k} {v:.4g}" for k, v in compared.items()))
    cap = t["wo_max_rad_s"]  # None: no cap applies (an integrating plant, continuous)
    print(
        f"  tuned: observer {t['start']['wo']:.4g} -> {t['wo']:.4g} rad/s ("
        + (f"at most {cap:.4g}" if cap is not None else "no cap")
        + f"), noise gain {t['start']['noise_gain']:.4g} -> {t['noise_gain']:.4g}, phase "
        f"margin {t['phase_margin_deg']:.3g} deg"
    )

# %%
# The runs: output against reference, and the applied input (the quadrotor's thrust held
# at its limit while it climbs, the mass-spring's force chattering with the noise).
fig, axes = plt.subplots(2, 3, figsize=(12, 6), constrained_layout=True)
for k, (name, (cfg, *_)) in enumerate(results.items()):
    res = simulate(load_config(cfg))
    sig = res.signals()
    (ch,) = res.channel_names
    axes[0, k].plot(sig["t"], sig[f"{ch}.r"], "k--", lw=0.8, label="reference")
    axes[0, k].plot(sig["t"], sig[f"{ch}.y"], label="output")
    axes[0, k].set_title(name)
    axes[1, k].plot(sig["t"], sig[f"{ch}.input"], c="tab:red")
    axes[1, k].set_xlabel("t [s]")
    axes[0, k].legend(fontsize=8)
axes[0, 0].set_ylabel("output")
axes[1, 0].set_ylabel("applied input")

# %%
# ``robust --margins --png`` draws each channel's loop on the plant (Bode with the
# crossovers and margins, Nyquist with the critical point); the quadrotor's:
img = plt.imread(os.path.join(folder, "quadrotor", "loop.png"))
fig, ax = plt.subplots(figsize=(10, 5))
ax.imshow(img)
ax.axis("off")
