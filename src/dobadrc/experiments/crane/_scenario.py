"""CraneScenario: every setting of the paper's crane experiment (SPEC section 2), with TOML
I/O, and its translation into the generic engine's :class:`~dobadrc.loop.Scenario`.

Defaults are SPEC's: y1 loop n = 2 with (wn, zeta, eps) = (4, 1, 0.2), y2 loop n = 4 with
(12, 1.5, 0.3); Bezier references from rest at q = 0 to the rest pose with end effector
(2.5, 2.5) m over t0 = 1 s .. tf = 6 s, simulated to T = 12 s; disturbances added to the
generalised forces F and tau (SPEC, revised: the reading that reproduces Fig. 5; the
voltage injection of the first release is ``disturbance = "voltage"``); Table I crane with
its DC motors (inductance neglected).

A TOML file sets any subset (unknown keys are errors that name the field)::

    eps_on = "observer"        # or "controller"
    disturbance = "force"      # "voltage" | "none"
    beta_scale = 1.0
    t0 = 1.0
    tf = 6.0
    T = 12.0
    target = [2.5, 2.5]
    with_motors = true
    motor_inductance = false
    waveform = "spec"          # "sine": sine_amplitude * sin(sine_omega t); "function" (API)
    sine_amplitude = [1.0, 0.1]
    sine_omega = 1.0
    sample_time = 0.001        # sampled-data controllers (omit for continuous ones) [s]
    discretization = "tustin"  # "zoh" | "tustin" | "euler" | "direct"
    voltage_limit = [800.0, 50.0]   # |E1| <= 800 V, |E2| <= 50 V (omit: no limits)
    rate_limit = [1e5, 1e4]         # |dE/dt| limits [V/s] (omit: none)
    delay = false              # one sample of computational delay
    observer_input = "applied" # or "command" (observers read the unlimited command)

    [y1]                       # channel of the flat output y1 (n = 2, input E2)
    wn = 4.0
    zeta = 1.0
    eps = 0.2

    [y2]                       # y2 (n = 4, input E1)
    wn = 12.0
    zeta = 1.5
    eps = 0.3

    [crane]                    # any CraneParams field, e.g. m2 = 60.0
    [solver]
    method = "dopri5"          # or "dop853"
    rtol = 1e-8
    atol = 1e-8
    output_dt = 0.01
"""

from __future__ import annotations

import functools
import math
from dataclasses import asdict, astuple, dataclass, field, replace

import numpy as np

from ...design import DISCRETIZATIONS, tuning_from_paper
from ...disturbances import SineDisturbance, SpecWaveform, TabulatedDisturbance
from ...loop import Channel, Scenario, SolverSettings
from ...loop._scenario import DEFAULT_DISCRETIZATION
from ...plants.crane import (
    CraneParams,
    crane_plant,
    flat_output_rows,
    input_gains,
)
from ...plants.crane import rest_pose as _rest_pose
from ...references import RestToRest

__all__ = ["ChannelTuning", "CraneScenario", "nominal_model"]

DISTURBANCE_MODES = ("force", "voltage", "none")
WAVEFORMS = ("spec", "sine", "function")


@dataclass(frozen=True)
class ChannelTuning:
    """``(wn [rad/s], zeta, eps)`` of one loop (eq 32-33 / SPEC section 1)."""

    wn: float
    zeta: float
    eps: float

    def tuning(self, n: int, eps_on: str):
        """The :class:`~dobadrc.design.Tuning` of order ``n``."""
        return _tuning(n, self.wn, self.zeta, self.eps, eps_on)


@functools.lru_cache(maxsize=256)
def _tuning(n, wn, zeta, eps, eps_on):
    return tuning_from_paper(n, wn, zeta, eps=eps, eps_on=eps_on)


def _doc(text):
    """Field metadata: what the scenario file's key means (rendered in the documentation)."""
    return {"doc": text}


