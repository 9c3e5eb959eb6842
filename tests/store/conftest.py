"""Shared pieces of the store tests: a small generic config (a pendulum, 2 s) whose sweeps
take a few milliseconds per run on the fast engine."""

import pytest

from ..configs import PENDULUM


@pytest.fixture
def pendulum_config(tmp_path):
    path = tmp_path / "pendulum.toml"
    path.write_text(PENDULUM)
    return path
