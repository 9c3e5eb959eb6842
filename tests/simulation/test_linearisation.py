"""The closed loop's linearisation (``simulation.stability``): assembled from the plant's
Jacobian and the controllers' own matrices.

References: the central-difference Jacobian of the engine's whole loop right-hand side (what
the stability verdicts used before, written here over ``loop_rhs_arrays``), and the same
computation in a process whose OpenBLAS runs other kernels (``OPENBLAS_CORETYPE``)."""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys

import numpy as np
import pytest

from dobadrc.experiments.crane import CraneScenario
from dobadrc.loop import build
from dobadrc.loop._rhs import loop_rhs_arrays, make_work
from dobadrc.loop._stability import (
    _quiet,
    _t_settled,
    linearised_loop,
    operating_point,
    spectral_abscissa,
)

SCHEMES = ("roeso_adrc", "dob_adrc")


@pytest.mark.parametrize("scheme", SCHEMES)
def test_assembled_jacobian_equals_the_whole_loop_difference(scheme):
    # the two forms of one Jacobian agree to the difference's rounding noise, row by row
    # (measured 5.8e-11 of each row's largest entry; the controllers' rows reach 4.6e10)
    st = build(CraneScenario().to_scenario(scheme))
    J, Ts = linearised_loop(st)
    assert Ts is None
    s, _ = operating_point(st)
    sh = _quiet(st.shared)
    w = make_work(sh, st.run.ns)
    f, h = st.scenario.plant.kernels()
    t, N = _t_settled(st), int(st.run.off[-1])

    def rhs(x):
        ds = np.empty(x.size)
        loop_rhs_arrays(t, x, ds, f, h, sh, st.run, w)
        return ds[:N]

    K = np.empty((N, N))
    for j in range(N):  # the whole loop, differenced as the engine did before
        d = 1e-6 * max(1.0, abs(s[j]))
        sp, sm = s.copy(), s.copy()
        sp[j] += d
        sm[j] -= d
        K[:, j] = (rhs(sp) - rhs(sm)) / (2.0 * d)
    assert J.shape == K.shape == (st.run.off[-1],) * 2
    scale = np.maximum(np.abs(K).max(axis=1, keepdims=True), 1.0)
    assert np.max(np.abs(J - K) / scale) < 1e-9
    assert np.max(np.abs(K)) > 1e10  # the badly scaled rows the assembly avoids differencing


_CHILD = """
import json
from dobadrc.experiments.crane import CraneScenario
from dobadrc.loop import build
from dobadrc.loop import spectral_abscissa
out = {}
for scheme in ("roeso_adrc", "dob_adrc"):
    for ts in (None, 2e-3):
        sc = CraneScenario(sample_time=ts).to_scenario(scheme)
        out[f"{scheme} {ts}"] = spectral_abscissa(build(sc))
print(json.dumps(out))
"""


@pytest.mark.skipif(platform.machine() != "x86_64", reason="OpenBLAS x86 kernel names")
def test_abscissa_does_not_depend_on_the_blas_kernels():
    # another OpenBLAS kernel set sums in another order: the assembled abscissa stays to
    # 1e-9 (measured 1.6e-11 and 6.3e-11 continuous, 0 sampled); the whole-loop difference
    # Jacobian's moved by up to 4.2e-4 1/s (tests/pins.py)
    env = dict(os.environ, OPENBLAS_CORETYPE="Sandybridge")
    got = subprocess.run(
        [sys.executable, "-c", _CHILD], env=env, capture_output=True, text=True, check=True
    )
    other = json.loads(got.stdout.splitlines()[-1])
    for key, value in other.items():
        scheme, ts = key.split()
        sc = CraneScenario(sample_time=None if ts == "None" else float(ts)).to_scenario(scheme)
        assert spectral_abscissa(build(sc)) == pytest.approx(value, rel=1e-9), key
