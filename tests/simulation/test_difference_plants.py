"""Nonlinear discrete-time plants (``Plant.from_difference``), closed at their rate.

Independent reference: the loop written out here, sample by sample, with the public
:class:`~dobadrc.DiscreteController` objects and the plant's map in numpy: the controllers
read ``e_k = y_k - r(t_k)``, the held input ``ff r^(n)(t_k) + u_k`` (with the disturbance
at ``t_k``) drives ``x_{k+1} = f(t_k, x_k, u_k)``, and ``ISE = Ts sum_k e_k^2``.
"""

import numpy as np
import pytest

from dobadrc import (
    Channel,
    DiscreteController,
    Plant,
    RestToRest,
    Scenario,
    StepDisturbance,
    run_sweep,
    simulate,
)
from dobadrc.config import scenario_from_config
from dobadrc.loop import build
from dobadrc.studies import grid_points

TS = 0.05


def pend_map(t, x, u, p):  # an explicit-Euler pendulum: a plant defined in discrete time
    return np.array([x[0] + 0.05 * x[1],
                     x[1] + 0.05 * (p[1] * u[0] - p[0] * np.sin(x[0]) + u[1])])  # fmt: skip


def pend_out(t, x, u, p):
    return np.array([x[0]])


def _scenario(scheme="dob_adrc", **plant_kw):
    pl = Plant.from_difference(pend_map, pend_out, sample_time=TS, states=["q", "w"],
                               inputs=["u", "d"], outputs=["q"],
                               params={"a": 2.0, "b": 1.5}, **plant_kw)  # fmt: skip
    ch = Channel(output=0, input=0, order=2, scheme=scheme, beta=1.5, tuning=(2.0, 1.0, 0.3),
                 reference=RestToRest(0.0, 1.0, t0=0.0, tf=3.0), name="q")  # fmt: skip
    return Scenario(pl, [ch], [StepDisturbance(1, 0.5, 5.0)], t_final=10.0)


def _by_hand(sc):
    st = build(sc)
    ctrl = DiscreteController(st.discrete[0])
    ch, p = sc.channels[0], sc.plant_params()
    x = sc.initial_state().copy()
    n = round(sc.t_final / TS)
    ise, xs = 0.0, []
    for k in range(n):
        t = k * TS
        r, _, rn = ch.reference(t, 2)
        e = x[0] - r
        xs.append(x.copy())
        ctrl.step(e)
        u = np.array([st.run.ff[0] * rn + ctrl.u_prev, 0.5 if t >= 5.0 else 0.0])
        x = pend_map(t, x, u, p)
        ise += TS * e * e
    return x, ise, np.array(xs)


@pytest.mark.parametrize("scheme", ["roeso_adrc", "dob_adrc"])
def test_a_difference_plant_is_the_loop_written_out(scheme):
    sc = _scenario(scheme)
    x_end, ise, xs = _by_hand(sc)
    for engine in ("fast", "reference"):
        res = simulate(sc, engine)
        assert res.completed and res.engine == engine
        assert res.ISE(0) == pytest.approx(ise, rel=1e-12), engine
        np.testing.assert_allclose(res.final_state[:2], x_end, rtol=0, atol=1e-12)
        sig = res.signals()
        at = np.round(sig["t"] / TS, 9) % 1 == 0  # the recorded samples at t_k
        np.testing.assert_allclose(sig["q"][at][: len(xs)], xs[:, 0], rtol=0, atol=1e-12)
    assert res.stable and res.tracked


