"""``dobadrc app [--port P] [--config F] [--no-browser]``: the tuning page on 127.0.0.1."""

from __future__ import annotations

import os

from ._common import UsageError

__all__ = ["add_app"]


def add_app(sub):
    """Register the ``app`` command on the sub-parsers ``sub``."""
    p = sub.add_parser("app", help="interactive tuning page in the browser (127.0.0.1 only)")
    p.add_argument("--port", type=int, default=5006, help="TCP port on 127.0.0.1")
    p.add_argument("--config", help="a config file (dobadrc run's TOML) or a crane scenario "
                   "file; default: the paper's crane")  # fmt: skip
    p.add_argument("--no-browser", action="store_true", help="do not open a browser")
    p.set_defaults(func=_app)


def _app(args):
    if not 1 <= args.port <= 65535:
        raise UsageError(f"--port must be in 1..65535 (got {args.port})")
    try:
        import panel  # noqa: F401
    except ImportError:
        raise UsageError("dobadrc app needs Panel: pip install 'dobadrc[app]'") from None
    from .._toml import read_toml
    from ..app._server import serve
    from ..config._parser import is_generic_config
    from ..config._presets import preset_path
    from ..experiments.crane._as_config import crane_config
    from ._common import old_crane_file

    base_dir, fixed = ".", True
    if args.config is None:
        config = read_toml(str(preset_path("crane")))
    elif is_generic_config(args.config):
        config = read_toml(args.config)
        base_dir, fixed = os.path.dirname(os.path.abspath(args.config)), False
        if config.get("plant", {}).get("kind") == "crane":
            fixed = True
    else:
        config = crane_config(old_crane_file(args.config))
    try:
        serve(config, base_dir, args.port, open_browser=not args.no_browser, fixed_order=fixed)
    except OSError as exc:
        raise UsageError(f"cannot serve on 127.0.0.1:{args.port}: {exc.strerror or exc}") from None
    return 0
