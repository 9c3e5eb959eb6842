"""Sensor noise and quantisation on a channel's measurement: one implementation, used by the
Python objects and compiled by the engine.

::

               n (seeded noise)       q (quantiser, sampled channels)
                 |                      |
    y --------->(+)------------------> [q] --> y_m --(-r)--> e_m --> controller
    |                                                              (the observers and
    +--> e = y - r: the true error (ISE, tracked, the recorded e)    the feedback read e_m)

* On a **sampled** channel ``n_k`` is one independent draw of standard deviation ``std``
  [output units] per sample ``t_k = k Ts``, and the optional quantiser rounds the noisy
  sample to the nearest multiple of ``quantization`` (a mid-tread ADC:
  ``q floor(y / q + 1/2)``).  ``robust --noise --noise-sigma`` predicts the input RMS this
  causes on the linear loop (:func:`dobadrc.analysis.rms_input`).
* On a **continuous** channel ``n(t)`` is band-limited: independent draws every
  ``dt = 1 / (2 bandwidth_hz)`` joined by the cubic Catmull-Rom interpolant of the tabulated
  disturbances (its spectrum falls off above about ``bandwidth_hz``), scaled by
  ``sqrt(70 / 57)`` so that the time-averaged variance is ``std^2`` (the interpolant's
  weights have a mean square sum of 57/70 over a knot interval, by sympy).  A quantiser in
  continuous time would switch the loop at every level crossing: it is refused there (give
  the channel a ``sample_time``, where quantisation happens in a real loop).

The draws come from ``numpy.random.default_rng((seed, channel index))``: a run is
repeatable, channels draw independent sequences, and every run of a sweep sees the same
noise (common random numbers: the runs differ only by what the sweep changes).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._tables import catmull_rom

__all__ = ["NOISE_CONTINUOUS", "NOISE_NONE", "NOISE_SAMPLED", "MeasurementNoise", "measured"]

NOISE_NONE, NOISE_SAMPLED, NOISE_CONTINUOUS = 0, 1, 2

#: 1 / sqrt(mean square weight sum of the Catmull-Rom interpolant over a knot interval)
_CR_SCALE = math.sqrt(70.0 / 57.0)


def _number(name, v, *, positive=False, allow_none=False):
    if v is None and allow_none:
        return
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ValueError(f"noise {name} must be a finite number (got {v!r})")
    if v < 0 or (positive and v == 0):
        raise ValueError(f"noise {name} must be {'> 0' if positive else '>= 0'} (got {v!r})")


@dataclass(frozen=True)
class MeasurementNoise:
    """Noise and quantisation on a channel's measured output (module docstring).

    Parameters
    ----------
    std : float
        Standard deviation of the noise [output units] (per sample on a sampled channel,
        time-averaged on a continuous one); 0: none (a quantiser alone).
    bandwidth_hz : float, optional
        Continuous channels (required there): the noise's bandwidth [Hz]; draws every
        ``1 / (2 bandwidth_hz)`` s.  Refused on sampled channels (one draw per sample).
    quantization : float
        Sampled channels: the quantiser's step [output units]; 0: none.
    seed : int
        Seed of the draws (with the channel's index).

    Examples
    --------
    >>> MeasurementNoise(std=1e-3, quantization=2 * math.pi / 4096)    # a 12-bit encoder
    MeasurementNoise(std=0.001, bandwidth_hz=None, quantization=0.0015339807878856412, seed=0)
    """

    std: float = 0.0
    bandwidth_hz: float | None = None
    quantization: float = 0.0
    seed: int = 0

    def __post_init__(self):
        _number("std", self.std)
        _number("bandwidth_hz", self.bandwidth_hz, positive=True, allow_none=True)
        _number("quantization", self.quantization)
        if isinstance(self.seed, bool) or not isinstance(self.seed, (int, np.integer)):
            raise ValueError(f"noise seed must be an integer >= 0 (got {self.seed!r})")
        if self.seed < 0:
            raise ValueError(f"noise seed must be an integer >= 0 (got {self.seed!r})")

    def check(self, sample_time) -> None:
        """Refuse what does not act on a channel with this ``sample_time`` (``None``:
        continuous)."""
        if sample_time is None:
            if self.quantization > 0:
                raise ValueError(
                    "noise quantization acts on sampled channels (a quantiser in continuous "
                    "time switches the loop at every level): give the channel a sample_time"
                )
            if self.std > 0 and self.bandwidth_hz is None:
                raise ValueError(
                    "noise on a continuous channel needs bandwidth_hz (white noise of finite "
                    "variance has no continuous-time meaning)"
                )
        elif self.bandwidth_hz is not None:
            raise ValueError(
                "noise bandwidth_hz acts on continuous channels; a sampled channel's noise "
                "is one draw per sample: drop it"
            )

    def rows(self, index: int, sample_time, t_final: float):
        """Engine rows ``(kind, dt, quantization, table)`` of channel ``index``: a sampled
        channel's table holds one draw per sample (``dt = Ts``), a continuous one's the
        knots every ``dt`` [s] up to ``t_final`` and one beyond."""
        self.check(sample_time)
        rng = np.random.default_rng((int(self.seed), int(index)))
        if sample_time is not None:
            n = int(math.floor(t_final / sample_time + 1e-9)) + 2
            table = self.std * rng.standard_normal(n)
            return NOISE_SAMPLED, float(sample_time), float(self.quantization), table
        if self.std == 0.0:
            return NOISE_NONE, 1.0, 0.0, np.zeros(0)
        dt = 0.5 / self.bandwidth_hz
        n = int(math.ceil(t_final / dt)) + 2
        table = (self.std * _CR_SCALE) * rng.standard_normal(n)
        return NOISE_CONTINUOUS, dt, 0.0, table


def measured(y, t, k, kind, dt, q, table, off, n):
    """The measurement of output value ``y`` at time ``t`` (sample ``k`` on a sampled
    channel) through the noise rows ``(kind, dt, q)`` and ``table[off : off + n]`` (plain
    arithmetic on arrays or pointers: compiled by the engine, run as is in Python)."""
    if kind == NOISE_SAMPLED:
        v = y + table[off + min(k, n - 1)]
        if q > 0.0:
            v = q * math.floor(v / q + 0.5)
        return v
    if kind == NOISE_CONTINUOUS:
        return y + catmull_rom(table, off, n, t / dt)
    return y
