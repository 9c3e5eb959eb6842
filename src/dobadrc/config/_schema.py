"""Every key of the configuration file (``dobadrc run``, ``sweep --config``, ``tune``): its
type, default and meaning, in one place.

The parser (:mod:`dobadrc.config._parser`) accepts exactly these keys and takes its
defaults from here; the documentation's configuration reference is rendered from the same
tables (:func:`config_tables`), so the two cannot drift apart.  Defaults that belong to a
library type (a :class:`~dobadrc.loop.Channel` field, a
:class:`~dobadrc.loop.SolverSettings` field, a reference's or disturbance's argument)
are read from that type, not repeated here.
"""

from __future__ import annotations

import dataclasses
import functools
import inspect
from dataclasses import dataclass

from ..disturbances import SineDisturbance, SpecWaveform, StepDisturbance
from ..loop._scenario import Channel
from ..loop._solver import SolverSettings
from ..noise import MeasurementNoise
from ..references import ConstantReference, RestToRest

__all__ = ["REQUIRED", "ConfigKey", "ConfigTable", "Note", "config_tables", "table"]


class _Required:
    def __repr__(self):
        return "required"


#: the default of a key that must be given
REQUIRED = _Required()


class Note(str):
    """A default that is described, not a value (``Note("the plant's")``)."""


@dataclass(frozen=True)
class ConfigKey:
    """One key: ``name``, its ``type`` (as the error messages word it), ``default``
    (:data:`REQUIRED`, ``None`` for "absent", or a value) and ``doc`` (meaning and units)."""

    name: str
    type: str
    doc: str
    default: object = None


@dataclass(frozen=True)
class ConfigTable:
    """One TOML table (``path``, e.g. ``"[[channel]]"``), when it applies, and its keys."""

    id: str
    path: str
    doc: str
    keys: tuple

    def names(self) -> set:
        """The accepted key names."""
        return {k.name for k in self.keys}

    def default(self, name: str):
        """The default of key ``name``."""
        return next(k.default for k in self.keys if k.name == name)


def _field(cls, name):
    """The default of dataclass field ``name`` of ``cls``."""
    f = next(f for f in dataclasses.fields(cls) if f.name == name)
    if f.default is not dataclasses.MISSING:
        return f.default
    if f.default_factory is not dataclasses.MISSING:
        return f.default_factory()
    return REQUIRED


def _arg(cls, name):
    """The default of constructor argument ``name`` of ``cls``."""
    d = inspect.signature(cls).parameters[name].default
    return REQUIRED if d is inspect.Parameter.empty else d


_SOLVER = (
    ("rtol", "number > 0", "relative tolerance"),
    ("atol", "number > 0", "absolute tolerance"),
    ("output_dt", "number > 0", "sampling of recorded signals [s]"),
    ("max_steps", "integer >= 1", "step budget per run"),
    (
        "norm_size",
        "integer >= 1",
        "the error norm averages over this many states (the crane experiment's: 22)",
    ),
    ("method", "string", "the fast engine's integrator: dopri5 (Dormand-Prince 5(4)) or dop853"),
)


#: the sampled-data keys of a channel (defaults: the Channel fields)
_SAMPLED = (
    ("sample_time", "number > 0", "sampled-data controller [s] (absent: continuous)"),
    ("discretization", "string", "zoh | tustin | euler | direct"),
    ("limit", "number or [lo, hi]",
     "magnitude limit on the total input (L: [-L, L]; [lo, hi], inf: a free side), "
     "continuous channels too"),
    ("rate_limit", "number > 0", "sampled channels: slew-rate limit [input units/s]"),
    ("delay", "bool", "one sample of computational delay"),
    ("observer_input", "string", "applied | command: what the observers read"),
)  # fmt: skip

#: the keys of ``[channel.noise]`` (defaults: the MeasurementNoise fields)
_NOISE = (
    ("std", "number >= 0", "standard deviation [output units] (per sample when sampled)"),
    ("bandwidth_hz", "number > 0", "continuous channels (required there): the bandwidth [Hz]"),
    ("quantization", "number >= 0", "sampled channels: quantiser step [output units]"),
    ("seed", "integer >= 0", "seed of the draws (with the channel's index)"),
)

_KIND = "selects this table's variant"

#: the signal names a Python or an expression-LTI plant may give
_SIGNAL_NAMES = (
    ConfigKey("states", "list of names", "names of x, in order (plots, CSV)", Note("x0, x1, ...")),
    ConfigKey("inputs", "list of names", "names of u, in order", Note("u0, u1, ...")),
    ConfigKey("outputs", "list of names", "names of y, in order", Note("y0, y1, ...")),
)


def _disturbance(kind: str, cls, doc: str, docs: dict) -> ConfigTable:
    """The table of a disturbance ``kind``: ``kind``, ``input`` and the numeric arguments of
    ``cls`` (defaults read from its signature)."""
    args = (
        ConfigKey(name, "number", docs[name], _arg(cls, name))
        for name in inspect.signature(cls).parameters
        if name != "input"
    )
    return ConfigTable(
        f"disturbance_{kind}",
        f'[[disturbance]] kind = "{kind}"',
        doc,
        (
            ConfigKey("kind", "string", _KIND, REQUIRED),
            ConfigKey("input", "index >= 0", "plant input it is added to", 0),
            *args,
        ),
    )


