"""The controllers' state matrices as compressed rows (``arrays.compressed_rows``), which the
loop right-hand side multiplies instead of the dense ``cA``.

References: the dense matrix itself (the compressed form must give it back), and the dense
product written out in Python in the engine's former summation order
(``acc = b_e e + b_u u_c``, then ``acc += A[i, j] s_j`` for ``j = 0 .. n-1``, zeros
included): skipping the zero entries must not change a single bit for finite states."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dobadrc.experiments.crane import CraneScenario
from dobadrc.loop import build
from dobadrc.loop._arrays import compressed_rows, stack
from dobadrc.loop._rhs import loop_rhs_arrays, make_work


@settings(max_examples=60, deadline=None)
@given(
    st.integers(1, 3),
    st.integers(1, 6),
    st.lists(st.sampled_from([0.0, -0.0, 1.0, -2.5, 1e-300, 3e8]), min_size=108, max_size=108),
)
def test_compressed_rows_give_the_dense_matrix_back(nch, m, values):
    cA = np.array(values[: nch * m * m]).reshape(nch, m, m)
    aN, aJ, aV = compressed_rows(cA)
    back = np.zeros_like(cA)
    for c in range(nch):
        for i in range(m):
            n = aN[c, i]
            cols = aJ[c, i, :n]
            assert np.all(np.diff(cols) > 0)  # ascending: the dense sum's order is kept
            assert np.all(aV[c, i, :n] != 0.0)  # -0.0 counts as zero
            back[c, i, cols] = aV[c, i, :n]
    assert np.array_equal(back, cA)  # -0.0 == 0.0
    assert aN.sum() == np.count_nonzero(cA)


@pytest.mark.parametrize("scheme", ["roeso_adrc", "dob_adrc"])
def test_controller_rows_equal_the_dense_product_to_the_last_bit(scheme):
    setup = build(CraneScenario().to_scenario(scheme))
    sh, run = setup.shared, setup.run
    f, h = setup.scenario.plant.kernels()
    w = make_work(sh, run.ns)
    rng = np.random.default_rng(7)
    dense = sparse = 0
    for _ in range(20):
        s = run.x0 + rng.normal(scale=0.3, size=run.ns)
        t = float(rng.uniform(0.0, 12.0))
        ds = np.empty(run.ns)
        loop_rhs_arrays(t, s, ds, f, h, sh, run, w)
        for c in range(run.off.size - 1):
            o, n = int(run.off[c]), int(run.off[c + 1] - run.off[c])
            for i in range(n):
                acc = run.cBe[c, i] * w.e[c] + run.cBu[c, i] * w.v[c]
                for j in range(n):
                    acc += run.cA[c, i, j] * s[o + j]
                assert ds[o + i] == acc  # bit for bit
            dense += n * n
            sparse += int(run.aN[c].sum())
    # the designs are sparse: 10 of 20 entries (ROESO-ADRC), 22 of 80 (DOB+ADRC)
    assert sparse <= dense / 2


def test_stacking_pads_the_compressed_rows_of_smaller_members():
    a = build(CraneScenario().to_scenario("roeso_adrc")).run
    b = build(CraneScenario().to_scenario("dob_adrc")).run
    B = stack([a, b])
    assert B.aJ.dtype == B.aN.dtype == np.int64
    # 2 members x 2 channels x the larger realisation: DOB+ADRC's second channel, 8 states
    assert B.aV.shape == B.cA.shape == (2, 2, 8, 8)
    assert np.array_equal(B.aN[0, :, :4], a.aN) and not B.aN[0, :, 4:].any()
    for got, want in zip((B.aN[1], B.aJ[1], B.aV[1]), compressed_rows(b.cA), strict=True):
        assert np.array_equal(got, want)
