"""Loop margins and beta-scale intervals on the nominal chain (issue 12).

Independent references: python-control's ``stability_margins`` (``returnall``) and
``disk_margins`` on the exported loop gain; closed-loop eigenvalues of loops built here with
python-control from the plant ``beta / s^n`` and the controller redesigned with ``s * beta``
(``with_beta``), or sampled with ``control.c2d`` of the plant; the identity ``s = 1/k``
between beta scales and loop-gain factors (eq 10: ``C(s)`` does not depend on beta)."""

import math
import warnings

import control
import numpy as np
import pytest

from dobadrc.analysis import beta_interval, loop_gain, loop_margins
from dobadrc.cli import main
from dobadrc.design import design_from_paper, discretize_controller


def _pc(L):
    # python-control's 'poly' method warns and falls back to 'frd' for these loops
    with warnings.catch_warnings(action="ignore"):
        gm, pm, _, wpc, wgc, _ = control.stability_margins(L.to_control(), returnall=True)
    gm = [g for g in np.atleast_1d(gm) if 1e-6 < g < 1e6]  # drop the 'poly' method's artefacts
    return gm, np.atleast_1d(pm), np.atleast_1d(wgc)


CASES = [(s, n) for s in ("roeso_adrc", "dob_adrc") for n in (1, 2, 3, 4, 5)]
CASES += [("leso_adrc", 2), ("leso_adrc", 3), ("pid", 2)]


@pytest.mark.parametrize(("scheme", "n"), CASES)
def test_continuous_margins_agree_with_python_control(scheme, n):
    c = design_from_paper(scheme, n, 2.0, wn=1.0, zeta=1.0, eps=0.2)
    L = loop_gain(c)
    m = loop_margins(L)
    gm, pm, wgc = _pc(L)
    lower = max((g for g in gm if g < 1), default=None)
    upper = min((g for g in gm if g > 1), default=None)
    for ours, ref in ((m.gain_margin_lower, lower), (m.gain_margin_upper, upper)):
        assert (ours is None) == (ref is None)
        if ref is not None:
            assert ours == pytest.approx(ref, rel=1e-7)
    i = int(np.argmin(pm))
    assert m.phase_margin_deg == pytest.approx(pm[i], rel=1e-7)
    assert m.crossover_rad_s == pytest.approx(wgc[i], rel=1e-7)
    dm = min(math.radians(p) / w for p, w in zip(pm, wgc, strict=True) if p > 0)
    assert m.delay_margin_s == pytest.approx(dm, rel=1e-7)
    w = np.logspace(-4, 4, 40001)
    with warnings.catch_warnings(action="ignore"):
        alpha = np.min(control.disk_margins(L.to_control(), w)[0])
    assert m.disk_margin == pytest.approx(alpha, rel=1e-5)  # python-control: on its grid
    assert m.disk_margin <= alpha * (1 + 1e-12)  # ours refines the peak: never larger


def _sampled_poles(c, beta, Ts, method, k):
    """Poles of the sampled loop built with python-control: ZOH plant, controller closed
    with u_applied = u, loop gain scaled by k."""
    n = c.n
    P = control.c2d(control.ss(control.tf([beta], [1.0] + [0.0] * n)), Ts, "zoh")
    K = discretize_controller(c, Ts, method).to_control()[0, :]  # (e, u_applied) -> u
    Ke = control.feedback(K, np.array([[0.0], [1.0]]), sign=+1)[0, 0]  # u_applied = u
    return control.poles(control.feedback(k * P * Ke, 1, sign=+1))


@pytest.mark.parametrize(("scheme", "n"), [("roeso_adrc", 2), ("dob_adrc", 4), ("dob_adrc", 5)])
def test_sampled_gain_margins_are_where_the_sampled_loop_turns_unstable(scheme, n):
    c = design_from_paper(scheme, n, 2.0, wn=1.0, zeta=1.0, eps=0.2)
    Ts = 0.01
    m = loop_margins(loop_gain(c, discretize_controller(c, Ts, "tustin")))
    assert np.max(np.abs(_sampled_poles(c, 2.0, Ts, "tustin", 1.0))) < 1
    for k in (m.gain_margin_lower, m.gain_margin_upper):
        if k is None:
            continue
        inside = k * (1 + 1e-6) if k < 1 else k * (1 - 1e-6)
        outside = k * (1 - 1e-6) if k < 1 else k * (1 + 1e-6)
        assert np.max(np.abs(_sampled_poles(c, 2.0, Ts, "tustin", inside))) < 1
        assert np.max(np.abs(_sampled_poles(c, 2.0, Ts, "tustin", outside))) > 1


def _chain_loop_abscissa(scheme, n, eps_on, scale, beta=2.0):
    """Largest real part of the loop: plant beta/s^n, controller designed with scale*beta."""
    c = design_from_paper(scheme, n, scale * beta, wn=1.0, zeta=1.0, eps=0.2, eps_on=eps_on)
    H = c.system().close_loop("u", "u_applied").to_control()[0, 0]  # u = H e
    P = control.ss(control.tf([beta], [1.0] + [0.0] * n))
    return float(np.max(control.poles(control.feedback(P * H, 1, sign=+1)).real))


