"""Exogenous disturbances added to a plant input: one implementation, used by the Python
objects and compiled by the engine.

=============================  ==========================================================
:class:`StepDisturbance`       ``amplitude * [t >= time]``
:class:`SineDisturbance`       ``amplitude * sin(omega t + phase) * [t >= start]``
:class:`SpecWaveform`          the crane experiment's waveform (the repaired specification):
                               ``amplitude * w(t) + step * [t >= step_time]``,
                               ``w(t) = exp(-sin^2(0.2 t)) sin(4 t) cos(t)``
:class:`TabulatedDisturbance`  a user function ``d(t)``, tabulated every ``dt`` (cubic)
=============================  ==========================================================

Each names the plant ``input`` (index) it is added to; units are that input's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._tables import catmull_rom, tabulate

__all__ = [
    "DIST_SINE",
    "DIST_SPEC",
    "DIST_STEP",
    "DIST_TABLE",
    "SineDisturbance",
    "SpecWaveform",
    "StepDisturbance",
    "TabulatedDisturbance",
    "disturbance_value",
    "spec_waveform",
]

DIST_STEP, DIST_SINE, DIST_SPEC, DIST_TABLE = 0, 1, 2, 3


def _num(owner, name, v, positive=False):
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ValueError(f"{owner} {name} must be a finite number (got {v!r})")
    if positive and v <= 0:
        raise ValueError(f"{owner} {name} must be > 0 (got {v!r})")


def _input(owner, v):
    if isinstance(v, bool) or not isinstance(v, int) or v < 0:
        raise ValueError(f"{owner} input must be a plant input index >= 0 (got {v!r})")


@dataclass(frozen=True)
class StepDisturbance:
    """``amplitude`` added to plant input ``input`` from ``time`` [s] on."""

    input: int
    amplitude: float
    time: float = 0.0

    def __post_init__(self):
        _input("step disturbance", self.input)
        _num("step disturbance", "amplitude", self.amplitude)
        _num("step disturbance", "time", self.time)

    def rows(self, t_final):
        """Engine rows ``(kind, par, table)``."""
        return DIST_STEP, (float(self.amplitude), float(self.time), 0.0, 0.0), np.zeros(0)

    def breaks(self):
        """Times where the disturbance jumps."""
        return (float(self.time),)


@dataclass(frozen=True)
class SineDisturbance:
    """``amplitude sin(omega t + phase)`` [input units] on ``input`` for ``t >= start``."""

    input: int
    amplitude: float
    omega: float
    phase: float = 0.0
    start: float = 0.0

    def __post_init__(self):
        _input("sine disturbance", self.input)
        _num("sine disturbance", "amplitude", self.amplitude)
        _num("sine disturbance", "omega", self.omega, positive=True)
        _num("sine disturbance", "phase", self.phase)
        _num("sine disturbance", "start", self.start)

    def rows(self, t_final):
        """Engine rows."""
        par = (float(self.amplitude), float(self.omega), float(self.phase), float(self.start))
        return DIST_SINE, par, np.zeros(0)

    def breaks(self):
        """The start time."""
        return (float(self.start),)


@dataclass(frozen=True)
class SpecWaveform:
    """SPEC section 2's waveform: ``amplitude w(t) + step [t >= step_time]``.

    On the crane, ``xi_ex1 = SpecWaveform(F, 10, 5)`` and ``xi_ex2 = SpecWaveform(tau, 1, 0.5)``.
    """

    input: int
    amplitude: float
    step: float
    step_time: float = 5.0

    def __post_init__(self):
        _input("SPEC disturbance", self.input)
        for name in ("amplitude", "step", "step_time"):
            _num("SPEC disturbance", name, getattr(self, name))

    def rows(self, t_final):
        """Engine rows."""
        par = (float(self.amplitude), float(self.step), float(self.step_time), 0.0)
        return DIST_SPEC, par, np.zeros(0)

    def breaks(self):
        """The step time."""
        return (float(self.step_time),)


@dataclass(frozen=True)
class TabulatedDisturbance:
    """A user function ``function(t)`` (vectorised) tabulated every ``dt`` [s] on ``input``."""

    input: int
    function: object
    dt: float = 1e-3

    def __post_init__(self):
        _input("tabulated disturbance", self.input)
        if not callable(self.function):
            raise ValueError("tabulated disturbance function must be callable t -> d(t)")
        _num("tabulated disturbance", "dt", self.dt, positive=True)

    def rows(self, t_final):
        """Engine rows (the table of samples)."""
        table = tabulate(self.function, self.dt, t_final, "disturbance function")[0]
        return DIST_TABLE, (float(self.dt), 0.0, 0.0, 0.0), table

    def breaks(self):
        """No breaks."""
        return ()


def spec_waveform(t):
    """SPEC section 2's ``w(t) = exp(-sin^2(0.2 t)) sin(4 t) cos(t)`` (dimensionless)."""
    return math.exp(-(math.sin(0.2 * t) ** 2)) * math.sin(4.0 * t) * math.cos(t)


def disturbance_value(t, k, kind, par, table, off, n, w):
    """Value at ``t`` of disturbance ``k``; its parameters are ``par[4 k : 4 k + 4]`` of the
    engine's flat rows (plain arithmetic on flat arrays or pointers).  ``w`` is
    :func:`spec_waveform` at ``t`` (computed once per evaluation by the caller when any
    disturbance is a :class:`SpecWaveform`)."""
    b = 4 * k
    if kind == DIST_STEP:
        return par[b] if t >= par[b + 1] else 0.0
    if kind == DIST_SINE:
        return par[b] * math.sin(par[b + 1] * t + par[b + 2]) if t >= par[b + 3] else 0.0
    if kind == DIST_TABLE:
        return catmull_rom(table, off, n, t / par[b])
    step = 1.0 if t >= par[b + 2] else 0.0
    return par[b] * w + par[b + 1] * step
