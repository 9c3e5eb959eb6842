"""Fast engine against the reference engine for every sampled-data option (issue 19): delay,
rate limit, magnitude limit with the observers reading the applied input or the command.

Reference: the reference engine steps the public DiscreteController objects and integrates
the plant with scipy's DOP853 between samples; the fast engine runs the compiled sample step
inside its own Dormand-Prince integrator.  Agreement measured at rtol = atol = 1e-11:
held inputs to at most 1.3e-10 of their scale, ISE to at most 7.9e-11 relative (tolerances
below: about 10x that)."""

from __future__ import annotations

import numpy as np
import pytest

from dobadrc.config import scenario_from_config
from dobadrc.simulation import simulate

OPTIONS = {
    "delay": {"delay": True},
    "rate": {"rate_limit": 5.0},
    "limit, applied": {"limit": 1.2, "observer_input": "applied"},
    "limit, command": {"limit": 1.2, "observer_input": "command"},
    "all": {"limit": 1.5, "rate_limit": 60.0, "delay": True},
}


def _scenario(scheme, opts):
    ch = {"name": "y", "order": 2, "scheme": scheme, "beta": 20.0, "wn": 6.0, "zeta": 1.0,
          "eps": 0.3, "sample_time": 0.01, "discretization": "tustin",
          "reference": {"kind": "bezier", "initial": 0.0, "final": 1.0, "t0": 0.1, "tf": 0.6},
          **opts}  # fmt: skip
    step = {"input": 0, "kind": "step", "amplitude": 0.5, "time": 1.5}
    cfg = {"t_final": 3.0, "plant": {"kind": "pendulum"}, "channel": [ch],
           "disturbance": [step]}  # fmt: skip
    return scenario_from_config(cfg)


@pytest.mark.parametrize("option", list(OPTIONS))
@pytest.mark.parametrize("scheme", ["roeso_adrc", "dob_adrc", "leso_adrc", "pid"])
def test_fast_equals_reference_for_every_sampled_option(scheme, option):
    sc = _scenario(scheme, OPTIONS[option])
    fast = simulate(sc, "fast", record=False, rtol=1e-11, atol=1e-11)
    ref = simulate(sc, "reference", record=False, rtol=1e-11, atol=1e-11)
    assert fast.status == ref.status and fast.stable == ref.stable
    n = min(len(fast.holds), len(ref.holds))
    scale = np.max(np.abs(ref.holds[:n]), axis=0)
    rel_hold = np.max(np.abs(fast.holds[:n] - ref.holds[:n]) / scale)
    assert rel_hold <= 1e-9  # measured: at most 1.3e-10 (DOB+ADRC, rate limit)
    if ref.completed:
        # measured: at most 7.9e-11
        assert fast.ISE(0) == pytest.approx(ref.ISE(0), rel=1e-9)
    # the option acts: the held input differs from the same loop without it
    plain = simulate(_scenario(scheme, {}), "fast", record=False, rtol=1e-11, atol=1e-11)
    assert not np.allclose(plain.holds[:n], fast.holds[:n], rtol=1e-6, atol=0)


@pytest.mark.parametrize("scheme", ["roeso_adrc", "dob_adrc"])
def test_delay_applies_the_previous_samples_command(scheme):
    # the timing convention itself, not one engine against the other: with delay the input
    # held over [t_k, t_k+1) is the command computed at t_k-1; without, the command of t_k.
    # After the reference ends (t > tf = 0.6 s) the feedforward is exactly 0, so the held
    # total is the feedback command alone.
    for delay in (True, False):
        r = simulate(_scenario(scheme, {"delay": delay}), "fast", record=False)
        held, cmd = r.holds[:, 0, 0], r.holds[:, 0, 1]
        late = np.arange(held.size) * 0.01 > 0.6 + 1e-9
        late[0] = False
        if delay:
            np.testing.assert_array_equal(held[late], cmd[np.flatnonzero(late) - 1])
        else:
            np.testing.assert_array_equal(held[late], cmd[late])
        assert np.max(np.abs(np.diff(cmd[late]))) > 0  # the commands do change
