"""Every crane number of the first release, pinned.

Sources: ``tests/data/crane_pins_pre_redesign.json``, written by
``tests/data/make_pins_pre_redesign.py`` with the pre-redesign engine (commit abb18ef, the
crane-specific kernel); the generic engine reproduced it bit for bit.  That release injected
the disturbances into the motor voltages by default, so its default runs are pinned here as
``disturbance = "voltage"``.  Then the integrator was fixed to take the left limit at a
break (a stage at a segment's end is evaluated one ulp before it): the fix removed rejected
steps at the step disturbances and moved the ISEs by at most 4.1e-6 relative, towards the
reference engine at rtol 1e-11 (see ``test_fix_moved_the_numbers_towards_the_reference``).
``tests/data/crane_pins.json`` (``tests/data/make_crane_pins.py``) pins today's numbers:
ISEs to 1e-9 relative, ``n_rhs`` exactly, on the platform that made the file (an AMD EPYC);
elsewhere within the measured cross-platform bounds of ``tests/pins.py``
(``crane_pins_intel.json``, the same code's numbers on an Intel Xeon with AVX-512, shows
them); ``test_today_within_the_fix_of_the_first_release`` bounds the distance to the first
release's file.
"""

import json
import pathlib

import numpy as np
import pytest

from dobadrc.experiments.crane import CraneScenario, crane_sweep, simulate_crane
from dobadrc.studies import SweepPoint, grid_points
from tests import pins as P

DATA = pathlib.Path(__file__).parents[2] / "data"
OLD = json.loads((DATA / "crane_pins_pre_redesign.json").read_text())
PINS = P.load("crane_pins.json")
INTEL = P.load("crane_pins_intel.json")
#: measured: the left-limit fix moved the first release's ISEs by at most 4.06e-6
FIX_REL = 5e-6
SCHEMES = ("roeso_adrc", "dob_adrc")


def _spec_xi(t):
    w = np.exp(-(np.sin(0.2 * t) ** 2)) * np.sin(4 * t) * np.cos(t)
    st = (t >= 5.0).astype(float)
    return np.vstack([10 * w + 5 * st, w + 0.5 * st])


_kind = P.kind


def _scenario(pin):
    kw = {k: tuple(v) if isinstance(v, list) else v for k, v in pin["scenario"].items()}
    kw.setdefault("disturbance", "voltage")  # the first release's default
    if kw.get("waveform") == "function":
        kw["disturbance_function"] = _spec_xi
    return CraneScenario(**kw)


@pytest.mark.parametrize("key", sorted(PINS["runs"]))
def test_run_unchanged(key):
    pin = PINS["runs"][key]
    sc = _scenario(pin)
    crane = sc.crane.replace(**pin["crane"]) if "crane" in pin else None
    r = simulate_crane(sc, pin["scheme"], record=False, crane=crane)
    got = {"status": r.status, "stable": r.stable, "t_end": r.t_end, "n_rhs": r.n_rhs,
           "ISE_y1": r.ISE("y1"), "ISE_y2": r.ISE("y2"),
           "spectral_abscissa": r.spectral_abscissa}  # fmt: skip
    P.check(got, pin, PINS["exact"], key, sampled=sc.sample_time is not None)


@pytest.mark.parametrize("mode", ["voltage", "force"])
def test_sweeps_unchanged(mode):
    pins = PINS[f"sweep_{mode}"]
    rows = crane_sweep(
        CraneScenario(disturbance=mode),
        grid_points(SCHEMES, np.linspace(0.5, 1.5, 21)),
        progress=False,
    )
    assert len(rows) == len(pins) == 42
    for row, pin in zip(rows, pins, strict=True):
        assert (row["scheme"], row["beta_scale"]) == (pin["scheme"], pin["beta_scale"])
        P.check(row, pin, PINS["exact"], mode)


def test_monte_carlo_sample_unchanged():
    pins = PINS["monte_carlo_seed3_n8"]
    pts = [SweepPoint(p["scheme"], p["beta_scale"], p["crane"], p["sample"]) for p in pins]
    rows = crane_sweep(CraneScenario(disturbance="voltage"), pts, progress=False)
    for row, pin in zip(rows, pins, strict=True):
        P.check(row, pin, PINS["exact"], "monte carlo")