@dataclass(frozen=True)
class CraneScenario:
    """One closed-loop experiment on the crane; see the module docstring for every field.

    ``beta_scale`` multiplies the controllers' input gains everywhere they appear
    (feedforward, observers, control laws, DO; eq 35) while the plant is unchanged.
    ``crane`` is the simulated plant; ``nominal`` is the model the controllers are designed
    from (flat outputs, gains, targets); by default both are Table I.
    ``disturbance`` is where the disturbance enters (motor voltages, generalised forces, or
    nowhere); ``waveform`` is what it is: SPEC's ``xi_ex1, xi_ex2`` (``"spec"``),
    ``sine_amplitude * sin(sine_omega t)`` (``"sine"``), or ``disturbance_function(t) ->
    (xi1, xi2)`` (``"function"``, vectorised in t; tabulated every ``table_dt`` s and
    interpolated by cubic Catmull-Rom splines so that the compiled engine can use it).
    ``sample_time`` switches to sampled-data controllers (``discretization``; see
    :mod:`dobadrc.design.discrete._controller` for the timing convention), with optional
    ``voltage_limit``/``rate_limit`` on ``(E1, E2)``, a one-sample ``delay``, and the
    observers reading the applied input (default) or the raw command.
    """

    y1: ChannelTuning = field(
        default=ChannelTuning(4.0, 1.0, 0.2),
        metadata=_doc("y1 loop (n = 2, input E2): table of wn [rad/s], zeta, eps"),
    )
    y2: ChannelTuning = field(
        default=ChannelTuning(12.0, 1.5, 0.3),
        metadata=_doc("y2 loop (n = 4, input E1): table of wn [rad/s], zeta, eps"),
    )
    eps_on: str = field(
        default="observer", metadata=_doc("which polynomial eps speeds up: observer | controller")
    )
    disturbance: str = field(
        default="force",
        metadata=_doc("where the disturbances enter: force (F, tau) | voltage (E2, E1) | none"),
    )
    beta_scale: float = field(
        default=1.0, metadata=_doc("controllers designed with beta_scale * beta (eq 35)")
    )
    t0: float = field(default=1.0, metadata=_doc("start of the Bezier references [s]"))
    tf: float = field(default=6.0, metadata=_doc("their end [s]"))
    T: float = field(default=12.0, metadata=_doc("simulated horizon [s]"))
    target: tuple = field(default=(2.5, 2.5), metadata=_doc("end-effector target (X, Y) [m]"))
    with_motors: bool = field(
        default=True, metadata=_doc("simulate the DC motors (inputs are voltages)")
    )
    motor_inductance: bool = field(
        default=False, metadata=_doc("keep the motor inductance (current states)")
    )
    crane: CraneParams = field(
        default_factory=CraneParams,
        metadata=_doc("the simulated crane: any Table I parameter by name"),
    )
    nominal: CraneParams = field(
        default_factory=CraneParams,
        metadata=_doc("the model the controllers are designed from (flat outputs, gains)"),
    )
    solver: SolverSettings = field(
        default=SolverSettings(),
        metadata=_doc("integrator settings: method, rtol, atol, output_dt, max_steps"),
    )
    waveform: str = field(
        default="spec",
        metadata=_doc("the disturbance waveform: spec | sine | function (Python API only)"),
    )
    sine_amplitude: tuple = field(
        default=(1.0, 0.1), metadata=_doc("sine waveform: amplitudes (xi1, xi2)")
    )
    sine_omega: float = field(default=1.0, metadata=_doc("sine waveform: frequency [rad/s]"))
    disturbance_function: object = field(default=None, compare=False)
    table_dt: float = field(
        default=1e-3, metadata=_doc("tabulation step of a function waveform [s]")
    )
    sample_time: float | None = field(
        default=None,
        metadata=_doc("sampled-data controllers at this period [s] (absent: continuous)"),
    )
    discretization: str = field(
        default=DEFAULT_DISCRETIZATION, metadata=_doc("zoh | tustin | euler | direct")
    )
    voltage_limit: tuple | None = field(
        default=None, metadata=_doc("|E1| <= a, |E2| <= b [V] (absent: no limits)")
    )
    rate_limit: tuple | None = field(
        default=None, metadata=_doc("|dE1/dt|, |dE2/dt| limits [V/s] (absent: none)")
    )
    delay: bool = field(default=False, metadata=_doc("one sample of computational delay"))
    observer_input: str = field(
        default="applied", metadata=_doc("what the observers read: applied | command")
    )

    def __post_init__(self):
        _check_choice("eps_on", self.eps_on, ("observer", "controller"))
        _check_choice("disturbance", self.disturbance, DISTURBANCE_MODES)
        _check_choice("waveform", self.waveform, WAVEFORMS)
        if self.waveform == "function" and not callable(self.disturbance_function):
            raise ValueError(
                "scenario field disturbance_function: waveform 'function' needs a "
                "callable t -> (xi1, xi2)"
            )
        if not _is_pair(self.sine_amplitude):
            raise ValueError(
                f"scenario field sine_amplitude: need two numbers [A1, A2] "
                f"(got {self.sine_amplitude!r})"
            )
        for v in self.sine_amplitude:
            _check_number("sine_amplitude", v)
        object.__setattr__(self, "sine_amplitude", tuple(float(v) for v in self.sine_amplitude))
        _check_number("sine_omega", self.sine_omega, positive=True)
        _check_number("table_dt", self.table_dt, positive=True)
        if self.sample_time is not None:
            _check_number("sample_time", self.sample_time, positive=True)
            _check_number("T", self.T)
            if self.sample_time > self.T:
                raise ValueError("scenario field sample_time: must not exceed T")
        _check_choice("discretization", self.discretization, DISCRETIZATIONS)
        _check_choice("observer_input", self.observer_input, ("applied", "command"))
        if not isinstance(self.delay, bool):
            raise ValueError("scenario field delay: must be true or false")
        for name in ("voltage_limit", "rate_limit"):
            v = getattr(self, name)
            if v is None:
                continue
            if not _is_pair(v):
                raise ValueError(f"scenario field {name}: need two numbers [E1, E2] (> 0)")
            for x in v:
                _check_number(name, x, positive=True)
            object.__setattr__(self, name, tuple(float(x) for x in v))
        _check_number("beta_scale", self.beta_scale, positive=True)
        for name in ("t0", "tf", "T"):
            _check_number(name, getattr(self, name))
        if not 0.0 <= self.t0 < self.tf <= self.T:
            raise ValueError(
                f"scenario field T: need 0 <= t0 < tf <= T (got {self.t0}, {self.tf}, {self.T})"
            )
        if not _is_pair(self.target):
            raise ValueError(
                f"scenario field target: need two numbers [X, Y] in m (got {self.target!r})"
            )
        for v in self.target:
            _check_number("target", v)
        object.__setattr__(self, "target", tuple(float(v) for v in self.target))
        for name in ("with_motors", "motor_inductance"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"scenario field {name}: must be true or false")
        for ch in ("y1", "y2"):
            t = getattr(self, ch)
            n = 2 if ch == "y1" else 4
            try:
                t.tuning(n, self.eps_on)
            except ValueError as exc:
                raise ValueError(f"scenario field {ch}: {exc}") from None
        s = self.solver
        _check_number("solver.rtol", s.rtol, positive=True)
        _check_number("solver.atol", s.atol, positive=True)
        _check_number("solver.output_dt", s.output_dt, positive=True)

    @property
    def motor_model(self) -> int:
        """0: force/torque inputs; 1: DC motors with L ~ 0 (eq 27); 2: with inductance (eq 26)."""
        if not self.with_motors:
            return 0
        return 2 if self.motor_inductance else 1

    def plant(self, crane: CraneParams | None = None):
        """The simulated crane as a generic :class:`~dobadrc.plants.Plant` (outputs from the
        nominal model)."""
        return _plant(crane or self.crane, self.motor_model, self.nominal, self.target)

    def to_scenario(self, scheme: str = "dob_adrc", crane: CraneParams | None = None) -> Scenario:
        """This experiment in the generic engine: the crane plant, two channels, the
        disturbances.

        ``y1`` (n = 2) drives ``E2`` (``F`` without motors), ``y2`` (n = 4) drives ``E1``
        (``tau``); betas from the nominal model (eq 25, 28) times ``beta_scale``; the SPEC
        disturbances enter ``F_ext``/``tau_ext`` (``force``) or ``E2``/``E1`` (``voltage``).
        """
        gains, y_f = nominal_model(self.nominal, self.target)
        motors = self.motor_model
        b1, b2 = (gains["beta11_star"], gains["beta22_star"]) if motors else (1.0, gains["beta22"])
        in1, in2 = (1, 0) if motors else (0, 1)  # inputs driven by y1, y2
        f1, f2 = (2, 3) if motors else (0, 1)  # generalised-force inputs
        vl = self.voltage_limit or (None, None)
        rl = self.rate_limit or (None, None)
        common = dict(
            scheme=scheme,
            eps_on=self.eps_on,
            beta_scale=self.beta_scale,
            sample_time=self.sample_time,
            discretization=self.discretization,
            delay=self.delay,
            observer_input=self.observer_input,
        )
        chans = (
            Channel(0, in1, 2, beta=b1, tuning=astuple(self.y1), name="y1",
                    reference=RestToRest(0.0, y_f[0], self.t0, self.tf, 4),
                    limit=vl[1], rate_limit=rl[1], **common),
            Channel(1, in2, 4, beta=b2, tuning=astuple(self.y2), name="y2",
                    reference=RestToRest(0.0, y_f[1], self.t0, self.tf, 4),
                    limit=vl[0], rate_limit=rl[0], **common),
        )  # fmt: skip
        d1, d2 = (f1, f2) if self.disturbance == "force" else (in1, in2)
        if self.disturbance == "none":
            dist = ()
        elif self.waveform == "spec":  # xi_ex1 = 10 w + 5 [t >= 5], xi_ex2 = w + 0.5 [t >= 5]
            dist = (SpecWaveform(d1, 10.0, 5.0, 5.0), SpecWaveform(d2, 1.0, 0.5, 5.0))
        elif self.waveform == "sine":
            a1, a2 = self.sine_amplitude
            dist = (
                SineDisturbance(d1, a1, self.sine_omega),
                SineDisturbance(d2, a2, self.sine_omega),
            )
        else:
            fn = self.disturbance_function
            dist = (
                TabulatedDisturbance(d1, lambda t: _row(fn, t, 0), self.table_dt),
                TabulatedDisturbance(d2, lambda t: _row(fn, t, 1), self.table_dt),
            )
        # the first release's error norm averaged over 22 padded slots: kept for its method
        # (exact numbers); another method's norm averages over the run's states
        keep = self.solver.norm_size or self.solver.method != "dopri5"
        solver = self.solver if keep else replace(self.solver, norm_size=22)
        return Scenario(self.plant(crane), chans, dist, self.T, solver, name=f"crane/{scheme}")

    def replace(self, **changes) -> CraneScenario:
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)

    def to_dict(self) -> dict:
        """All settings as a JSON/TOML-ready dict (``crane`` lists only changed parameters)."""
        d = asdict(self)
        default = CraneParams().as_dict()
        d["solver"] = asdict(self.solver)
        d["crane"] = {k: v for k, v in d["crane"].items() if v != default[k]}
        d["nominal"] = {k: v for k, v in d["nominal"].items() if v != default[k]}
        d["target"] = list(self.target)
        d["sine_amplitude"] = list(self.sine_amplitude)
        for name in ("voltage_limit", "rate_limit"):
            if d[name] is not None:
                d[name] = list(d[name])
        fn = d.pop("disturbance_function")
        if fn is not None:
            d["disturbance_function"] = getattr(fn, "__name__", repr(fn))
        return d


