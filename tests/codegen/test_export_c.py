"""C export (issue 15): the compiled C computes what DiscreteController.step computes.

Reference for every comparison: :meth:`dobadrc.design.DiscreteController.step` (through
``run``, the same arithmetic compiled; ``run`` itself is checked against ``step`` here).
Compiler flags: ``-std=c99 -Wall -Wextra -Werror -pedantic`` (dobadrc.codegen._export.CFLAGS).
"""

from __future__ import annotations

import itertools
import shutil
import subprocess
import zlib

import numpy as np
import pytest

from dobadrc.codegen import export_c, float_error_bound, load_c_controller
from dobadrc.codegen._export import CFLAGS
from dobadrc.design import DiscreteController, design_from_paper, discretize_controller

pytestmark = pytest.mark.skipif(shutil.which("cc") is None and shutil.which("gcc") is None,
                                reason="needs a C compiler")  # fmt: skip

CASES = [
    (scheme, n, disc)
    for scheme, n, disc in itertools.product(
        ("roeso_adrc", "dob_adrc", "leso_adrc", "pid"),
        (1, 2, 3, 4),
        ("zoh", "tustin", "euler", "direct"),
    )  # fmt: skip
    if scheme != "pid" or (n <= 2 and disc != "direct")  # PID: n <= 2, no z-domain design
]
#: limits as fractions of the unlimited run's peak command and peak slew (so that they act
#: for every scheme, whatever its gain)
LIMITS = {
    "none": {},
    "magnitude+rate": {"u_min": -0.4, "u_max": 0.6, "rate": 0.5},
    "delay+command": {"u_min": -0.5, "u_max": 0.5, "delay": True, "observer_input": "command"},
}


def _controller(scheme, n, disc, **lim):
    c = design_from_paper(scheme, n, 2.0, wn=4.0, zeta=1.0, eps=0.3, eps_on="observer")
    return DiscreteController(discretize_controller(c, 0.005, disc), **lim)


def _errors(seed, m=10_000, scale=0.02):
    return np.random.default_rng(seed).normal(size=m) * scale


def _limited(scheme, n, disc, limits, E):
    """The controller with LIMITS[limits] scaled to its unlimited response to E."""
    free = _controller(scheme, n, disc).run(E)
    peak, slew = np.max(np.abs(free)), np.max(np.abs(np.diff(free))) / 0.005
    lim = dict(LIMITS[limits])
    for k in ("u_min", "u_max"):
        if k in lim:
            lim[k] *= peak
    if "rate" in lim:
        lim["rate"] *= slew
    return _controller(scheme, n, disc, **lim), free


def test_run_is_a_loop_of_step():
    E = _errors(0, 2000, 0.2)
    dc, _ = _limited("dob_adrc", 2, "tustin", "magnitude+rate", E)
    loop = np.array([dc.step(e) for e in E])
    x, up = dc.x.copy(), dc.u_prev
    dc.reset()
    np.testing.assert_array_equal(dc.run(E), loop)
    np.testing.assert_array_equal(dc.x, x)
    assert dc.u_prev == up


@pytest.mark.parametrize("limits", list(LIMITS))
@pytest.mark.parametrize("scheme,n,disc", CASES)
def test_double_c_equals_python(tmp_path, scheme, n, disc, limits):
    E = _errors(zlib.crc32(f"{scheme}{n}{disc}".encode()))
    dc, free = _limited(scheme, n, disc, limits, E)
    _, src = export_c(dc, str(tmp_path), "ctrl", comment="test")
    cc = load_c_controller(src, "ctrl", dc.system.nstates)
    py = dc.run(E)
    c, applied = np.array([(cc.step(e), cc.u_prev) for e in E]).T
    assert (limits == "none") == np.array_equal(applied, free)  # the limits act where set
    assert cc.u_prev == dc.u_prev
    # 1e-12 relative asked; the same operations in the same order give exactly 0
    np.testing.assert_allclose(c, py, rtol=0, atol=1e-12 * np.max(np.abs(py)))
    np.testing.assert_allclose(cc.x, dc.x, rtol=0, atol=1e-12 * max(1, np.max(np.abs(dc.x))))


@pytest.mark.parametrize("scheme,n,disc", CASES)
def test_float_c_within_the_documented_bound(tmp_path, scheme, n, disc):
    dc = _controller(scheme, n, disc)
    h, src = export_c(dc, str(tmp_path), "ctrl", comment="test", real="float")
    bound = float_error_bound(dc)
    assert f"{bound:.3g} max|e|" in open(h).read()  # the header documents it
    cc = load_c_controller(src, "ctrl", dc.system.nstates, real="float")
    E = _errors(7 + n, scale=1.0)  # another sequence than the bound's own
    err = np.max(np.abs(np.array([cc.step(e) for e in E]) - dc.run(E))) / np.max(np.abs(E))
    assert err <= bound
    assert err > 0  # really float: double would agree exactly


