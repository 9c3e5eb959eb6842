"""``dobadrc config show NAME`` and ``dobadrc config upgrade OLD.toml``: the shipped presets, and
old crane scenario files rewritten in the one config format every command reads."""

from __future__ import annotations

import sys

from ._common import Parser, UsageError

__all__ = ["add_config"]


def add_config(sub):
    """Register the ``config`` command on the sub-parsers ``sub``."""
    p = sub.add_parser("config", help="shipped presets (crane); rewrite an old crane scenario file")
    csub = p.add_subparsers(dest="config_command", parser_class=Parser, required=True)
    show = csub.add_parser("show", help="print a shipped config (crane: the paper's experiment)")
    show.add_argument("name", help="preset name (crane)")
    show.set_defaults(func=_show)
    up = csub.add_parser("upgrade", help="print an old crane scenario file as a config in the "
                         "format every command reads")  # fmt: skip
    up.add_argument("old", help="crane scenario file (TOML without a [plant] table)")
    up.add_argument("--scheme", default="dob_adrc", help="scheme of both channels (default "
                    "dob_adrc; roeso_adrc, leso_adrc)")  # fmt: skip
    up.set_defaults(func=_upgrade)


def _show(args):
    from ..config._presets import preset_text

    try:
        sys.stdout.write(preset_text(args.name))
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    return 0


def _upgrade(args):
    from .._toml import dumps, read_toml
    from ..experiments.crane import load_scenario
    from ..experiments.crane._as_config import crane_config

    if "plant" in read_toml(args.old):
        raise UsageError(f"{args.old} is already in the config format (it has a [plant] table)")
    try:
        data = crane_config(load_scenario(args.old), args.scheme)
    except ValueError as exc:
        raise UsageError(f"{args.old}: {exc}") from None
    sys.stdout.write(dumps(data))
    return 0
