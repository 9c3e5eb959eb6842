"""Table I of the paper, typed out from the paper (``shared/seed``, "TABLE I: Simulation
parameters"), compared field by field with :class:`dobadrc.plants.crane.CraneParams` (issue 19).

Units converted to SI by hand here: Lmi = 0.658 mH -> 6.58e-4 H; every other entry is SI
as printed.  Both motors (i = 1, 2) share the printed motor values."""

import dataclasses
import math

import numpy as np

from dobadrc.plants.crane import CraneParams
from dobadrc.simulation import tracking_metrics

from .table_i import MOTOR, TABLE_I


def test_crane_params_are_table_i_field_by_field():
    p = CraneParams()
    expected = dict(TABLE_I)
    for i in (1, 2):
        expected.update({f"{k}{i}": v for k, v in MOTOR.items()})
    names = {f.name for f in dataclasses.fields(p)}
    assert names == set(expected)  # no parameter missing, none extra
    for name, v in expected.items():
        assert getattr(p, name) == v, name  # exact: typed from the same printed digits


def test_tracking_metrics_of_a_known_signal():
    # e(t) = sin(t) on [0, pi], u(t) = 2 on [0, pi]: IAE = 2, ITAE = int t sin t = pi,
    # peak |e| = 1, peak |u| = 2, RMS u = 2 (closed forms); trapezoid error O(h^2)
    t = np.linspace(0.0, math.pi, 20001)
    m = tracking_metrics(t, np.sin(t), np.full_like(t, 2.0))
    h2 = (t[1] - t[0]) ** 2
    assert abs(m["IAE"] - 2.0) < h2
    assert abs(m["ITAE"] - math.pi) < 2 * h2
    assert m["peak_error"] == 1.0 or abs(m["peak_error"] - 1.0) < h2
    assert m["peak_input"] == 2.0 and abs(m["rms_input"] - 2.0) < 1e-12
    # signs do not matter, time shifts of the origin do for ITAE: t in [1, 1 + pi]
    m2 = tracking_metrics(t + 1.0, -np.sin(t), -np.full_like(t, 2.0))
    assert abs(m2["IAE"] - 2.0) < h2 and abs(m2["ITAE"] - (math.pi + 2.0)) < 3 * h2
