"""Response specifications of a run against python-control.

Independent references: ``control.step_info`` (python-control 0.10) on the run's own samples
(the same definitions: the numbers must be equal), and on the step response of the closed
loop assembled here from transfer functions (plant ``beta / s^2``, the controller's
``u = H(s) e``), sampled on the same grid: the simulation and the LTI response agree to one
sample in the times and to 1e-6 in the overshoot.
"""

import control
import numpy as np
import pytest

from dobadrc import Channel, ConstantReference, RestToRest, Scenario, chain, simulate
from dobadrc.design import design_from_paper
from dobadrc.loop import SolverSettings
from dobadrc.simulation import response_specs

DT = 1e-3
TUNING = (3.0, 0.5, 0.2)  # zeta 0.5: an overshoot to measure


def _run(scheme, reference, plant_beta=1.0):
    ch = Channel(output=0, input=0, order=2, scheme=scheme, beta=1.0, tuning=TUNING,
                 reference=reference, name="y")  # fmt: skip
    sc = Scenario(chain(2, beta=plant_beta), [ch], [], t_final=8.0,
                  solver=SolverSettings(rtol=1e-10, atol=1e-12, output_dt=DT))  # fmt: skip
    return simulate(sc)


def _closed_loop(scheme):
    c = design_from_paper(scheme, 2, 1.0, wn=TUNING[0], zeta=TUNING[1], eps=TUNING[2])
    H = c.system().close_loop("u", "u_applied").to_control()[0, 0]  # u = H e, e = y - r
    P = control.tf([1.0], [1.0, 0.0, 0.0])
    return -control.feedback(P * H, 1, sign=+1)  # r -> y


@pytest.mark.parametrize("scheme", ["roeso_adrc", "dob_adrc"])
def test_specs_of_a_set_point_step_are_step_infos(scheme):
    res = _run(scheme, ConstantReference(1.0))
    got = res.metrics()["y"]
    sig = res.signals()
    t = sig["t"]
    own = control.step_info(sig["y.y"], timepts=t, final_output=1.0)
    assert got["rise_time_s"] == pytest.approx(own["RiseTime"], abs=1e-12)
    assert got["settling_time_s"] == pytest.approx(own["SettlingTime"], abs=1e-12)
    assert got["overshoot"] == pytest.approx(own["Overshoot"] / 100, abs=1e-12)
    assert got["overshoot"] > 0.05  # the case is not trivial
    lti = control.step_info(control.step_response(_closed_loop(scheme), t).outputs, timepts=t,
                            final_output=1.0)  # fmt: skip
    assert got["rise_time_s"] == pytest.approx(lti["RiseTime"], abs=1.01 * DT)
    assert got["settling_time_s"] == pytest.approx(lti["SettlingTime"], abs=1.01 * DT)
    assert got["overshoot"] == pytest.approx(lti["Overshoot"] / 100, abs=1e-6)
    assert got["steady_state_error"] == pytest.approx(sig["y.e"][-1])
    assert got["input_total_variation"] == pytest.approx(np.abs(np.diff(sig["y.input"])).sum())
    summary = res.summary()["channels"]["y"]
    assert summary["overshoot"] == got["overshoot"]


def test_settling_is_counted_from_the_end_of_a_moving_reference():
    # the plant's gain 2x the design's: the feedforward overshoots and the loop settles later
    res = _run("dob_adrc", RestToRest(0.0, 1.0, t0=0.2, tf=0.6), plant_beta=2.0)
    sig = res.signals()
    got = res.metrics()["y"]
    t, y = sig["t"], sig["y.y"]
    outside = np.flatnonzero(np.abs(y - 1.0) >= 0.02)  # brute force, written here
    assert t[outside[-1] + 1] > 0.6 + 0.1
    assert got["settling_time_s"] == pytest.approx(t[outside[-1] + 1] - 0.6, abs=1e-12)


def test_no_move_no_step_specs():
    t = np.linspace(0.0, 1.0, 101)
    s = response_specs(t, 0.01 * np.sin(9 * t), np.zeros_like(t), u=np.cos(t))
    assert (s["overshoot"], s["rise_time_s"], s["settling_time_s"]) == (None, None, None)
    assert s["steady_state_error"] == pytest.approx(0.01 * np.sin(9.0))
    # an output that never enters the band has no settling time
    s = response_specs(t, 0.5 * t, np.ones_like(t), u=t)
    assert s["settling_time_s"] is None and s["overshoot"] == 0.0


def test_sweep_rows_carry_the_specs_of_the_same_run_alone():
    """Identity between two forms of one run: the batch kernel's row and ``simulate`` of the
    same point (whose specs the step_info test above checks); a run that leaves its bounds
    has none (a partial response has no settling time), and ``specs=False`` drops them."""
    import dataclasses

    from dobadrc.simulation import SPEC_NAMES
    from dobadrc.studies import grid_points, run_sweep
    from dobadrc.studies._sweep import point_scenario

    plant = dataclasses.replace(chain(2, beta=1.0), bounds=np.array([5.0, 1e3]))
    ch = Channel(output=0, input=0, order=2, scheme="dob_adrc", beta=1.0, tuning=TUNING,
                 reference=ConstantReference(1.0), name="y")  # fmt: skip
    sc = Scenario(plant, [ch], [], t_final=8.0,
                  solver=SolverSettings(rtol=1e-10, atol=1e-12, output_dt=DT))  # fmt: skip
    pts = grid_points(["dob_adrc"], np.array([0.7, 1.0]), {"beta": np.array([-1.0, 1.0])},
                      plant=plant)  # fmt: skip
    rows = run_sweep(sc, pts, progress=False)
    assert [r["status"] == "completed" for r in rows] == [False, False, True, True]
    for p, row in zip(pts, rows, strict=True):
        alone = simulate(point_scenario(sc, p))
        want = alone.metrics()["y"] if alone.completed else dict.fromkeys(SPEC_NAMES)
        for spec in SPEC_NAMES:
            assert row[f"{spec}_y"] == want[spec], (p, spec)
        assert row["tracked"] == alone.tracked
    done = rows[-1]
    assert done["peak_input_y"] == np.max(np.abs(simulate(point_scenario(sc, pts[-1]))
                                                 .signals()["y.input"]))  # fmt: skip
    assert done["overshoot_y"] > 0.05 and done["settling_time_s_y"] > 0
    lean = run_sweep(sc, pts[-1:], progress=False, specs=False)[0]
    assert not any(k.endswith("_y") and not k.startswith("ISE") for k in lean)
    assert lean["ISE_y"] == done["ISE_y"]
