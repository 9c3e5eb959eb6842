"""A Python-file plant names its states, inputs and outputs in the config
(``[plant] states/inputs/outputs``): the results, the CSV and the plots carry those names
instead of ``x0``, ``u0`` (the outputs are the channels' signals, named by channel).

Independent reference: the same run without the names, whose signals are the same numbers
under the default names; wrong counts and duplicates are refused with one line naming the
key."""

import numpy as np
import pytest

from dobadrc.config import load_config
from dobadrc.simulation import simulate

from ..configs import QUAD_PY, QUAD_TOML

NAMES = 'states = ["height", "vz"]\ninputs = ["thrust"]\noutputs = ["altitude"]\n'


def _config(tmp_path, extra=""):
    (tmp_path / "quad.py").write_text(QUAD_PY)
    (tmp_path / "q.toml").write_text(QUAD_TOML.replace("[plant.params]", extra + "[plant.params]"))
    return str(tmp_path / "q.toml")


def test_named_signals_are_the_default_named_ones(tmp_path):
    named = load_config(_config(tmp_path, NAMES))
    assert (named.plant.states, named.plant.inputs, named.plant.outputs) == (
        ("height", "vz"), ("thrust",), ("altitude",))  # fmt: skip
    plain = load_config(_config(tmp_path))
    a, b = simulate(named).signals(), simulate(plain).signals()
    for new, old in (("height", "x0"), ("vz", "x1"), ("thrust", "u0")):  # (y: the channels')
        assert new in a and old not in a, (new, sorted(a))
        np.testing.assert_array_equal(a[new], b[old])


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        ('states = ["z"]\n', "plant.states: 1 names for 2 states"),
        ('states = ["z", "z"]\n', "plant.states: names must be distinct"),
        ("inputs = []\n", "plant.inputs: must be a list of names"),
        ('outputs = ["a", "b"]\n', "plant.outputs: 2 names for 1 outputs"),
        ("states = [1, 2]\n", "plant.states: must be a list of names"),
    ],
)
def test_wrong_names_are_refused(tmp_path, extra, message):
    with pytest.raises(ValueError) as info:
        load_config(_config(tmp_path, extra))
    assert message in str(info.value) and "\n" not in str(info.value)
