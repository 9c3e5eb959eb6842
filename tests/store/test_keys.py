"""Run keys (issue 13): a hash of the complete specification of a run.

Invariants tested: the same specification gives the same key in another process; a change
of any element that defines a run (scheme, beta scale, a plant parameter by one ulp, the
sample time, the tolerances, the engine, the code of a user's plant function, the package
version) gives another key; the thread count and the Monte Carlo sample index do not."""

import json
import math
import subprocess
import sys

import pytest

from dobadrc.config import load_config
from dobadrc.experiments.crane import CraneScenario
from dobadrc.store._keys import base_digest, canonical, digest, point_key
from dobadrc.studies import SweepJob, SweepPoint


def _job(scenario=None, **kw):
    sc = scenario or CraneScenario().to_scenario()
    args = dict(engine="fast", rtol=1e-8, atol=1e-8, param_names=())
    args.update(kw)
    return SweepJob(sc, **args)


def test_floats_are_exact_and_nan_is_keyed():
    assert canonical(1.0) != canonical(math.nextafter(1.0, 2.0))
    assert canonical(float("nan")) == canonical(float("nan"))  # NaN keys equal (hex "nan")
    assert digest({"a": 1.0, "b": 2}) == digest({"b": 2, "a": 1.0})  # key order is irrelevant
    with pytest.raises(TypeError, match="cannot describe"):
        canonical(object.__new__(type("Opaque", (), {"__slots__": ()})))