_NAME = ConfigKey("name", "string", "label of the plant in results", None)


@functools.cache
def config_tables() -> tuple:
    """All tables of the configuration file, in the order the reference lists them."""
    ch = Channel
    bez = {
        "initial": "value before the transition",
        "final": "value after it",
        "t0": "start of the transition [s]",
        "tf": "its end [s]",
        "r": "order of the rest-to-rest blend (derivatives 1..r vanish at both ends)",
    }
    return (
        ConfigTable(
            "top",
            "(top level)",
            "The scenario.",
            (
                ConfigKey("t_final", "number > 0", "simulated horizon [s]", 10.0),
                ConfigKey("name", "string", "label of the scenario", ""),
                ConfigKey("plant", "table", "the plant (below)", REQUIRED),
                ConfigKey("channel", "array of tables", "the loops, at least one", REQUIRED),
                ConfigKey("disturbance", "array of tables", "added to plant inputs", None),
                ConfigKey("solver", "table", "integrator settings", None),
            ),
        ),
        ConfigTable(
            "plant_python",
            '[plant] kind = "python"',
            "A plant from Python functions f(t, x, u, p) -> dx/dt and h(t, x, u, p) -> y "
            "(python-control's updfcn/outfcn convention; p the parameters in file order).",
            (
                ConfigKey("kind", "string", _KIND, REQUIRED),
                ConfigKey("file", "path", "the plant file, relative to the config file", None),
                ConfigKey("module", "string", "instead of file: an importable module", None),
                ConfigKey(
                    "rhs",
                    "string",
                    "name of f in the file (dx/dt, or x_{k+1} with sample_time)",
                    REQUIRED,
                ),
                ConfigKey(
                    "sample_time",
                    "number > 0",
                    "a discrete-time plant [s]: rhs gives "
                    "the next state; the channels run at this rate",
                    None,
                ),
                ConfigKey("output", "string", "name of h in the file", REQUIRED),
                ConfigKey(
                    "x0",
                    "list of numbers",
                    "initial state (fixes the state count)",
                    Note("zeros, when states names them; else required"),
                ),
                ConfigKey("params", "table of numbers", "the parameters p, in this order", None),
                *_SIGNAL_NAMES,
                ConfigKey(
                    "operating_point",
                    "table: x, u",
                    "the rest state (x, u) the loop is linearised at, at these parameters (f "
                    "must vanish there; a sweep that changes them solves for it)",
                    Note("solved for: the holding inputs with the outputs at the references' ends"),
                ),  # fmt: skip
                _NAME,
            ),
        ),
        ConfigTable(
            "plant_lti",
            '[plant] kind = "lti"',
            "A linear plant x' = Ax + Bu, y = Cx (D must be zero); its entries are the "
            "parameters A[i,j], ..., or, with [plant.params], numbers and expressions of "
            'those named parameters ("-k/m"), which are then the parameters.',
            (
                ConfigKey("kind", "string", _KIND, REQUIRED),
                ConfigKey("A", "list of rows", "state matrix (numbers or expressions)", REQUIRED),
                ConfigKey("B", "list of rows", "input matrix", REQUIRED),
                ConfigKey("C", "list of rows", "output matrix", REQUIRED),
                ConfigKey("D", "list of rows", "feedthrough (zero)", None),
                ConfigKey("x0", "list of numbers", "initial state", Note("zeros")),
                ConfigKey(
                    "params",
                    "table of numbers",
                    "physical parameters the entries name (m = 0.5)",
                    None,
                ),
                *_SIGNAL_NAMES,
                _NAME,
            ),
        ),
        ConfigTable(
            "plant_tf",
            '[plant] kind = "tf"',
            "A single-input single-output transfer function num(s) / den(s), strictly "
            "proper, realised as python-control's tf2ss does; its input is input 0, its "
            "output output 0, and its state-space entries are the parameters A[i,j], ...",
            (
                ConfigKey("kind", "string", _KIND, REQUIRED),
                ConfigKey("num", "list of numbers", "numerator, highest power first", REQUIRED),
                ConfigKey(
                    "den", "list of numbers", "denominator, highest power first", REQUIRED
                ),  # fmt: skip
                ConfigKey("x0", "list of numbers", "initial state", Note("zeros")),
                _NAME,
            ),
        ),
        ConfigTable(
            "plant_builtin",
            '[plant] kind = "pendulum" | "dc_motor" | "two_mass" | "chain" | "crane"',
            "A plant of the library (dobadrc.plants), its parameters overridden by name.",
            (
                ConfigKey("kind", "string", _KIND, REQUIRED),
                ConfigKey("params", "table of numbers", "parameter overrides by name", None),
                ConfigKey("x0", "list of numbers", "initial state", Note("the plant's")),
                ConfigKey("order", "index >= 0", "chain only: its order n", 2),
            ),
        ),
        ConfigTable(
            "channel",
            "[[channel]]",
            "One SISO loop (dobadrc.Channel).",
            (
                ConfigKey(
                    "name", "string", "label in results and CSV columns", Note("output's name")
                ),
                ConfigKey("output", "index >= 0", "plant output it controls", _field(ch, "output")),
                ConfigKey("input", "index >= 0", "plant input it drives", _field(ch, "input")),
                ConfigKey(
                    "order", "index >= 0", "order n of the chain e^(n) = beta u + xi", REQUIRED
                ),
                ConfigKey(
                    "scheme",
                    "string",
                    "roeso_adrc | dob_adrc | leso_adrc | pid (n <= 2)",
                    "dob_adrc",
                ),
                ConfigKey(
                    "beta", "number", "input gain [output units / input unit / s^n]", REQUIRED
                ),
                ConfigKey("wn", "number > 0", "controller bandwidth [rad/s] (eq 16-17)", REQUIRED),
                ConfigKey("zeta", "number > 0", "damping of q(s; w)", REQUIRED),
                ConfigKey("eps", "number > 0", "observer at wn/eps (eps_on observer)", REQUIRED),
                ConfigKey(
                    "eps_on",
                    "string",
                    "observer | controller: which polynomial eps speeds up",
                    _field(ch, "eps_on"),
                ),
                ConfigKey(
                    "wc",
                    "number > 0",
                    "instead of wn, zeta, eps: Gao's controller bandwidth [rad/s]",
                    None,
                ),
                ConfigKey("wo", "number > 0", "and observer bandwidth [rad/s]", None),
                ConfigKey(
                    "feedforward",
                    "bool or number",
                    "true: u_ff = r^(n)/(beta_scale beta); a number: that gain",
                    _field(ch, "feedforward"),
                ),
                ConfigKey(
                    "beta_scale",
                    "number > 0",
                    "controller designed with beta_scale * beta (eq 35)",
                    _field(ch, "beta_scale"),
                ),
                ConfigKey("reference", "table", "r(t) (below)", Note("constant 0")),
                ConfigKey("noise", "table", "sensor noise and quantisation (below)", None),
                *(ConfigKey(name, kind, doc, _field(ch, name)) for name, kind, doc in _SAMPLED),
                ConfigKey(
                    "tracking_band",
                    "number > 0",
                    "tracked: |e| within this over the last 10 % of the run [output units]",
                    Note("2 % of |r(T) - y(0)|, or 0.02"),
                ),
            ),
        ),
        ConfigTable(
            "reference_bezier",
            '[channel.reference] kind = "bezier" (default)',
            "Rest-to-rest Bezier blend y = initial + (final - initial) psi((t - t0)/(tf - t0)) "
            "(SPEC section 2).",
            (
                ConfigKey("kind", "string", _KIND, "bezier"),
                *(
                    ConfigKey(
                        k, "index >= 0" if k == "r" else "number", bez[k], _arg(RestToRest, k)
                    )
                    for k in inspect.signature(RestToRest).parameters
                ),
            ),
        ),
        ConfigTable(
            "reference_constant",
            '[channel.reference] kind = "constant"',
            "A constant set point.",
            (
                ConfigKey("kind", "string", _KIND, REQUIRED),
                ConfigKey("value", "number", "the set point", _arg(ConstantReference, "value")),
            ),
        ),
        ConfigTable(
            "noise",
            "[channel.noise]",
            "Seeded sensor noise and quantisation on the measurement the controller reads "
            "(the ISE and the verdicts stay on the true error).",
            tuple(ConfigKey(n, k, doc, _field(MeasurementNoise, n)) for n, k, doc in _NOISE),
        ),
        _disturbance(
            "step",
            StepDisturbance,
            "amplitude * [t >= time] added to a plant input.",
            {"amplitude": "height [input units]", "time": "when [s]"},
        ),
        _disturbance(
            "sine",
            SineDisturbance,
            "amplitude * sin(omega t + phase) for t >= start.",
            {"amplitude": "[input units]", "omega": "[rad/s]", "phase": "[rad]", "start": "[s]"},
        ),
        _disturbance(
            "spec",
            SpecWaveform,
            "SPEC's waveform amplitude exp(-sin^2(0.2 t)) sin(4t) cos(t) + step [t >= step_time].",
            {"amplitude": "[input units]", "step": "[input units]", "step_time": "[s]"},
        ),
        ConfigTable(
            "solver",
            "[solver]",
            "The integrator (Dormand-Prince 5(4), or DOP853 with ``method``).",
            tuple(
                ConfigKey(name, kind, doc, _field(SolverSettings, name))
                for name, kind, doc in _SOLVER
            ),
        ),
    )


@functools.cache
def _by_id() -> dict:
    return {t.id: t for t in config_tables()}


def table(table_id: str) -> ConfigTable:
    """The table with this ``id`` (``"channel"``, ``"solver"``, ``"disturbance_step"``...)."""
    return _by_id()[table_id]
