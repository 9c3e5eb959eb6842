"""Sensor noise and quantisation in runs (:mod:`dobadrc.noise`).

Independent references:

* sampled: the input RMS of a long noisy run against the linear prediction
  ``sigma ||C S||_2`` (:func:`dobadrc.analysis.rms_input`, the discrete H2 norm), within
  four standard errors of the estimate, the standard error derived here from the loop's own
  impulse response (a Gaussian sequence of autocovariance ``r_j``: ``Var(mean u^2) = (2/N)
  sum_j r_j^2``);
* continuous: the run's input against python-control's ``forced_response`` of the noise
  transfer ``C S`` driven by the run's own noise signal;
* the quantiser: a dead zone that a brute-force argument fixes (an output within half a step
  of the set point reads as the set point: the loop never moves).
"""

import control
import numpy as np
import pytest

from dobadrc import Channel, ConstantReference, Scenario, chain, simulate
from dobadrc.analysis import rms_input
from dobadrc.analysis._noise import noise_transfers
from dobadrc.config import scenario_from_config
from dobadrc.loop import SolverSettings
from dobadrc.loop._arrays import build
from dobadrc.noise import MeasurementNoise, measured

TUNING = (3.0, 1.0, 0.2)
SIGMA = 0.01


def _scenario(noise, Ts=None, t_final=200.0, x0=None, **solver):
    ch = Channel(output=0, input=0, order=2, scheme="dob_adrc", beta=1.0, tuning=TUNING,
                 reference=ConstantReference(0.0), name="y", sample_time=Ts,
                 noise=noise)  # fmt: skip
    solver.setdefault("output_dt", Ts or 0.01)
    return Scenario(chain(2, beta=1.0, x0=x0), [ch], [], t_final=t_final,
                    solver=SolverSettings(**solver))  # fmt: skip


def test_sampled_noise_input_rms_is_the_linear_prediction():
    Ts = 0.01
    sc = _scenario(MeasurementNoise(std=SIGMA, seed=1), Ts)
    res = simulate(sc, record=False)
    assert res.completed
    u = res.holds[200:, 0, 0]  # from 2 s on: the loop's start-up (time constant ~1 s) left out
    st = build(sc)
    want = rms_input(st.controllers[0], SIGMA, st.discrete[0])
    G = noise_transfers(st.controllers[0], st.discrete[0]).to_input
    g = [G.D]  # impulse response of C S: D, C B, C A B, ...
    x = G.B.copy()
    for _ in range(3000):
        g.append(float(G.C @ x))
        x = G.A @ x
    g = SIGMA * np.array(g)
    r = np.array([g[: g.size - j] @ g[j:] for j in range(g.size)])  # autocovariance r_j
    assert r[0] == pytest.approx(want**2, rel=1e-6)  # the H2 norm two ways
    var_ms = 2.0 / u.size * (r[0] ** 2 + 2 * np.sum(r[1:] ** 2))
    se = np.sqrt(var_ms) / (2 * want)  # standard error of the RMS (delta method)
    got = np.sqrt(np.mean(u**2))
    assert abs(got - want) < 4 * se, (got, want, se)
    assert se / want < 0.02  # the check has teeth: a 2 % error would show
    assert res.ISE(0) > 0  # the noise moved the plant


def test_fast_and_reference_engines_see_the_same_noise():
    for sc in (_scenario(MeasurementNoise(std=SIGMA, quantization=2e-3, seed=2), 0.01, 3.0),
               _scenario(MeasurementNoise(std=SIGMA, bandwidth_hz=5.0), None, 3.0,
                         rtol=1e-10, atol=1e-12)):  # fmt: skip
        fast, ref = simulate(sc), simulate(sc, "reference")
        assert fast.ISE(0) > 0
        assert fast.ISE(0) == pytest.approx(ref.ISE(0), rel=1e-6)
        np.testing.assert_allclose(fast.signals()["y.input"], ref.signals()["y.input"],
                                   rtol=0, atol=1e-6)  # fmt: skip


