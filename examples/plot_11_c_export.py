"""
C code for a microcontroller, checked against Python
====================================================

Demonstrates :func:`dobadrc.codegen.export_c` and :func:`dobadrc.codegen.load_c_controller`
(``dobadrc export-c --scheme dob_adrc --order 2 --wn 6 --zeta 1 --eps 0.25 --beta 4
--sample-time 0.005 --discretization tustin --limit=-6,6 --out DIR`` writes the same files).

The pendulum's DOB+ADRC sampled at 5 ms (Tustin) with a +-6 N m limit, exported as C99 (no
dynamic memory, no recursion, no library call), compiled with the system's C compiler
(``-std=c99 -Wall -Wextra -Werror -pedantic``) and stepped through ``ctypes`` next to the
Python :class:`~dobadrc.DiscreteController` on 2,000 random errors: in ``double`` the two are
equal to the last bit, limits acting or not.
"""

import os
import tempfile

import matplotlib.pyplot as plt
import numpy as np

from dobadrc import DOBADRC, DiscreteController, tuning_from_paper
from dobadrc.codegen import export_c, load_c_controller
from dobadrc.design import discretize_controller

c = DOBADRC(2, beta=4.0, tuning=tuning_from_paper(2, 6.0, 1.0, eps=0.25))
py = DiscreteController(discretize_controller(c, 0.005, "tustin"), u_min=-6.0, u_max=6.0)
out = tempfile.mkdtemp(prefix="dobadrc_c_")
note = f"{c!r}\nsample time Ts = 0.005 s, discretisation tustin, {py.system.nstates} states"
header, source = export_c(py, out, name="pendulum_ctrl", comment=note)
with open(header) as fh:
    print("".join(fh.readlines()[:16]))
cc = load_c_controller(source, "pendulum_ctrl", py.system.nstates)

e = np.random.default_rng(0).normal(0.0, 0.01, 2000)
u_py = np.array([py.step(v) for v in e])
u_c = np.array([cc.step(v) for v in e])
print(f"{np.mean(np.abs(u_py) >= 6.0):.0%} of the samples at the limit; "
      f"largest |u_C - u_Python| = {np.max(np.abs(u_c - u_py)):.3g}")  # fmt: skip
print("files:", sorted(os.listdir(out)))

fig, ax = plt.subplots(figsize=(8, 3.5))
t = 0.005 * np.arange(e.size)
ax.step(t[:200], u_py[:200], where="post", label="Python DiscreteController")
ax.step(t[:200], u_c[:200], where="post", ls="--", label="compiled C")
ax.set_xlabel("t [s]")
ax.set_ylabel("u [N m]")
ax.legend()
