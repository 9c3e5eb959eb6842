"""Shared pieces of the store tests: a small generic config (a pendulum, 2 s) whose sweeps
take a few milliseconds per run on the fast engine."""

import pytest

PENDULUM = """
t_final = 2.0
[plant]
kind = "pendulum"
[[channel]]
name = "th"
output = 0
input = 0
order = 2
beta = 4.0
wn = 4.0
zeta = 1.0
eps = 0.25
[channel.reference]
kind = "constant"
value = 0.2
"""


@pytest.fixture
def pendulum_config(tmp_path):
    path = tmp_path / "pendulum.toml"
    path.write_text(PENDULUM)
    return path