def _row(fn, t, k):
    v = np.asarray(fn(t), dtype=float)
    if v.shape != (2, np.size(t)):
        raise ValueError(
            f"disturbance_function(t) must return finite (xi1, xi2) arrays of shape "
            f"(2, {np.size(t)}); got shape {v.shape}"
        )
    return v[k]


@functools.lru_cache(maxsize=64)
def nominal_model(nominal: CraneParams, target: tuple):
    """Gains (eq 25, 28) and flat-output targets of the nominal model (cached)."""
    r1, r3 = flat_output_rows(nominal)
    q_f = _rest_pose(nominal, *target)
    return input_gains(nominal), (float(r1 @ q_f), float(r3 @ q_f))


@functools.lru_cache(maxsize=64)
def _plant(crane, motors, nominal, target):
    return crane_plant(crane, motors, nominal, target=target)


def _is_pair(value) -> bool:
    """A list or tuple of exactly two entries (their type is checked after)."""
    return isinstance(value, (list, tuple)) and len(value) == 2


def _check_choice(name, value, choices):
    if value not in choices:
        raise ValueError(
            f"scenario field {name}: must be one of {', '.join(choices)} (got {value!r})"
        )


def _check_number(name, value, positive=False):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"scenario field {name}: must be a finite number (got {value!r})")
    if positive and value <= 0:
        raise ValueError(f"scenario field {name}: must be > 0 (got {value!r})")