def test_continuous_noise_input_is_the_noise_transfer_of_its_signal():
    dt = 1e-3
    sc = _scenario(MeasurementNoise(std=SIGMA, bandwidth_hz=5.0, seed=3), None, 20.0,
                   rtol=1e-10, atol=1e-12, output_dt=dt)  # fmt: skip
    res = simulate(sc)
    sig = res.signals()
    t, n, u = sig["t"], sig["y.noise"], sig["y.input"]
    G = noise_transfers(build(sc).controllers[0]).to_input
    lti = control.ss(G.A, G.B[:, None], G.C[None, :], G.D)
    want = control.forced_response(lti, t, n).outputs  # input linear between the samples
    assert np.sqrt(np.mean(u**2)) > 0.1  # the noise drives the input
    assert np.max(np.abs(u - want)) < 2e-3 * np.sqrt(np.mean(u**2))


def test_band_limited_noise_has_the_stated_variance():
    nz = MeasurementNoise(std=2.0, bandwidth_hz=10.0, seed=5)
    kind, knot, q, table = nz.rows(0, None, 1000.0)  # 20,000 knots
    assert knot == pytest.approx(0.05) and q == 0.0
    t = np.arange(0.0, 1000.0, knot / 8)
    v = np.array([measured(0.0, tk, 0, kind, knot, q, table, 0, table.size) for tk in t])
    # the knots themselves are the draws, scaled by sqrt(70/57)
    np.testing.assert_allclose(v[::8], table[: v[::8].size], rtol=0, atol=1e-9)
    # time-averaged variance std^2: the estimate over 20,000 knots has a standard error of
    # about 1.5 % (independent knots, a quadratic form of weight ~1), 5 % is over 3 of them
    assert np.mean(v**2) == pytest.approx(4.0, rel=0.05)


def test_a_quantiser_dead_zone_holds_the_loop_still():
    q = 0.01
    sc = _scenario(MeasurementNoise(quantization=q), 0.01, 2.0, x0=[0.3 * q, 0.0])
    res = simulate(sc)
    assert np.all(res.holds[:, 0, 0] == 0.0)  # the measurement reads 0: nothing to correct
    assert np.all(res.signals()["y.y"] == 0.3 * q)
    free = simulate(_scenario(None, 0.01, 2.0, x0=[0.3 * q, 0.0]))
    assert np.max(np.abs(free.holds[:, 0, 0])) > 1e-3  # without it the loop moves
    assert measured(0.0149, 0.0, 0, 1, 0.01, q, np.zeros(1), 0, 1) == pytest.approx(0.01)
    assert measured(-0.0151, 0.0, 0, 1, 0.01, q, np.zeros(1), 0, 1) == pytest.approx(-0.02)


@pytest.mark.parametrize(
    "noise, Ts, words",
    [
        ({"std": 0.1}, None, "needs bandwidth_hz"),
        ({"std": 0.1, "bandwidth_hz": 5.0, "quantization": 0.1}, None, "sample_time"),
        ({"std": 0.1, "bandwidth_hz": 5.0}, 0.01, "drop it"),
        ({"std": -0.1}, 0.01, "std must be >= 0"),
        ({"std": 0.1, "seed": -1}, 0.01, "seed"),
        ({"sd": 0.1}, 0.01, "sd"),
    ],
)
def test_noise_refusals_name_the_key(noise, Ts, words):
    ch = {"order": 2, "beta": 1.0, "wn": 3.0, "zeta": 1.0, "eps": 0.2, "noise": noise}
    if Ts:
        ch["sample_time"] = Ts
    data = {"plant": {"kind": "lti", "A": [[0.0, 1.0], [0.0, 0.0]], "B": [[0.0], [1.0]],
                      "C": [[1.0, 0.0]], "D": [[0.0]]}, "channel": [ch]}  # fmt: skip
    with pytest.raises(ValueError, match="channel") as err:
        scenario_from_config(data)
    assert words in str(err.value)


def test_a_noiseless_measurement_is_the_output():
    res = simulate(_scenario(MeasurementNoise(std=0.0, bandwidth_hz=5.0), None, 2.0))
    plain = simulate(_scenario(None, None, 2.0))
    np.testing.assert_array_equal(res.states, plain.states)