def test_same_spec_same_key_in_another_process():
    base = base_digest(_job())
    code = (
        "from dobadrc.experiments.crane import CraneScenario\n"
        "from dobadrc.studies._sweep import SweepJob\n"
        "from dobadrc.store._keys import base_digest\n"
        "sc = CraneScenario().to_scenario()\n"
        "print(base_digest(SweepJob(sc, 'fast', 1e-8, 1e-8, ())))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == base


def test_every_element_of_a_run_changes_its_key(monkeypatch):
    base = base_digest(_job())
    p = SweepPoint("dob_adrc", 1.0, {"m2": 50.0})
    key = point_key(base, p)
    assert point_key(base, SweepPoint("dob_adrc", 1.0, {"m2": 50.0}, sample=7)) == key
    assert base_digest(_job(threads=1)) == base  # parallelism does not change a result
    changed = [
        point_key(base, SweepPoint("roeso_adrc", 1.0, {"m2": 50.0})),
        point_key(base, SweepPoint("dob_adrc", math.nextafter(1.0, 2.0), {"m2": 50.0})),
        point_key(base, SweepPoint("dob_adrc", 1.0, {"m2": math.nextafter(50.0, 0.0)})),
        point_key(base, SweepPoint("dob_adrc", 1.0, {"m1": 50.0})),
        point_key(base_digest(_job(CraneScenario(sample_time=1e-3).to_scenario())), p),
        point_key(base_digest(_job(CraneScenario(disturbance="voltage").to_scenario())), p),
        point_key(base_digest(_job(rtol=1e-9)), p),
        point_key(base_digest(_job(engine="reference")), p),
        point_key(base_digest(_job(columns_extra=("x",))), p),
    ]
    import dobadrc._version

    monkeypatch.setattr(dobadrc._version, "__version__", "0.0.0-other")
    changed.append(point_key(base_digest(_job()), p))
    assert len(set(changed)) == len(changed) and key not in changed


PLANT = """
import numpy as np
GAIN = {gain}
def rhs(t, x, u, p):
    return np.array([x[1], (u[0] - p[1] * x[1] - GAIN * np.sin(x[0])) / p[0]])
def out(t, x, u, p):
    return np.array([x[0]])
"""

CONFIG = """
t_final = 1.0
[plant]
kind = "python"
file = "plant.py"
rhs = "rhs"
output = "out"
x0 = [0.0, 0.0]
[plant.params]
J = 0.2
b = 0.05
[[channel]]
output = 0
input = 0
order = 2
beta = 5.0
wn = 5.0
zeta = 1.0
eps = 0.2
"""


def test_a_users_plant_function_is_keyed_by_its_code_and_globals(tmp_path):
    (tmp_path / "c.toml").write_text(CONFIG)
    keys = []
    for gain in ("2.0", "2.0", "2.5"):
        (tmp_path / "plant.py").write_text(PLANT.format(gain=gain))
        keys.append(base_digest(_job(load_config(str(tmp_path / "c.toml")))))
    assert keys[0] == keys[1] != keys[2]  # a global the function reads is part of its key
    text = json.dumps(canonical(load_config(str(tmp_path / "c.toml")).plant))
    assert "dobadrc_user_plant.rhs" in text  # the wrapped user function, not only our wrapper


def _perturbed_fields():
    """Every field of a run's specification with a changed (valid) value: a field added to
    Channel, Scenario or SolverSettings without an entry here fails the completeness check."""
    import dataclasses

    from dobadrc import (
        Channel,
        ConstantReference,
        MeasurementNoise,
        Scenario,
        SolverSettings,
        StepDisturbance,
    )
    from dobadrc.design import LESOTuning

    chan = {
        "output": 1, "input": 1, "order": 3, "scheme": "roeso_adrc",
        "beta": math.nextafter(1.0, 2.0), "tuning": (2.0, 1.0, 0.2), "eps_on": "controller",
        "reference": ConstantReference(0.5), "feedforward": False, "beta_scale": 0.9,
        "sample_time": 0.01, "discretization": "zoh", "limit": 5.0, "rate_limit": 50.0,
        "delay": True, "observer_input": "command", "name": "other",
        "tracking_band": 0.1, "controller": None,
        "noise": MeasurementNoise(std=0.1, bandwidth_hz=5.0), "extension": 3,
    }  # fmt: skip
    solver = {"rtol": 1e-9, "atol": 1e-9, "output_dt": 0.02, "max_steps": 999, "norm_size": 7,
              "method": "dop853"}  # fmt: skip
    scen = {"disturbances": (StepDisturbance(0, 1.0, 2.0),), "t_final": 4.0, "params": {"k": 2.0},
            "x0": [0.1, 0.0], "name": "renamed", "groups": "GROUP"}  # fmt: skip
    fields = {f.name for f in dataclasses.fields(Channel)}
    assert set(chan) == fields, fields ^ set(chan)
    assert set(solver) == {f.name for f in dataclasses.fields(SolverSettings)}
    scen_fields = {f.name for f in dataclasses.fields(Scenario)} - {"plant", "channels",
                                                                     "solver"}  # fmt: skip
    assert set(scen) == scen_fields, scen_fields ^ set(scen)
    return chan, solver, scen, LESOTuning


def test_every_field_of_a_scenario_changes_the_key():
    from dobadrc import Channel, Scenario, SolverSettings, crane_plant

    chan, solver, scen, _ = _perturbed_fields()
    plant = crane_plant()  # two inputs and two outputs: output and input can change
    base_ch = Channel(output=0, input=0, order=2, scheme="dob_adrc", beta=1.0,
                      tuning=(1.0, 1.0, 0.25))  # fmt: skip
    ref = Scenario(plant, (base_ch,), t_final=2.0)
    key = base_digest(_job(ref))
    seen = {key}
    for name, value in chan.items():
        if name == "controller":  # a user-built controller replaces scheme, beta and tuning
            from dobadrc.design import design_from_paper

            ch = Channel(output=0, input=0, controller=design_from_paper(
                "dob_adrc", 2, 1.0, wn=1.0, zeta=1.0, eps=0.25))  # fmt: skip
        elif name == "order":
            ch = base_ch.replace(order=3, tuning=(1.0, 1.0, 0.25))
        elif name == "extension":  # the degree of the gpi_adrc scheme
            gpi = base_ch.replace(scheme="gpi_adrc")
            ch = gpi.replace(extension=value)
            k0 = base_digest(_job(ref.replace(channels=(gpi,))))
            assert base_digest(_job(ref.replace(channels=(ch,)))) != k0, name
        elif name in ("limit", "rate_limit", "delay", "discretization", "observer_input"):
            ch = base_ch.replace(sample_time=0.01, **{name: value})  # sampled-data settings
            k0 = base_digest(_job(ref.replace(channels=(base_ch.replace(sample_time=0.01),))))
            assert base_digest(_job(ref.replace(channels=(ch,)))) != k0, name
        else:
            ch = base_ch.replace(**{name: value})
        k = base_digest(_job(ref.replace(channels=(ch,))))
        assert k not in seen, f"channel.{name} does not change the run key"
        seen.add(k)
    for name, value in solver.items():
        k = base_digest(_job(ref.replace(solver=SolverSettings(**{name: value}))))
        assert k not in seen, f"solver.{name} does not change the run key"
        seen.add(k)
    for name, value in scen.items():
        if name == "params":
            value = {plant.param_names[0]: 1.5 * float(plant.params[0])}
        if name == "x0":
            value = [0.1] + [0.0] * (plant.nx - 1)
        if name == "groups":  # the one channel decoupled through a gain of its own
            from dobadrc import ChannelGroup

            value = (ChannelGroup((ref.channel_names[0],), [[2.0]]),)
        k = base_digest(_job(ref.replace(**{name: value})))
        assert k not in seen, f"scenario.{name} does not change the run key"
        seen.add(k)
