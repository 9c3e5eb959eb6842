"""Serve the tuning page on 127.0.0.1 (never on another interface) until Ctrl-C."""

from __future__ import annotations

import logging
import os
import time

from .._interrupt import consumed
from .model import AppModel
from .page import TuningPage

__all__ = ["ADDRESS", "make_server", "serve"]

#: the only interface the page is served on
ADDRESS = "127.0.0.1"


def make_server(model: AppModel, port: int, fixed_order: bool = False):
    """A Bokeh/Panel server of the page of ``model`` on ``127.0.0.1:port`` (not started).

    Every browser session gets its own :class:`~dobadrc.app.page.TuningPage` over the one
    ``model`` (one plant, compiled once).
    """
    import panel as pn

    for name in ("bokeh", "tornado"):
        logging.getLogger(name).setLevel(logging.WARNING)

    def page():
        return TuningPage(model, fixed_order).layout

    origins = [f"{ADDRESS}:{port}", f"localhost:{port}"]
    return pn.serve({"/": page}, address=ADDRESS, port=port, show=False, start=False,
                    websocket_origin=origins, title="dobadrc tuning", threaded=False,
                    print=False)  # fmt: skip


def serve(config: dict, base_dir: str = ".", port: int = 5006, open_browser: bool = True,
          fixed_order: bool = False, log=print) -> None:  # fmt: skip
    """Build the model (the plant once, the engine compiled by a first run), serve the page,
    print its URL and run until Ctrl-C (which stops the server and returns)."""
    t0 = time.perf_counter()
    model = AppModel(config, base_dir)
    first = model.evaluate(model.config)  # compiles (or loads) the engine before serving
    if not first.ok:
        raise ValueError(first.message)
    server = make_server(model, port, fixed_order)
    server.start()
    url = f"http://{ADDRESS}:{port}/"
    log(f"dobadrc app: serving {config.get('name') or 'the loop'} at {url} (ready in "
        f"{time.perf_counter() - t0:.1f} s; Ctrl-C stops)", flush=True)  # fmt: skip
    if open_browser and os.environ.get("DISPLAY", os.name == "nt"):
        import webbrowser

        server.io_loop.add_callback(lambda: webbrowser.open(url))
    try:
        server.io_loop.start()
    except KeyboardInterrupt:
        consumed()  # Ctrl-C is how the server is stopped: not an interrupted command
    finally:
        server.stop()
        log("dobadrc app: stopped", flush=True)