def test_sampled_study_and_instability_onsets_unchanged():
    from dobadrc.experiments.crane import sampled_study

    st = sampled_study(CraneScenario(disturbance="voltage"))
    pin = PINS["sampled_study"]
    for a, b in zip(st["rows"], pin["rows"], strict=True):
        assert (a["method"], a["scheme"], a["sample_time"]) == (
            b["method"],
            b["scheme"],
            b["sample_time"],
        )
        P.check(a, b, PINS["exact"], "sampled study", sampled=True)
    for m, per in pin["first_unstable"].items():
        for s, ts in per.items():
            got = st["first_unstable"][m][s]
            assert (got is None and ts is None) or got == pytest.approx(ts, rel=1e-6)


def _ise_pairs(new, old):
    for key, pin in old["runs"].items():
        yield key, pin, new["runs"][key]
    for part in ("sweep_voltage", "sweep_force", "monte_carlo_seed3_n8"):
        for k, (a, b) in enumerate(zip(old[part], new[part], strict=True)):
            yield f"{part}[{k}]", a, b
    for k, (a, b) in enumerate(
        zip(old["sampled_study"]["rows"], new["sampled_study"]["rows"], strict=True)
    ):
        yield f"sampled_study[{k}]", a, b


def test_today_within_the_fix_of_the_first_release():
    n = 0
    for where, a, b in _ise_pairs(PINS, OLD):
        assert a["stable"] == b["stable"] and _kind(a["status"]) == _kind(b["status"]), where
        if _kind(a["status"]) != "completed":
            continue
        for k in ("ISE_y1", "ISE_y2"):
            assert b[k] == pytest.approx(a[k], rel=FIX_REL), (where, k)
            n += 1
    assert n > 200
    for m, per in OLD["sampled_study"]["first_unstable"].items():
        for s, ts in per.items():
            got = PINS["sampled_study"]["first_unstable"][m][s]
            assert (got is None and ts is None) or got == pytest.approx(ts, rel=1e-6)


def test_fix_moved_the_numbers_towards_the_reference():
    # the run the fix changed most: the default scenario with ROESO-ADRC, whose force step at
    # t = 5 s is a break (tight reference: scipy DOP853 at rtol = atol = 1e-10)
    key = "force/roeso_adrc"
    sc = _scenario(PINS["runs"][key])
    ref = simulate_crane(sc, "roeso_adrc", "reference", record=False, rtol=1e-10, atol=1e-10)
    old = OLD["runs"][key]["ISE_y1"] / ref.ISE("y1") - 1.0
    new = PINS["runs"][key]["ISE_y1"] / ref.ISE("y1") - 1.0
    assert abs(old) > 3e-6  # measured 4.02e-6
    assert abs(new) < 2e-7  # measured 4.6e-8


def test_two_platforms_agree_within_the_cross_platform_bounds():
    # the same code and packages on an Intel Xeon with AVX-512 (crane_pins_intel.json) and on
    # the AMD EPYC that made crane_pins.json: the bounds of tests/pins.py hold between them,
    # and they are not vacuous (the step counts of the two differ in 16 of the 44 runs)
    # (Intel's continuous abscissas are those of the earlier whole-loop difference Jacobian:
    # within its noise, measured 3.4e-4 1/s, of today's assembled ones)
    assert not INTEL["exact"] or not PINS["exact"]
    n_differ = 0
    for where, a, b in _ise_pairs(PINS, INTEL):
        sa, sb = a.get("spectral_abscissa"), b.get("spectral_abscissa")
        b = {k: v for k, v in b.items() if k != "spectral_abscissa"}
        if sa is not None and sb is not None and np.isfinite(sb):
            assert abs(sa - sb) <= 1e-3, where
        P.check(a, b, False, where, sampled="sampled" in where)
        n_differ += "n_rhs" in a and a["n_rhs"] != b["n_rhs"]
    assert n_differ >= 10
    assert PINS["sampled_study"]["first_unstable"] == INTEL["sampled_study"]["first_unstable"]
