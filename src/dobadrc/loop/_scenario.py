"""The closed loop a user describes: SISO :class:`Channel` objects on a :class:`Plant`, the
exogenous disturbances, and the :class:`Scenario` that bundles them with the horizon.

Each channel closes one loop (any number of them, on distinct plant inputs)::

    r(t) --> [ u_ff = gain * r^(n)(t) ] --------------(+)--> u[input] --(+ d(t))--> +-------+
    e = y[output] - r(t) --> [ controller C ] -- u ---^                             | plant |
                                                                                    +-------+

``gain = 1 / (beta_scale * beta)`` by default (SPEC's feedforward from the nominal model),
the controller is any dobadrc design object (inputs ``e, u_applied``; first output ``u``)
or a scheme name plus tuning, built for ``beta_scale * beta``.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field, replace

import numpy as np

from .._validation import check_order
from .._vocabulary import DEFAULT_DISCRETIZATION
from ..design import (
    DISCRETIZATIONS,
    SCHEMES,
    LESOTuning,
    Tuning,
    design_from_paper,
    make_controller,
)
from ..noise import MeasurementNoise
from ..references import ConstantReference, FunctionReference, RestToRest
from ._groups import check_groups
from ._solver import SolverSettings

__all__ = ["Channel", "Scenario"]


@functools.lru_cache(maxsize=4096)
def _designed(scheme, n, beta, tuning_key, eps_on, extension=None):
    if extension is not None:  # gpi_adrc of another extension degree than its default
        from ..design import GPIADRC

        wn, zeta, eps = tuning_key
        return GPIADRC.from_paper(n, beta, wn, zeta, eps, eps_on, m=extension)
    if isinstance(tuning_key, tuple):  # the paper's (wn, zeta, eps), at matched bandwidth
        wn, zeta, eps = tuning_key
        return design_from_paper(scheme, n, beta, wn=wn, zeta=zeta, eps=eps, eps_on=eps_on)
    return make_controller(scheme, n, beta, tuning=tuning_key)


@dataclass(frozen=True)
class Channel:
    """One SISO loop: plant output ``output`` controlled through plant input ``input``.

    Parameters
    ----------
    output, input : int
        Indices into the plant's ``y`` and ``u``.
    order : int, optional
        Order n of the chain ``e^(n) = beta u + xi`` the controller assumes (taken from
        ``controller`` when one is given).
    controller : design object, optional
        Any dobadrc controller (e.g. ``DOBADRC(4, beta, t, inner_observer_input="u")``),
        simulated as built (``beta_scale`` rebuilds it with ``with_beta``).
    scheme, beta, tuning, eps_on
        Instead of ``controller``: a scheme name (``"roeso_adrc"``, ``"dob_adrc"``), the
        input gain ``beta`` (output units / input unit / s^n), and a
        :class:`~dobadrc.design.Tuning` or ``(wn, zeta, eps)`` (eq 16-17).
    reference : RestToRest, ConstantReference or FunctionReference
        ``r(t)``; default ``ConstantReference(0)``.
    feedforward : bool or float
        ``True``: ``u_ff = r^(n) / (beta_scale * beta)``; ``False``: none; a number: that gain.
    beta_scale : float
        The controller (and feedforward) use ``beta_scale * beta`` (eq 35).
    sample_time, discretization, limit, rate_limit, delay, observer_input
        Sampled-data controller: sample time [s] (``None``: continuous), discretisation
        (``zoh``, ``tustin``, ``euler``, ``direct``), magnitude limit ``(lo, hi)`` or a
        number ``L`` for ``(-L, L)`` (continuous channels too: saturation switched at
        located events, :mod:`dobadrc.simulation._switching`) and slew-rate limit [units/s]
        on the total input, one sample of computational delay, and what the observers read
        (``applied``/``command``).
    name : str, optional
        Label used in results and CSV columns (default: the plant output's name).
    tracking_band : float, optional
        The ``tracked`` verdict's band [output units]: the run tracks where ``|e| <=
        tracking_band`` at every output sample of the last 10 % of the run
        (:mod:`dobadrc.simulation._tracking`; default: 2 % of the distance between the
        initial output and the final reference, or 0.02 where they coincide).
    noise : MeasurementNoise, optional
        Sensor noise and quantisation on the measured output the controller reads
        (:mod:`dobadrc.noise`); the true error still makes the ISE and the verdicts.
    extension : int, optional
        ``scheme = "gpi_adrc"`` only: the GPI observer's extension degree ``m``
        (``xi^(m) = 0``; default 2), with the paper's ``(wn, zeta, eps)`` tuning.
    """

    output: int = 0
    input: int = 0
    order: int | None = None
    controller: object = field(default=None, compare=False)
    scheme: str | None = None
    beta: float | None = None
    tuning: object = None
    eps_on: str = "observer"
    reference: object = field(default_factory=ConstantReference)
    feedforward: object = True
    beta_scale: float = 1.0
    sample_time: float | None = None
    discretization: str = DEFAULT_DISCRETIZATION
    limit: object = None
    rate_limit: float | None = None
    delay: bool = False
    observer_input: str = "applied"
    name: str | None = None
    tracking_band: float | None = None
    noise: MeasurementNoise | None = None
    extension: int | None = None

    def __post_init__(self):
        for k in ("output", "input"):
            v = getattr(self, k)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 0:
                raise ValueError(f"channel {k} must be an index >= 0 (got {v!r})")
        if self.controller is not None:
            c = self.controller
            if not hasattr(c, "system") or not hasattr(c, "beta"):
                raise ValueError("channel controller must be a dobadrc design object")
            if self.order is not None and self.order != c.n:
                raise ValueError(f"channel order {self.order} differs from controller's {c.n}")
            object.__setattr__(self, "order", c.n)
        else:
            if self.scheme not in SCHEMES:
                raise ValueError(
                    f"channel scheme must be one of {', '.join(SCHEMES)} (got {self.scheme!r})"
                )
            if self.order is None:
                raise ValueError("channel order must be an integer >= 1 (got None)")
            object.__setattr__(self, "order", check_order(self.order, "channel order"))
            if self.beta is None or not math.isfinite(self.beta) or self.beta == 0:
                raise ValueError(f"channel beta must be a finite nonzero number ({self.beta!r})")
            if self.tuning is None:
                raise ValueError("channel tuning: give a Tuning, a LESOTuning or (wn, zeta, eps)")
            m = self.extension
            if m is not None and (self.scheme != "gpi_adrc" or isinstance(m, bool)
                                  or not isinstance(m, int) or m < 1):  # fmt: skip
                raise ValueError(f"channel extension is the gpi_adrc scheme's degree, an "
                                 f"integer >= 1 (got {m!r} with {self.scheme})")  # fmt: skip
            if not isinstance(self.tuning, (Tuning, LESOTuning)):
                try:
                    key = tuple(float(v) for v in self.tuning)
                except (TypeError, ValueError):
                    raise ValueError(
                        f"channel tuning must be a Tuning, a LESOTuning or (wn, zeta, eps) "
                        f"(got {self.tuning!r})"
                    ) from None
                if len(key) != 3:
                    raise ValueError(f"channel tuning (wn, zeta, eps) needs 3 numbers ({key!r})")
                object.__setattr__(self, "tuning", key)
            # validates the tuning against n and the scheme
            _designed(self.scheme, int(self.order), float(self.beta), self.tuning, self.eps_on,
                      self.extension)  # fmt: skip
        if not isinstance(self.reference, (RestToRest, ConstantReference, FunctionReference)):
            raise ValueError(
                "channel reference must be RestToRest, ConstantReference or FunctionReference"
            )
        if self.eps_on not in ("observer", "controller"):
            raise ValueError(f"channel eps_on must be observer or controller ({self.eps_on!r})")
        b = self.beta_scale
        if isinstance(b, bool) or not isinstance(b, (int, float)) or not 0 < b < math.inf:
            raise ValueError(f"channel beta_scale must be a finite number > 0 (got {b!r})")
        beta = self.controller.beta if self.controller is not None else self.beta
        if beta is not None and not math.isfinite(b * beta):
            raise ValueError(f"channel beta_scale * beta overflows ({b!r} * {beta!r})")
        ff = self.feedforward
        if not isinstance(ff, bool) and not (isinstance(ff, (int, float)) and math.isfinite(ff)):
            raise ValueError(f"channel feedforward must be true, false or a gain (got {ff!r})")
        self._check_sampling()
        tb = self.tracking_band
        if tb is not None and (isinstance(tb, bool) or not isinstance(tb, (int, float))
                               or not 0 < tb < math.inf):  # fmt: skip
            raise ValueError(f"channel tracking_band must be a number > 0 (got {tb!r})")

    def _check_sampling(self):
        if self.sample_time is not None and not (
            isinstance(self.sample_time, (int, float)) and self.sample_time > 0
        ):
            raise ValueError(f"channel sample_time must be > 0 (got {self.sample_time!r})")
        if self.discretization not in DISCRETIZATIONS:
            raise ValueError(
                f"channel discretization must be one of {', '.join(DISCRETIZATIONS)} "
                f"(got {self.discretization!r})"
            )
        if self.observer_input not in ("applied", "command"):
            raise ValueError("channel observer_input must be applied or command")
        if not isinstance(self.delay, bool):
            raise ValueError("channel delay must be true or false")
        lo, hi = self.limits
        if not lo < hi:
            raise ValueError(f"channel limit must satisfy lo < hi (got {self.limit!r})")
        if self.rate_limit is not None and not self.rate_limit > 0:
            raise ValueError(f"channel rate_limit must be > 0 (got {self.rate_limit!r})")
        if self.sample_time is None and self.rate_limit is not None:
            raise ValueError(
                "channel rate_limit acts on sampled-data controllers only (a continuous one "
                "would need the command's derivative): give a sample_time, or model the "
                "actuator's slew in the plant"
            )
        if self.sample_time is None and self.delay:
            raise ValueError("channel delay acts on sampled-data controllers only")
        if self.noise is not None:
            if not isinstance(self.noise, MeasurementNoise):
                raise ValueError(f"channel noise must be a MeasurementNoise (got {self.noise!r})")
            self.noise.check(self.sample_time)

    @property
    def limits(self) -> tuple:
        """``(lo, hi)`` on the total input (``-inf, inf`` without a limit)."""
        lim = self.limit
        if lim is None:
            return -math.inf, math.inf
        if isinstance(lim, (int, float)):
            return -float(lim), float(lim)
        if not hasattr(lim, "__len__") or len(lim) != 2:
            raise ValueError(f"channel limit must be a number L or a pair (lo, hi) (got {lim!r})")
        lo, hi = lim
        return float(lo), float(hi)

    @property
    def effective_beta(self) -> float:
        """``beta_scale * beta``: the input gain the controller is built for."""
        beta = self.controller.beta if self.controller is not None else self.beta
        return self.beta_scale * beta

    def design(self):
        """The controller object the loop runs (built for :attr:`effective_beta`)."""
        b = self.effective_beta
        if self.controller is not None:
            return self.controller if self.beta_scale == 1.0 else self.controller.with_beta(b)
        return _designed(self.scheme, int(self.order), b, self.tuning, self.eps_on,
                         self.extension)  # fmt: skip

    def feedforward_gain(self) -> float:
        """The gain of ``u_ff = gain * r^(n)``."""
        if self.feedforward is True:
            return 1.0 / self.effective_beta
        if self.feedforward is False:
            return 0.0
        return float(self.feedforward)

    def replace(self, **changes) -> Channel:
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)


@dataclass(frozen=True)
class Scenario:
    """A plant, its channels and disturbances over ``[0, t_final]``: one simulation.

    ``params`` (a dict ``name -> value`` or a full array) overrides the plant's parameters
    for the simulated plant; ``x0`` its initial state.  ``sample_time`` is shared by all
    sampled channels.  ``groups``: :class:`~dobadrc.loop.ChannelGroup` objects, MIMO
    channels decoupled through an input gain matrix (:mod:`dobadrc.loop._groups`).
    """

    plant: object
    channels: tuple
    disturbances: tuple = ()
    t_final: float = 10.0
    solver: SolverSettings = SolverSettings()
    params: object = None
    x0: object = None
    name: str = ""
    groups: tuple = ()

    def __post_init__(self):
        from ..plants import Plant

        if not isinstance(self.plant, Plant):
            raise ValueError("scenario plant must be a dobadrc.plants.Plant")
        chans = tuple(self.channels)
        if not chans:
            raise ValueError("scenario needs at least one channel")
        object.__setattr__(self, "channels", chans)
        object.__setattr__(self, "disturbances", tuple(self.disturbances))
        pl = self.plant
        used = set()
        for k, ch in enumerate(chans):
            if not isinstance(ch, Channel):
                raise ValueError(f"channel {k} must be a dobadrc Channel")
            if ch.output >= pl.ny:
                raise ValueError(
                    f"channel {k} output {ch.output} out of range (plant has {pl.ny} outputs)"
                )
            if ch.input >= pl.nu:
                raise ValueError(
                    f"channel {k} input {ch.input} out of range (plant has {pl.nu} inputs)"
                )
            if ch.input in used:
                raise ValueError(f"channel {k}: input {ch.input} is driven by two channels")
            used.add(ch.input)
        names = self.channel_names
        if len(set(names)) != len(names):
            raise ValueError(f"channel names must be unique (got {names})")
        if pl.discrete:  # closed at the plant's rate
            if any(ch.sample_time not in (None, pl.sample_time) for ch in chans):
                raise ValueError(f"a discrete-time plant is closed at its rate: every channel's "
                                 f"sample_time must be {pl.sample_time} s (or absent)")  # fmt: skip
            chans = tuple(ch.replace(sample_time=pl.sample_time) for ch in chans)
            object.__setattr__(self, "channels", chans)
            k = self.t_final / pl.sample_time if isinstance(self.t_final, (int, float)) else 0
            if abs(k - round(k)) > 1e-9 * max(1.0, k):
                raise ValueError(f"t_final must be a whole number of the plant's samples "
                                 f"({pl.sample_time} s; got {self.t_final})")  # fmt: skip
        ts = {ch.sample_time for ch in chans}
        if len(ts) > 1:
            raise ValueError("all channels must share one sample_time (or all be continuous)")
        for k, d in enumerate(self.disturbances):
            if not hasattr(d, "rows"):
                raise ValueError(f"disturbance {k} must be a dobadrc disturbance")
            if d.input >= pl.nu:
                raise ValueError(
                    f"disturbance {k} input {d.input} out of range (plant has {pl.nu} inputs)"
                )
        t = self.t_final
        if isinstance(t, bool) or not isinstance(t, (int, float)) or not t > 0:
            raise ValueError(f"t_final must be a number > 0 (got {t!r})")
        if self.sample_time is not None and self.sample_time > t:
            raise ValueError("sample_time must not exceed t_final")
        self.plant_params()  # validates names
        object.__setattr__(self, "groups", tuple(self.groups))
        check_groups(self)

    @property
    def channel_names(self) -> tuple:
        """Channel labels (``name`` or the plant output's name)."""
        return tuple(ch.name or self.plant.outputs[ch.output] for ch in self.channels)

    @property
    def sample_time(self):
        """The sample time of the controllers (``None``: continuous)."""
        return self.channels[0].sample_time

    def plant_params(self) -> np.ndarray:
        """The simulated plant's parameter array."""
        p = self.params
        if p is None:
            return self.plant.params.copy()
        if isinstance(p, dict):
            return self.plant.with_params(**p)
        p = np.asarray(p, dtype=float)
        if p.shape != self.plant.params.shape:
            raise ValueError(f"scenario params must have {self.plant.params.size} entries")
        return p

    def initial_state(self) -> np.ndarray:
        """The plant's initial state."""
        x0 = self.plant.x0 if self.x0 is None else np.asarray(self.x0, dtype=float)
        if x0.shape != (self.plant.nx,):
            raise ValueError(f"x0 must have {self.plant.nx} entries")
        return x0

    def replace(self, **changes) -> Scenario:
        """A copy with some fields changed."""
        return replace(self, **changes)

    def with_channels(self, **changes) -> Scenario:
        """A copy with the same change to every channel (e.g. ``beta_scale=0.8``)."""
        return replace(self, channels=tuple(ch.replace(**changes) for ch in self.channels))

    def with_scheme(self, scheme: str) -> Scenario:
        """Every channel with scheme ``scheme`` (channels built from a scheme name only)."""
        chans = []
        for ch in self.channels:
            if ch.controller is not None:
                if getattr(ch.controller, "scheme", None) != scheme:
                    raise ValueError("a channel with a user-built controller cannot change scheme")
                chans.append(ch)
            else:
                chans.append(ch.replace(scheme=scheme))
        return replace(self, channels=tuple(chans))
