"""Gain margins and beta-scale intervals agree by construction, and with an eigenvalue scan
written here, on random designs of every scheme and order, continuous and sampled.

Independent reference: the closed loop of the plant ``beta / s^n`` (ZOH-sampled with
``control.c2d`` for a sampled loop) and the controller's own realisation, connected with
python-control's ``feedback`` (never :func:`dobadrc.analysis.loop_gain`), whose poles are
scanned over a log grid of the loop-gain factor ``k``; a scanned point decided beyond a margin
(excess ``> 1e-7`` away from zero) must be stable exactly where it lies inside the reported
interval.  Seeded, so that every CPU draws the same designs."""

import json
import os
import subprocess
import sys
import warnings

import control
import numpy as np
import pytest

from dobadrc.analysis import LoopGain, beta_interval, gain_interval, loop_gain, loop_margins
from dobadrc.design import DISCRETIZATIONS, design_from_paper, discretize_controller

SCHEMES = ("roeso_adrc", "dob_adrc", "leso_adrc", "pid")


def _designs():
    rng = np.random.default_rng(20261219)
    out = []
    for scheme in SCHEMES:
        for n in range(1, 7 if scheme != "pid" else 3):
            wn = float(np.exp(rng.uniform(np.log(0.5), np.log(5.0))))
            zeta = float(rng.uniform(0.6, 2.0))
            eps = float(rng.uniform(0.2, 0.5))
            beta = float(rng.uniform(0.5, 3.0))
            eps_on = ("observer", "controller")[int(rng.integers(2))]
            ts = float(rng.uniform(0.01, 0.2)) * eps / wn  # a fraction of the observer's time
            for method in (None, *DISCRETIZATIONS):
                out.append((scheme, n, wn, zeta, eps, beta, eps_on, method, ts))
    return out


DESIGNS = _designs()


def _loop_matrices(c, method, ts):
    """``(A, B, C)`` of ``L = -P H`` built with python-control (``u = H e``), and its Ts."""
    n, beta = c.n, c.beta
    P = control.ss(control.tf([beta], [1.0] + [0.0] * n))
    if method is None:
        H = control.ss(c.system().close_loop("u", "u_applied").to_control()[0, 0])
        dt = None
    else:
        P = control.c2d(P, ts, "zoh")
        K = discretize_controller(c, ts, method).to_control()[0, :]
        # u_applied = u closed by python-control; e scaled first, since feedback's rank test
        # of I - D2 D1 is relative to its largest entry (the e gain reaches 1e11 here)
        g = max(1.0, abs(float(K.D[0, 0])))
        H = g * control.feedback(K * np.diag([1.0 / g, 1.0]), np.array([[0.0], [1.0]]),
                                 sign=+1)[0, 0]  # fmt: skip
        dt = ts
    L = control.ss(-1.0 * P * H)
    assert np.allclose(L.D, 0.0)
    return L.A, L.B[:, 0], L.C[0], dt


def _excess(A, B, C, dt, k):
    lam = np.linalg.eigvals(A - k * np.outer(B, C))
    return float(np.max(lam.real)) if dt is None else float(np.max(np.abs(lam)) - 1.0)


@pytest.mark.parametrize("case", DESIGNS, ids=lambda c: f"{c[0]}-n{c[1]}-{c[7] or 'cont'}")
def test_interval_and_margins_agree_with_an_eigenvalue_scan(case):
    scheme, n, wn, zeta, eps, beta, eps_on, method, ts = case
    c = design_from_paper(scheme, n, beta, wn=wn, zeta=zeta, eps=eps, eps_on=eps_on)
    if method == "direct" and scheme == "pid":
        pytest.skip("the direct z-domain design exists for the observer-based schemes only")
    disc = None if method is None else discretize_controller(c, ts, method)
    A, B, C, dt = _loop_matrices(c, method, ts)
    if _excess(A, B, C, dt, 1.0) > -1e-7:
        pytest.skip("this random design's nominal loop is not stable beyond the margin")
    L = loop_gain(c, disc)
    lower, upper = gain_interval(L)
    m = loop_margins(L)
    assert (m.gain_margin_lower, m.gain_margin_upper) == (lower, upper)  # one computation
    r = beta_interval(c, disc)
    assert r["beta_scale_max"] == (None if lower is None else 1.0 / lower)
    assert r["beta_scale_min"] == (None if upper is None else 1.0 / upper)
    lo = 0.0 if lower is None else lower
    hi = np.inf if upper is None else upper
    for end in (lower, upper):  # stable on the reported value: the stable side
        if end is not None:
            assert _excess(A, B, C, dt, end) < 0
    ends = np.array([x for x in (lower, upper) if x is not None])
    for k in np.logspace(-3, 3, 481):
        e = _excess(A, B, C, dt, k)
        if abs(e) < 1e-7 or np.any(np.abs(k / ends - 1) < 1e-6):
            continue  # undecided within the margin
        assert (e < 0) == (lo < k < hi), (k, e, lower, upper)