def test_step_applied_corrects_the_state_as_if_the_observers_read_it(tmp_path):
    # reference: the observer update is linear in the input it read, so x_k + Gam_u (m - u)
    # is the state after reading the measured m instead of u
    dc = _controller("dob_adrc", 2, "zoh", u_min=-1.0, u_max=1.0)
    _, src = export_c(dc, str(tmp_path), "ctrl", comment="")
    cc = load_c_controller(src, "ctrl", dc.system.nstates)
    rng = np.random.default_rng(3)
    gu = dc.system.Gamma[:, 1]
    for _ in range(500):
        e, m = rng.normal() * 0.1, rng.uniform(-0.8, 0.8)  # m: measured at the actuator
        dc.x = dc.x + gu * (m - dc.u_prev)
        dc.u_prev = m
        assert cc.step_applied(e, m) == pytest.approx(dc.step(e), rel=1e-12, abs=1e-15)
    np.testing.assert_allclose(cc.x, dc.x, rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("scheme", ["roeso_adrc", "dob_adrc", "leso_adrc", "pid"])
def test_operating_point_is_bumpless(tmp_path, scheme):
    dc = _controller(scheme, 2, "tustin")
    _, src = export_c(dc, str(tmp_path), "ctrl", comment="")
    cc = load_c_controller(src, "ctrl", dc.system.nstates)
    e0, u0 = 0.0, 0.7  # at rest on target with a steady input (e.g. gravity)
    dc.bumpless(e0, u0)
    cc.bumpless(e0, u0)
    np.testing.assert_allclose(cc.x, dc.x, rtol=1e-12, atol=1e-12)
    out = [cc.step(e0) for _ in range(200)]  # the steady state holds: no bump
    np.testing.assert_allclose(out, u0, rtol=0, atol=1e-9)


def test_generated_code_is_clean_under_sanitizers(tmp_path):
    """-O2 -fsanitize=address,undefined: compiles without a warning, and a driver that steps
    the controller over 10,000 errors read from stdin runs clean and prints what Python
    computes."""
    E = _errors(11, scale=0.5)
    dc, _ = _limited("dob_adrc", 3, "tustin", "magnitude+rate", E)
    _, src = export_c(dc, str(tmp_path), "ctrl", comment="")
    (tmp_path / "main.c").write_text(
        '#include <stdio.h>\n#include "ctrl.h"\n'
        "int main(void) {\n  ctrl_state s; double e;\n  ctrl_init(&s);\n"
        '  while (scanf("%lf", &e) == 1) printf("%.17g\\n", ctrl_step(&s, e));\n'
        "  return 0;\n}\n"
    )
    exe = tmp_path / "drive"
    cc = shutil.which("cc") or "gcc"
    cmd = [cc, *CFLAGS, "-O2", "-g", "-fsanitize=address,undefined",
           "-fno-sanitize-recover=all", "-o", str(exe), src, str(tmp_path / "main.c")]  # fmt: skip
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0 and any(w in p.stderr for w in ("asan", "ubsan", "sanitize")):
        pytest.skip(f"sanitizer runtime not installed: {p.stderr.strip()[:200]}")
    assert p.returncode == 0 and p.stderr == "", p.stderr
    run = subprocess.run([str(exe)], input="\n".join(repr(float(e)) for e in E),
                         capture_output=True, text=True)  # fmt: skip
    assert run.returncode == 0 and "runtime error" not in run.stderr, run.stderr
    c = np.array([float(v) for v in run.stdout.split()])
    np.testing.assert_array_equal(c, dc.run(E))  # %.17g and strtod round-trip doubles


@pytest.mark.parametrize(
    ("ts", "scheme", "channel", "printed", "digits"),
    [  # docs/guide/c_export.rst, as printed; measured 4.0136e-4, 1.00544, 13.5987, 68.536
        (1e-3, "roeso_adrc", 0, 4e-4, 0.5e-4),
        (1e-3, "roeso_adrc", 1, 1.0, 0.05),
        (1e-3, "dob_adrc", 1, 13.6, 0.05),
        (5e-3, "dob_adrc", 1, 68.0, 1.0),
    ],
)
def test_documented_float_error_estimates(ts, scheme, channel, printed, digits):
    # the source is float_error_bound itself (an empirical, seeded estimate): this pins the
    # C export page's figures to their printed digits and the y2 direct term D_e behind them
    from dobadrc.codegen import float_error_bound
    from dobadrc.experiments.crane import CraneScenario
    from dobadrc.loop import build
    from dobadrc.simulation._reference_engine import discrete_controllers

    dc = discrete_controllers(build(CraneScenario(sample_time=ts).to_scenario(scheme)))[channel]
    assert abs(float_error_bound(dc) - printed) <= digits
    if channel == 1:  # the page: D_e about -7e5 at 1 ms, -4.6e5 to -4.8e5 at 5 ms
        lo, hi = (-7.1e5, -6.7e5) if ts == 1e-3 else (-4.85e5, -4.55e5)
        assert lo <= dc.system.D[0, 0] <= hi
