"""Channel groups: MIMO loops decoupled through ``B_hat`` (:mod:`dobadrc.loop._groups`).

Independent references: on a plant whose inputs are already decoupled, the SISO channels
(the group must be them bit for bit); on a coupled double integrator ``y'' = B u + B d``,
each output's own chain ``y_i'' = beta_i u + xi_i`` run alone with the disturbance ``xi =
B d`` it sees (decoupling makes them the same loop, to the integrator's tolerance).
"""

import numpy as np
import pytest

from dobadrc import Channel, Plant, RestToRest, Scenario, StepDisturbance, chain, simulate
from dobadrc.config import scenario_from_config
from dobadrc.loop import ChannelGroup, SolverSettings

A = np.array([[0, 1, 0, 0], [0, 0, 0, 0], [0, 0, 0, 1], [0, 0, 0, 0.0]])
C = np.array([[1.0, 0, 0, 0], [0, 0, 1, 0]])
B = np.array([[2.0, 0.8], [-0.5, 1.5]])
SOLVER = SolverSettings(rtol=1e-10, atol=1e-12)


def _plant(Bu):
    Bfull = np.zeros((4, 2))
    Bfull[1], Bfull[3] = Bu
    return Plant.from_lti((A, Bfull, C, np.zeros((2, 2))))


def _channels(b1, b2, scheme="dob_adrc"):
    return [Channel(output=k, input=k, order=2, scheme=scheme, beta=b, tuning=(3.0, 1.0, 0.2),
                    reference=RestToRest(0.0, r, t0=0.0, tf=2.0), name=f"y{k + 1}")
            for k, (b, r) in enumerate(((b1, 1.0), (b2, -1.0)))]  # fmt: skip


@pytest.mark.parametrize("scheme", ["roeso_adrc", "dob_adrc", "leso_adrc"])
def test_a_group_on_decoupled_inputs_is_the_siso_channels_bit_for_bit(scheme):
    pl = _plant(np.diag([2.0, 1.5]))
    dist = [StepDisturbance(0, 0.3, 3.0)]
    siso = simulate(Scenario(pl, _channels(2.0, 1.5, scheme), dist, t_final=6.0, solver=SOLVER))
    grp = (ChannelGroup(("y1", "y2"), np.diag([2.0, 1.5])),)
    group = simulate(Scenario(pl, _channels(2.0, 1.5, scheme), dist, t_final=6.0, solver=SOLVER,
                              groups=grp))  # fmt: skip
    assert np.array_equal(siso.states, group.states) and siso.n_rhs == group.n_rhs
    assert siso.ISE(0) == group.ISE(0) > 0


def test_a_coupled_plant_decoupled_is_each_output_alone():
    pl = _plant(B)
    d = 0.3
    dist = [StepDisturbance(0, d, 3.0)]
    coupled = simulate(Scenario(pl, _channels(1.0, 1.0), dist, t_final=6.0, solver=SOLVER,
                                groups=(ChannelGroup(("y1", "y2"), B),)))  # fmt: skip
    assert coupled.stable
    for k in range(2):
        ch = _channels(1.0, 1.0)[k].replace(output=0, input=0)
        alone = simulate(Scenario(chain(2, beta=1.0), [ch], [StepDisturbance(1, B[k, 0] * d, 3.0)],
                                  t_final=6.0, solver=SOLVER))  # fmt: skip
        assert coupled.ISE(k) == pytest.approx(alone.ISE(0), rel=1e-7), k
        assert coupled.ISE(k) > 0
    # without the group, the same channels fight the coupling: 8.5x the error (measured)
    plain = simulate(Scenario(pl, _channels(2.0, 1.5), dist, t_final=6.0, solver=SOLVER))
    assert plain.ISE(0) > 5 * coupled.ISE(0)


def test_group_refusals_and_the_config_form():
    with pytest.raises(ValueError, match="singular"):
        ChannelGroup(("y1", "y2"), [[1.0, 2.0], [2.0, 4.0]])
    pl = _plant(B)
    with pytest.raises(ValueError, match="not a channel"):
        Scenario(pl, _channels(1.0, 1.0), groups=(ChannelGroup(("y1", "q"), B),))
    lim = [ch.replace(sample_time=0.01, limit=5.0) for ch in _channels(1.0, 1.0)]
    with pytest.raises(ValueError, match="limits"):
        Scenario(pl, lim, groups=(ChannelGroup(("y1", "y2"), B),))
    data = {"t_final": 6.0,
            "plant": {"kind": "lti", "A": A.tolist(), "B": [[0, 0], B[0].tolist(), [0, 0],
                                                            B[1].tolist()], "C": C.tolist()},
            "channel": [{"name": f"y{k + 1}", "output": k, "input": k, "order": 2, "beta": 1.0,
                         "wn": 3.0, "zeta": 1.0, "eps": 0.2,
                         "reference": {"final": r, "t0": 0.0, "tf": 2.0}}
                        for k, r in enumerate((1.0, -1.0))],
            "group": [{"channels": ["y1", "y2"], "B_hat": B.tolist()}],
            "solver": {"rtol": 1e-10, "atol": 1e-12}}  # fmt: skip
    sc = scenario_from_config(data)
    assert len(sc.groups) == 1 and np.array_equal(sc.groups[0].B_hat, B)
    (g,) = simulate(sc, record=False).summary()["groups"]
    assert g["channels"] == ["y1", "y2"]
    fro2, det = float(np.sum(B**2)), float(np.linalg.det(B))  # 2 x 2: s_min^2 by hand
    s_min = np.sqrt((fro2 - np.sqrt(fro2**2 - 4 * det**2)) / 2)
    assert g["B_hat_min_singular_value"] == pytest.approx(s_min, rel=1e-12)
    data["group"][0]["B_hat"] = [[1.0, 2.0], [2.0, 4.0]]
    with pytest.raises(ValueError, match=r"group\[0\].*singular"):
        scenario_from_config(data)


def test_each_loop_of_a_group_has_the_margins_of_its_own_chain():
    """Broken at one plant input with the other loop closed, a decoupled loop is its own
    chain's: the margins of the loop on the plant (the engine's linearisation through the
    mixing) equal those of the controller on ``1/s^2`` (the nominal-chain loop gain)."""
    from dobadrc import loop_gain, loop_margins, plant_loop_margins
    from dobadrc.design import design_from_paper

    sc = Scenario(_plant(B), _channels(1.0, 1.0), [], t_final=6.0, solver=SOLVER,
                  groups=(ChannelGroup(("y1", "y2"), B),))  # fmt: skip
    want = loop_margins(loop_gain(design_from_paper("dob_adrc", 2, 1.0, wn=3.0, zeta=1.0,
                                                    eps=0.2)))  # fmt: skip
    for name in ("y1", "y2"):
        got = plant_loop_margins(sc, name)
        assert got.phase_margin_deg == pytest.approx(want.phase_margin_deg, rel=1e-8)
        assert got.crossover_rad_s == pytest.approx(want.crossover_rad_s, rel=1e-8)
        assert got.disk_margin == pytest.approx(want.disk_margin, rel=1e-8)