@pytest.mark.parametrize("eps_on", ["observer", "controller"])
@pytest.mark.parametrize("n", [1, 2, 3, 4, 5])
@pytest.mark.parametrize("scheme", ["roeso_adrc", "dob_adrc"])
def test_beta_interval_ends_are_where_the_eigenvalues_cross(scheme, n, eps_on):
    c = design_from_paper(scheme, n, 2.0, wn=1.0, zeta=1.0, eps=0.2, eps_on=eps_on)
    r = beta_interval(c)
    assert _chain_loop_abscissa(scheme, n, eps_on, 1.0) < 0
    for end, inward in (("beta_scale_min", 1 + 1e-6), ("beta_scale_max", 1 - 1e-6)):
        s = r[end]
        if s is None:  # unbounded: stable far out on that side
            far = 1e-3 if end == "beta_scale_min" else 1e3
            assert _chain_loop_abscissa(scheme, n, eps_on, far) < 0
            continue
        assert _chain_loop_abscissa(scheme, n, eps_on, s * inward) < 0
        assert _chain_loop_abscissa(scheme, n, eps_on, s / inward) > 0
    if n in (2, 4):  # the same boundaries as the gain margins, s = 1/k
        m = loop_margins(loop_gain(c))
        for s, k in ((r["beta_scale_min"], m.gain_margin_upper),
                     (r["beta_scale_max"], m.gain_margin_lower)):  # fmt: skip
            assert (s is None) == (k is None)
            if k is not None:
                assert s == pytest.approx(1.0 / k, rel=1e-9)


def test_robust_command_json_contract_and_values(capsys):
    argv = ["robust", "--order", "4", "--wn", "1", "--zeta", "1", "--eps", "0.2", "--scheme",
            "dob_adrc", "--beta", "2", "--beta-interval", "--margins", "--json"]  # fmt: skip
    assert main(argv) == 0
    import json

    d = json.loads(capsys.readouterr().out)
    for key in ("beta_scale_min", "beta_scale_max", "phase_margin_deg", "crossover_rad_s",
                "delay_margin_s", "gain_margin_lower", "gain_margin_upper"):  # fmt: skip
        assert key in d
    # independent: python-control's margins of the loop and the eigenvalue crossings
    c = design_from_paper("dob_adrc", 4, 2.0, wn=1.0, zeta=1.0, eps=0.2)
    gm, pm, wgc = _pc(loop_gain(c))
    assert d["phase_margin_deg"] == pytest.approx(min(pm), rel=1e-7)
    assert d["gain_margin_lower"] == pytest.approx(max(g for g in gm if g < 1), rel=1e-7)
    assert _chain_loop_abscissa("dob_adrc", 4, "observer", d["beta_scale_max"] * (1 + 1e-6)) > 0
    assert _chain_loop_abscissa("dob_adrc", 4, "observer", d["beta_scale_max"] * (1 - 1e-6)) < 0
    # an unbounded end is null: ROESO-ADRC n = 1 is stable for every larger beta scale
    argv = ["robust", "--order", "1", "--wn", "1", "--zeta", "1", "--eps", "0.2", "--scheme",
            "roeso_adrc", "--beta-interval", "--json"]  # fmt: skip
    assert main(argv) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["beta_scale_max"] is None and d["beta_scale_min"] is None


