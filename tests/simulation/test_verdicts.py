"""Verdicts of completed runs (issue 19): ``stable`` must say what an independent
linear analysis says, for continuous and sampled loops and through the CLI's summaries.

Reference: python-control.  On the LTI chain ``y'' = b u`` the closed loop is linear, so
its poles are those of the plant ``P(s) = b / s^2`` with the controller ``u = H(s) e``,
``e = y - r`` (``controller.e_to_u()``, the sign the loop applies): positive feedback,
``control.feedback(P, H, sign=+1)``; sampled: ``P`` discretised by ZOH and the discrete
controller's ``e -> u`` (``u_applied = u``) in the same positive loop."""

from __future__ import annotations

import json

import control
import numpy as np
import pytest

from dobadrc.cli import main
from dobadrc.config import scenario_from_config
from dobadrc.design import design_from_paper, discretize_controller
from dobadrc.experiments.crane import CraneScenario, simulate_crane
from dobadrc.simulation import simulate

B = 20.0
SCALES = [0.05, 0.2, 1.0, 2.0, 4.0, 8.0, 16.0, 30.0]


def _config(scheme, scale, ts=None, t_final=1.0):
    # 1 s: short enough that the unstable loops complete (the verdict, not a blow-up)
    ref = {"kind": "bezier", "initial": 0.0, "final": 1.0, "t0": 0.2, "tf": 1.0}
    ch = {"name": "y", "order": 2, "scheme": scheme, "beta": B, "wn": 6.0, "zeta": 1.0,
          "eps": 0.2, "beta_scale": scale, "reference": ref}  # fmt: skip
    if ts is not None:
        ch.update(sample_time=ts, discretization="zoh")
    return {"t_final": t_final, "plant": {"kind": "chain", "order": 2, "params": {"beta": B}},
            "channel": [ch], "solver": {"rtol": 1e-8, "atol": 1e-10}}  # fmt: skip


def _reference_stable(scheme, scale, ts=None):
    c = design_from_paper(scheme, 2, scale * B, wn=6.0, zeta=1.0, eps=0.2, eps_on="observer")
    P = control.tf([B], [1, 0, 0])
    if ts is None:
        h = c.e_to_u()
        H = control.tf(h.num, h.den)
        return bool(np.all(np.real(control.poles(control.feedback(P, H, sign=1))) < 0))
    d = discretize_controller(c, ts, "zoh")
    # e -> u with u_applied = u: close the controller's own input loop (x' = ... + Gam_u u)
    k = 1.0 / (1.0 - d.D[0, 1])
    A = d.Phi + k * np.outer(d.Gamma[:, 1], d.C[0])
    Bm = (d.Gamma[:, 0] + k * d.Gamma[:, 1] * d.D[0, 0])[:, None]
    Hd = control.ss(A, Bm, k * d.C[:1], [[k * d.D[0, 0]]], ts)
    Pd = control.c2d(P, ts, "zoh")
    return bool(np.all(np.abs(control.poles(control.feedback(Pd, Hd, sign=1))) < 1))


@pytest.mark.parametrize("scheme", ["roeso_adrc", "dob_adrc", "leso_adrc"])
@pytest.mark.parametrize("ts", [None, 0.02])
def test_verdict_matches_python_control(scheme, ts):
    seen = set()
    for s in SCALES:
        expected = _reference_stable(scheme, s, ts)
        r = simulate(scenario_from_config(_config(scheme, s, ts)), record=False)
        assert r.stable == expected, (scheme, s, ts, r.status, r.spectral_abscissa)
        if r.completed:
            seen.add(expected)
    # the scan holds completed runs of both verdicts: the test can fail either way
    assert seen == {True, False}, seen


def test_crane_verdicts_zoh_unstable_tustin_stable_at_1ms():
    # docs/guide/sampled.rst table (voltage variant): ZOH DOB+ADRC unstable from 0.71 ms,
    # tustin stable to ~9.7 ms; the 1 ms ZOH run completes (12 s) yet is unstable
    zoh = simulate_crane(CraneScenario(disturbance="voltage", sample_time=1e-3,
                                       discretization="zoh"), "dob_adrc", record=False)  # fmt: skip
    tus = simulate_crane(CraneScenario(disturbance="voltage", sample_time=1e-3), "dob_adrc",
                         record=False)  # fmt: skip
    assert tus.completed and tus.stable is True
    assert zoh.stable is False


def test_cli_summaries_carry_the_verdicts(tmp_path, capsys):
    # run: one stable and one unstable completed loop
    for scale in (1.0, 8.0):
        cfg = tmp_path / f"c{scale}.toml"
        c = _config("dob_adrc", scale)
        ch = c["channel"][0]
        ref = ch.pop("reference")
        lines = [f"t_final = {c['t_final']}", "[plant]", 'kind = "chain"', "order = 2",
                 "[plant.params]", f"beta = {B}", "[[channel]]"]  # fmt: skip
        lines += [f"{k} = {json.dumps(v)}" for k, v in ch.items()]
        lines += ["[channel.reference]"] + [f"{k} = {json.dumps(v)}" for k, v in ref.items()]
        cfg.write_text("\n".join(lines) + "\n")
        assert main(["run", str(cfg), "--out", str(tmp_path / f"r{scale}")]) == 0
        summ = json.loads((tmp_path / f"r{scale}" / "summary.json").read_text())
        assert summ["stable"] is _reference_stable("dob_adrc", scale)
    assert {_reference_stable("dob_adrc", s) for s in (1.0, 8.0)} == {True, False}
    # sweep: per_scheme.stable counts exactly the python-control verdicts
    assert main(["sweep", "--config", str(tmp_path / "c1.0.toml"), "--scheme", "dob_adrc",
                 "--beta-scales", "0.5:8:16", "--out", str(tmp_path / "s")]) == 0  # fmt: skip
    summ = json.loads((tmp_path / "s" / "summary.json").read_text())
    expected = [_reference_stable("dob_adrc", s) for s in np.linspace(0.5, 8, 16)]
    assert 0 < sum(expected) < len(expected)
    assert summ["per_scheme"]["dob_adrc"] == {**summ["per_scheme"]["dob_adrc"], "runs": 16,
                                              "stable": sum(expected)}  # fmt: skip
    capsys.readouterr()
