"""The crane experiment as a generic config (dobadrc app's start, its export): simulated
through the config parser it is the very run of the crane experiment (bit for bit), for both
schemes and a sampled, limited variant; refused where the config cannot say it."""

import tomllib

import pytest

from dobadrc._toml import dumps
from dobadrc.config import scenario_from_config
from dobadrc.experiments.crane import CraneScenario, crane_config, simulate_crane
from dobadrc.simulation import simulate


@pytest.mark.parametrize("scheme", ["roeso_adrc", "dob_adrc"])
@pytest.mark.parametrize("variant", [
    {},
    {"disturbance": "voltage"},
    {"sample_time": 0.002, "voltage_limit": (640.0, 8.0), "beta_scale": 1.1},
])  # fmt: skip
def test_config_runs_the_same_crane_experiment(scheme, variant):
    sc = CraneScenario(**variant)
    cfg = tomllib.loads(dumps(crane_config(sc, scheme)))  # through the TOML file
    a = simulate_crane(sc, scheme, record=False)
    b = simulate(scenario_from_config(cfg), record=False)
    assert (a.ISE("y1"), a.ISE("y2"), a.status) == (b.ISE("y1"), b.ISE("y2"), b.status)


def test_what_the_config_cannot_say_is_refused():
    with pytest.raises(ValueError, match="waveform"):
        crane_config(CraneScenario(waveform="sine"))
    with pytest.raises(ValueError, match="inductance"):
        crane_config(CraneScenario(motor_inductance=True))
