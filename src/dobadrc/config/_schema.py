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

import functools
import inspect

from ..disturbances import SineDisturbance, SpecWaveform, StepDisturbance
from ..loop._scenario import Channel
from ..loop._solver import SolverSettings
from ..noise import MeasurementNoise
from ..references import ConstantReference, RestToRest
from ._keys import _KIND, REQUIRED, ConfigKey, ConfigTable, Note, _arg, _field
from ._schema_plants import plant_tables

__all__ = ["config_tables", "table"]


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
                ConfigKey(
                    "group",
                    "array of tables",
                    "MIMO channels decoupled through B_hat (below)",
                    None,
                ),
                ConfigKey("solver", "table", "integrator settings", None),
            ),
        ),
        ConfigTable(
            "group",
            "[[group]]",
            "Channels decoupled through a known input gain matrix: u = B_hat^-1 (v - f_hat), "
            "each channel's output then a chain of its own (MIMO, flat systems).",
            (
                ConfigKey(
                    "channels", "list of names", "the group's channels, B_hat's rows", REQUIRED
                ),
                ConfigKey(
                    "B_hat",
                    "list of rows",
                    "gains of the channels' inputs in the outputs' n-th derivatives",
                    REQUIRED,
                ),
                ConfigKey("f_hat", "list of numbers", "known constant drift", Note("zeros")),
            ),
        ),
        *plant_tables(),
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
                ConfigKey(
                    "extension",
                    "integer >= 1",
                    "gpi_adrc: the GPI observer's extension degree m, xi^(m) = 0",
                    Note("2"),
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