@pytest.mark.parametrize(
    ("extra", "msg"),
    [
        ([], "needs --scheme"),
        (["--scheme", "dob_adrc", "--order", "2", "--delay"], "--delay acts on --sample-time"),
        (["--scheme", "dob_adrc", "--order", "2", "--sample-time", "-1"], "must be > 0"),
        (["--scheme", "pid", "--order", "2", "--kp", "-1", "--kd", "1", "--tf", "0.1"], "unstable"),
    ],
)
def test_robust_bad_input_is_one_line(capsys, extra, msg):
    tuning = [] if "--kp" in extra else ["--wn", "1", "--zeta", "1", "--eps", "0.2"]
    assert main(["robust", *tuning, *extra]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and msg in err[0], err


def test_plant_intervals_bracket_a_stability_change_of_the_linearised_crane(capsys):
    # reference: the spectral abscissa of the linearised loop (stability.py) just inside and
    # outside each end; and the known limit (docs/guide/limits.rst): L1 + 10 % destabilises DOB+ADRC
    import json

    from dobadrc.experiments.crane import CraneScenario
    from dobadrc.loop import build, spectral_abscissa
    from dobadrc.studies import SweepPoint, point_scenario

    assert main(["robust", "--crane", "--scheme", "dob_adrc", "--param-interval", "L1",
                 "--json"]) == 0  # fmt: skip
    d = json.loads(capsys.readouterr().out)
    r = d["param_intervals"]["L1"]
    assert r["nominal"] == 2.0 and r["scale_min"] < 1 < r["scale_max"] < 1.1
    sc = CraneScenario().to_scenario("dob_adrc")

    def a(scale):
        point = SweepPoint(None, 1.0, {"L1": 2.0 * scale})
        return spectral_abscissa(build(point_scenario(sc, point)))

    # 1e-4 relative: the finite-difference Jacobian's abscissa is noisy at ~1e-4 1/s, and
    # its slope is ~10 1/s per unit scale here, so ends are resolved to ~1e-5 (measured)
    for end, inward in ((r["scale_min"], 1 + 1e-4), (r["scale_max"], 1 - 1e-4)):
        assert a(end * inward) < 0 and not a(end / inward) < 0
    hi = d["beta_scale_max"]
    assert spectral_abscissa(build(sc.with_channels(beta_scale=hi * (1 - 1e-4)))) < 0
    assert spectral_abscissa(build(sc.with_channels(beta_scale=hi * (1 + 1e-4)))) > 0
    # one loop's gain margin with the other closed: scale only y2's controller gain
    y2 = d["channel_intervals"]["y2"]
    k = y2["gain_margin_lower"]
    assert k == pytest.approx(1 / y2["beta_scale_max"], rel=1e-15)

    def only_y2(scale):
        y1c, y2c = sc.channels
        return spectral_abscissa(build(sc.replace(channels=(y1c, y2c.replace(beta_scale=scale)))))

    # here the abscissa crosses slowly (0.7 1/s per unit scale) under ~1e-3 1/s of
    # finite-difference noise (measured), so this end is resolved to ~1e-3 relative only
    top = y2["beta_scale_max"]
    assert only_y2(top * (1 - 5e-3)) < 0 < only_y2(top * (1 + 5e-3))


def test_plant_loop_margins_of_the_linearised_crane():
    # references: the linearised loop itself (its eigenvalues at k = 1), the one-channel
    # beta-scale scan of simulation.robust (independent of the rank-one factorisation), and
    # python-control's stability_margins on the loop gain found
    from dobadrc import plant_loop_gain
    from dobadrc.experiments.crane import CraneScenario
    from dobadrc.loop import build, linearised_loop
    from dobadrc.studies import beta_scale_interval

    sc = CraneScenario().to_scenario("dob_adrc")
    J, _ = linearised_loop(build(sc))
    for ch in ("y1", "y2"):
        L = plant_loop_gain(sc, ch)
        A1 = L.closed(1.0)  # the loop gain closed at k = 1 is the linearised loop again
        # measured 1.3e-21 and 2.1e-20: the loop is assembled from the plant's Jacobian and
        # the controllers' matrices (simulation.stability), so it is affine in k to rounding
        assert np.max(np.abs(A1 - J)) <= 1e-15 * np.max(np.abs(J))
        a = lambda X: np.max(np.linalg.eigvals(X).real)  # noqa: E731
        assert a(A1) == pytest.approx(a(J), rel=1e-9)  # measured 1.0e-12, 8.5e-11
        m = loop_margins(L)
        scan = beta_scale_interval(sc, ch)  # measured agreement 6.8e-12, 6.7e-12
        assert m.gain_margin_lower == pytest.approx(scan["gain_margin_lower"], rel=1e-9)
        assert (m.gain_margin_upper is None) == (scan["gain_margin_upper"] is None)
        gm, pm, wgc = _pc(L)
        i = int(np.argmin(pm))
        assert m.phase_margin_deg == pytest.approx(pm[i], rel=1e-6)
        assert m.crossover_rad_s == pytest.approx(wgc[i], rel=1e-6)


def test_sampled_plant_loop_margins_match_the_one_channel_scan():
    # the crane's sampled loops (2 ms, Tustin): L_c(z) closed at k = 1 is the loop's transition
    # matrix (measured 7e-22 relative), and both gain margins equal the one-channel beta scan
    # (measured 5e-11 relative: the sampled linearisation is smooth in the gain)
    from dobadrc import plant_loop_gain
    from dobadrc.experiments.crane import CraneScenario
    from dobadrc.loop import build, linearised_loop
    from dobadrc.studies import beta_scale_interval

    sc = CraneScenario(sample_time=2e-3).to_scenario("dob_adrc")
    A, Ts = linearised_loop(build(sc))
    assert Ts == 2e-3
    L = plant_loop_gain(sc, "y2")
    assert L.Ts == 2e-3 and np.max(np.abs(L.closed(1.0) - A)) <= 1e-12 * np.max(np.abs(A))
    m = loop_margins(L)
    scan = beta_scale_interval(sc, "y2")
    assert m.gain_margin_lower == pytest.approx(scan["gain_margin_lower"], rel=1e-8)
    assert m.gain_margin_upper == pytest.approx(scan["gain_margin_upper"], rel=1e-8)
