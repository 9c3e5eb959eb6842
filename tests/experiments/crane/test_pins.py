"""Every crane number of the first release, unchanged on the generic engine.

Source of every reference number: ``tests/data/crane_pins_pre_redesign.json``, written by
``tests/data/make_pins_pre_redesign.py`` with the pre-redesign engine (commit abb18ef, the
crane-specific kernel), before the generic engine replaced it.  That release injected the
disturbances into the motor voltages by default, so its default runs are pinned here as
``disturbance = "voltage"``.  ISEs must agree to 1e-9 relative (they agree bit for bit:
the integrator's step sequence is identical, ``n_rhs`` is pinned exactly).
"""

import json
import pathlib

import numpy as np
import pytest

from dobadrc.experiments.crane import CraneScenario, simulate_crane
from dobadrc.experiments.crane.reproduce import crane_sweep
from dobadrc.simulation import SweepPoint, grid_points

PINS = json.loads(
    (pathlib.Path(__file__).parents[2] / "data" / "crane_pins_pre_redesign.json").read_text()
)
SCHEMES = ("roeso_adrc", "dob_adrc")


def _spec_xi(t):
    w = np.exp(-(np.sin(0.2 * t) ** 2)) * np.sin(4 * t) * np.cos(t)
    st = (t >= 5.0).astype(float)
    return np.vstack([10 * w + 5 * st, w + 0.5 * st])


def _kind(status):
    """The status without its parenthesis (the bounds are now named by the plant)."""
    return status.split(" (")[0]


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
    assert _kind(r.status) == _kind(pin["status"])
    assert r.t_end == pytest.approx(pin["t_end"], rel=1e-12)
    assert r.n_rhs == pin["n_rhs"]
    assert r.ISE("y1") == pytest.approx(pin["ISE_y1"], rel=1e-9)
    assert r.ISE("y2") == pytest.approx(pin["ISE_y2"], rel=1e-9)
    # continuous loops: the same Jacobian; sampled ones take the output rows by central
    # differences of h (the first release used the rows themselves): 1e-7
    rel = 1e-9 if sc.sample_time is None else 1e-7
    a, b = r.spectral_abscissa, pin["spectral_abscissa"]
    assert a == pytest.approx(b, rel=rel, abs=1e-12) or (np.isinf(a) and np.isinf(b))
    assert r.stable == pin["stable"]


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
        for k in ("ISE_y1", "ISE_y2", "spectral_abscissa"):
            assert row[k] == pytest.approx(pin[k], rel=1e-9), (k, row)
        assert row["stable"] == pin["stable"] and _kind(row["status"]) == _kind(pin["status"])


def test_monte_carlo_sample_unchanged():
    pins = PINS["monte_carlo_seed3_n8"]
    pts = [SweepPoint(p["scheme"], p["beta_scale"], p["crane"], p["sample"]) for p in pins]
    rows = crane_sweep(CraneScenario(disturbance="voltage"), pts, progress=False)
    for row, pin in zip(rows, pins, strict=True):
        assert _kind(row["status"]) == _kind(pin["status"]) and row["stable"] == pin["stable"]
        for k in ("ISE_y1", "ISE_y2"):
            assert row[k] == pytest.approx(pin[k], rel=1e-9), (k, row)


def test_sampled_study_and_instability_onsets_unchanged():
    from dobadrc.experiments.crane.sampled_study import sampled_study

    st = sampled_study(CraneScenario(disturbance="voltage"))
    pin = PINS["sampled_study"]
    for a, b in zip(st["rows"], pin["rows"], strict=True):
        assert (a["method"], a["scheme"], a["sample_time"]) == (
            b["method"],
            b["scheme"],
            b["sample_time"],
        )
        assert a["stable"] == b["stable"]
        for k in ("ISE_y1", "ISE_y2"):
            assert a[k] == pytest.approx(b[k], rel=1e-9)
    for m, per in pin["first_unstable"].items():
        for s, ts in per.items():
            got = st["first_unstable"][m][s]
            assert (got is None and ts is None) or got == pytest.approx(ts, rel=1e-6)
