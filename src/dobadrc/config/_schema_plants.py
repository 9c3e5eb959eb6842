"""The ``[plant]`` tables of the configuration schema: a Python plant, an LTI plant (numbers
or expressions of named parameters), a transfer function, and the built-in library."""

from __future__ import annotations

from ._keys import _KIND, _NAME, _SIGNAL_NAMES, REQUIRED, ConfigKey, ConfigTable, Note

__all__ = ["plant_tables"]


def plant_tables() -> tuple:
    """The ``[plant]`` variants, one :class:`~dobadrc.config._keys.ConfigTable` each."""
    return (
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
    )