def test_the_cpu_dependent_crossing_of_the_kronecker_pencil_is_kept():
    # dobadrc robust --order 4 --wn 12 --zeta 1.5 --eps 0.3 --eps-on observer --scheme
    # dob_adrc --beta 2: the pencil's crossing lay 1.03e-6 from the true one on an AVX2 CPU,
    # and the end was dropped; the loop is unstable at beta scale 1.76 (abscissa +0.056)
    c = design_from_paper("dob_adrc", 4, 2.0, wn=12.0, zeta=1.5, eps=0.3, eps_on="observer")
    A, B, C, dt = _loop_matrices(c, None, None)
    r = beta_interval(c)
    m = loop_margins(loop_gain(c))
    assert r["beta_scale_max"] == pytest.approx(1.0 / m.gain_margin_lower, rel=1e-15)
    assert _excess(A, B, C, None, 1 / 1.76) > 0.05
    assert _excess(A, B, C, None, 1 / (r["beta_scale_max"] * (1 + 1e-6))) > 0
    assert _excess(A, B, C, None, 1 / r["beta_scale_max"]) < 0


@pytest.mark.parametrize(
    ("num", "den", "upper"),
    [([1.0], [1.0, -1.0], 2.0), ([0.4], [1.0, 0.2], 2.0)],
)
def test_sampled_margin_at_the_nyquist_frequency(num, den, upper):
    # L(z) = num/den, dt = 1: L(-1) = -1/2, so 1 + k L = 0 at z = -1 for k = 2 (by hand)
    L = LoopGain.from_control(control.tf(num, den, 1.0))
    m = loop_margins(L)
    assert m.gain_margin_upper == pytest.approx(upper, rel=1e-10)
    assert m.gain_margin_upper < upper  # from the stable side
    assert m.gain_margin_upper_rad_s == pytest.approx(np.pi)
    assert np.pi in m.phase_crossovers_rad_s


def test_the_sampled_roeso_loop_reports_its_upper_margin():
    # dobadrc robust --scheme roeso_adrc --order 1 --beta 1 --wn 1 --zeta 1 --eps 0.2
    # --sample-time 0.01 --discretization tustin said 'upper none'; its crossing is at z = -1
    c = design_from_paper("roeso_adrc", 1, 1.0, wn=1.0, zeta=1.0, eps=0.2)
    disc = discretize_controller(c, 0.01, "tustin")
    A, B, C, dt = _loop_matrices(c, "tustin", 0.01)
    m = loop_margins(loop_gain(c, disc))
    assert m.gain_margin_upper == pytest.approx(1.0 / beta_interval(c, disc)["beta_scale_min"])
    assert _excess(A, B, C, dt, m.gain_margin_upper * (1 + 1e-6)) > 0
    assert _excess(A, B, C, dt, m.gain_margin_upper) < 0
    assert m.gain_margin_upper == pytest.approx(100.0 / 3.0, rel=1e-8)  # L(-1) = -0.03


def test_loop_gain_takes_what_python_control_users_have():
    G = control.tf([2.0], [1.0, 3.0, 2.0, 0.0])  # 2 / (s (s + 1) (s + 2))
    ref_gm = control.stability_margins(G)[0]  # python-control: gain margin 3 at sqrt(2)
    for L in (G, control.ss(G), (control.ss(G).A, control.ss(G).B, control.ss(G).C, 0.0)):
        m = loop_margins(L)
        assert m.gain_margin_upper == pytest.approx(ref_gm, rel=1e-9)
        assert m.gain_margin_upper_rad_s == pytest.approx(np.sqrt(2.0), rel=1e-9)
    s = control.ss(G)
    L2 = LoopGain(s.A, s.B, s.C, s.D)  # python-control's 2-D B (n, 1), C (1, n), D (1, 1)
    assert L2.B.shape == (3,) and L2.C.shape == (3,) and isinstance(L2.D, float)
    static = loop_margins(control.tf([0.5], [1.0]))  # a static gain: stable for every k > 0
    assert static.gain_margin_lower is None and static.gain_margin_upper is None
    with pytest.raises(ValueError, match="SISO"):
        LoopGain.from_control(control.ss(np.eye(2) * -1, np.eye(2), np.eye(2), 0))
    import dobadrc

    assert dobadrc.LoopGain is LoopGain and dobadrc.loop_margins is loop_margins


