"""Shared pieces of the command-line interface: the one-line error, parsers of lists and
ranges, atomic writes."""

from __future__ import annotations

import argparse
import sys

from .._files import csv_text, save_figure, write_text

__all__ = [
    "UsageError",
    "Parser",
    "float_list",
    "pair",
    "write_text",
    "save_figure",
    "csv_text",
    "given",
    "refuse_given",
    "say_if_compiling",
    "old_crane_file",
]


class UsageError(Exception):
    """A user error to report in one line with exit status 2."""


class _Help(argparse.HelpFormatter):
    """Shows each option's default, when it has one worth saying (not None, not False)."""

    def _get_help_string(self, action):
        text = action.help or ""
        d = action.default
        if d in (None, False, argparse.SUPPRESS) or d == [] or "%(default)" in text:
            return text
        if action.option_strings:
            return f"{text} (default: %(default)s)".strip()
        return text


class Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line (exit 2) and whose help shows defaults."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", _Help)
        super().__init__(*args, **kwargs)

    def error(self, message):  # one line, exit 2 (argparse prints usage + message)
        raise UsageError(f"{self.prog}: {message}")

    def parse_known_args(self, args=None, namespace=None):
        """As argparse's, refusing a single-valued option given twice (argparse would
        silently keep the last: ``--beta 1 --beta 2``)."""
        argv = list(sys.argv[1:] if args is None else args)
        seen, given = set(), set()
        for tok in argv:
            if tok == "--" or tok in self._subparser_names():
                break  # the rest is the sub-command's
            if not tok.startswith("-"):
                continue
            action = self._option_string_actions.get(tok.split("=", 1)[0])
            if action is None:
                continue
            given.add(action.dest)
            if not isinstance(action, argparse._StoreAction):
                continue  # flags and repeatable options (append)
            if action.dest in seen:
                self.error(f"{'/'.join(action.option_strings)} given twice; give it once")
            seen.add(action.dest)
        ns, rest = super().parse_known_args(args, namespace)
        ns._given = set(getattr(ns, "_given", ())) | given
        return ns, rest

    def _subparser_names(self):
        for a in self._actions:
            if isinstance(a, argparse._SubParsersAction):
                return a.choices
        return ()


def given(args, *dests) -> list[str]:
    """The options among ``dests`` (argparse destinations) that the command line gave, as
    ``--flag`` names."""
    have = getattr(args, "_given", set())
    return ["--" + d.replace("_", "-") for d in dests if d in have]


def refuse_given(args, dests, why: str) -> None:
    """Refuse, in one line, the options among ``dests`` that were given: they would not act
    (``why`` says where they do: "<option> acts <why>")."""
    bad = given(args, *dests)
    if bad:
        raise UsageError(f"{', '.join(bad)} {'acts' if len(bad) == 1 else 'act'} {why}")


def add_paper_tuning(p, required: bool) -> None:
    """The paper's tuning flags (eq 16-17): ``--wn``, ``--zeta``, ``--eps``, ``--eps-on``."""
    p.add_argument("--wn", type=float, required=required, help="natural frequency [rad/s], > 0")
    p.add_argument("--zeta", type=float, required=required, help="damping ratio, > 0")
    p.add_argument("--eps", type=float, required=required, help="separation factor in (0, 1)")
    p.add_argument(
        "--eps-on",
        choices=("observer", "controller"),
        default="observer",
        help="which polynomial gets the fast poles wn/eps",
    )


def float_list(text: str) -> list[float]:
    """Comma-separated numbers."""
    try:
        vals = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected comma-separated numbers, got {text!r}"
        ) from None
    if not vals:
        raise argparse.ArgumentTypeError("expected at least one number")
    return vals


def pair(text: str) -> list[float]:
    """Two comma-separated numbers."""
    vals = float_list(text)
    if len(vals) != 2:
        raise argparse.ArgumentTypeError(f"expected two numbers E1,E2 (got {text!r})")
    return vals


def say_if_compiling(engine: str) -> None:
    """One line on stderr when the coming run compiles the fast engine (cold numba cache)."""
    from ..simulation._engines import compile_notice

    if notice := compile_notice(engine):
        print(f"dobadrc: {notice}", file=sys.stderr, flush=True)


def scenario_from_file(path: str):
    """``(Scenario, kind)`` of a config file: ``"generic"`` (a ``[plant]`` table) or
    ``"crane"`` (a crane scenario file)."""
    from ..config._parser import is_generic_config, load_config

    if is_generic_config(path):
        return load_config(path), "generic"
    return old_crane_file(path).to_scenario(), "crane"


def param_names(text: str | None, scenario, kind: str):
    """The plant parameters named in ``text`` (``a,b``; each checked against the plant), or
    the default: the crane's :data:`~dobadrc.plants.crane.UNCERTAIN_PARAMS`, or ``None``
    (every parameter) for another plant."""
    if text:
        names = tuple(n.strip() for n in text.split(",") if n.strip())
        for n in names:
            scenario.plant.param_index(n)  # a ValueError names the known parameters
        return names
    if kind == "crane":
        from ..plants.crane._plant import UNCERTAIN_PARAMS

        return UNCERTAIN_PARAMS
    return None


#: notes for the end of a command that succeeds (an error stays one line)
NOTES: list = []


def old_crane_file(path: str):
    """The :class:`~dobadrc.experiments.crane.CraneScenario` of an old crane scenario file,
    with a note (said once, after the command succeeds) on how to rewrite it."""
    from ..experiments.crane import load_scenario

    scenario = load_scenario(path)
    note = (f"dobadrc: note: {path} is a crane scenario file, the old format (read for this "
            f"release); rewrite it with: dobadrc config upgrade {path} > NEW.toml")  # fmt: skip
    if note not in NOTES:
        NOTES.append(note)
    return scenario