def test_a_difference_plant_in_a_sweep_and_a_config(tmp_path):
    sc = _scenario()
    rows = run_sweep(sc, grid_points(["dob_adrc"], [0.8, 1.0], {}, plant=sc.plant),
                     progress=False)  # fmt: skip
    assert rows[1]["ISE_q"] == simulate(sc).ISE(0)  # the batch member is the run alone
    (tmp_path / "pend.py").write_text(
        "import numpy as np\n\n"
        "def f(t, x, u, p):\n"
        "    return np.array([x[0] + 0.05 * x[1],\n"
        "                     x[1] + 0.05 * (p[1] * u[0] - p[0] * np.sin(x[0]) + u[1])])\n\n"
        "def h(t, x, u, p):\n"
        "    return np.array([x[0]])\n"
    )
    data = {"t_final": 10.0,
            "plant": {"kind": "python", "file": "pend.py", "rhs": "f", "output": "h",
                      "sample_time": TS, "states": ["q", "w"], "inputs": ["u", "d"],
                      "params": {"a": 2.0, "b": 1.5}},
            "channel": [{"name": "q", "order": 2, "beta": 1.5, "wn": 2.0, "zeta": 1.0,
                         "eps": 0.3, "reference": {"final": 1.0, "t0": 0.0, "tf": 3.0}}],
            "disturbance": [{"kind": "step", "input": 1, "amplitude": 0.5,
                             "time": 5.0}]}  # fmt: skip
    from_file = scenario_from_config(data, str(tmp_path))
    assert from_file.plant.discrete and from_file.sample_time == TS
    assert simulate(from_file).ISE(0) == pytest.approx(simulate(sc).ISE(0), rel=1e-13)


def test_a_difference_plant_refuses_another_rate():
    sc = _scenario()
    with pytest.raises(ValueError, match="closed at its rate"):
        sc.replace(channels=(sc.channels[0].replace(sample_time=0.01),))
    with pytest.raises(ValueError, match="whole number"):
        sc.replace(t_final=10.01)


def test_the_two_tank_example_against_the_continuous_process_sampled(monkeypatch):
    """The gallery's two tanks: the engine on the plant's map against scipy's DOP853 on the
    continuous tank equations (rtol 1e-12) with the input held over each sample, the
    controllers stepped by the public DiscreteController objects, the limit on the total
    input applied as the engine does (sample_bounds): ISE to 1e-6 relative."""
    import runpy
    from pathlib import Path

    from scipy.integrate import solve_ivp

    from dobadrc.design.discrete import sample_bounds

    monkeypatch.setenv("MPLBACKEND", "Agg")
    ex = runpy.run_path(str(Path(__file__).parents[2] / "examples" / "plot_14_discrete_tanks.py"))
    p = np.array(list(ex["params"].values()))
    A1, A2, a1, a2, k = p
    g = ex["G"]

    def flow(t, x, u):
        q1 = a1 * np.sqrt(2 * g * max(x[0], 0.0))
        q2 = a2 * np.sqrt(2 * g * max(x[1], 0.0))
        return [(k * u[0] + u[1] - q1) / A1, (q1 - q2) / A2]

    for scheme, res in ex["results"].items():
        sc = res.scenario
        st = build(sc)
        ch = sc.channels[0]
        dc = DiscreteController(st.discrete[0])
        x, ise, prev = np.array([0.2, 0.2]), 0.0, 0.0
        Ts = sc.sample_time
        for kk in range(round(sc.t_final / Ts)):
            t = kk * Ts
            r, _, rn = ch.reference(t, 2)
            e = x[1] - r
            ff = st.run.ff[0] * rn
            lo, hi = sample_bounds(*ch.limits, np.inf, Ts, prev, ff)
            dc.step(e, u_min=lo, u_max=hi)
            prev = ff + dc.u_prev
            u = np.array([prev, -2e-4 if t >= 150.0 else 0.0])
            x = solve_ivp(flow, (t, t + Ts), x, args=(u,), method="DOP853", rtol=1e-12,
                          atol=1e-14).y[:, -1]  # fmt: skip
            ise += Ts * e * e
        assert res.ISE(0) == pytest.approx(ise, rel=1e-6), scheme
    assert ex["results"]["dob_adrc"].ISE(0) < ex["results"]["roeso_adrc"].ISE(0) / 3