_SCRIPT = """
import json
from dobadrc.analysis import beta_interval, loop_gain, loop_margins
from dobadrc.design import design_from_paper, discretize_controller
out = []
for scheme, n, wn, zeta, eps, method in [("dob_adrc", 4, 12.0, 1.5, 0.3, None),
        ("dob_adrc", 5, 1.0, 1.0, 0.2, None), ("leso_adrc", 3, 2.0, 0.8, 0.25, "zoh"),
        ("roeso_adrc", 1, 1.0, 1.0, 0.2, "tustin"), ("dob_adrc", 3, 3.0, 1.2, 0.3, "euler")]:
    c = design_from_paper(scheme, n, 2.0, wn=wn, zeta=zeta, eps=eps)
    d = None if method is None else discretize_controller(c, 0.02 * eps / wn, method)
    m = loop_margins(loop_gain(c, d))
    out.append([m.gain_margin_lower, m.gain_margin_upper, beta_interval(c, d)["beta_scale_max"]])
from dobadrc.analysis import max_stable_sample_time
c = design_from_paper("dob_adrc", 4, 2.0, wn=12.0, zeta=1.5, eps=0.3)
out.append([max_stable_sample_time(c, "zoh")["max_stable_sample_time"]])  # 2.37926e-3 s
print(json.dumps(out))
"""


_BASE = []


def _blas_baseline(run):
    if not _BASE:
        _BASE.append(run({}))
    return _BASE[0]


@pytest.mark.xdist_group("blas")
@pytest.mark.parametrize(
    "env",
    [
        {"OPENBLAS_NUM_THREADS": "1"},
        {"OPENBLAS_NUM_THREADS": "2"},
        {"OPENBLAS_CORETYPE": "Haswell"},
        {"OPENBLAS_CORETYPE": "Sandybridge"},
    ],  # fmt: skip
    ids=lambda e: "-".join(f"{k}={v}" for k, v in e.items()),
)
def test_verdicts_do_not_depend_on_the_blas(env):
    def run(extra):
        with warnings.catch_warnings():
            e = {k: v for k, v in os.environ.items() if not k.startswith("OPENBLAS")}
            e.update(extra)
            p = subprocess.run([sys.executable, "-c", _SCRIPT], env=e, capture_output=True,
                               text=True, check=True)  # fmt: skip
        return json.loads(p.stdout)

    for a, b in zip(_blas_baseline(run), run(env), strict=True):
        for x, y in zip(a, b, strict=True):
            assert (x is None) == (y is None)  # the verdict: bounded or not
            if x is not None:
                assert x == pytest.approx(y, rel=1e-8)


@pytest.mark.parametrize(("scheme", "n", "method"), [("dob_adrc", 2, None), ("roeso_adrc", 3, None),
                                                     ("dob_adrc", 3, "tustin")])  # fmt: skip
def test_disk_margin_guarantees_against_python_control(scheme, n, method):
    # python-control's disk_margins (skew 0) returns the disk margin alpha, the gain range
    # and the phase it guarantees on its grid: our refined peak can only be tighter
    c = design_from_paper(scheme, n, 2.0, wn=1.0, zeta=1.0, eps=0.2)
    Ts = 0.02
    disc = None if method is None else discretize_controller(c, Ts, method)
    L = loop_gain(c, disc)
    m = loop_margins(L)
    top = np.log10(np.pi / Ts) if disc is not None else 4
    w = np.logspace(-4, top - 1e-9, 40001)
    with warnings.catch_warnings(action="ignore"):
        dm, dgm, dpm = control.disk_margins(L.to_control(), w)  # worst case over w
    assert m.disk_margin == pytest.approx(dm, rel=1e-5)
    # the gain range (2 - a)/(2 + a) .. (2 + a)/(2 - a) and phase +-2 atan(a/2) it
    # guarantees: python-control's DGM is the upper end (in dB), DPM the phase (deg)
    assert 20 * np.log10(m.disk_gain_range[1]) == pytest.approx(dgm, rel=1e-4)
    assert m.disk_phase_deg == pytest.approx(dpm, rel=1e-4)
