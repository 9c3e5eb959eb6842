"""Serve the tuning page on 127.0.0.1 (never on another interface) until Ctrl-C."""

from __future__ import annotations

import logging
import os
import time

from .._console import consumed
from ._model import AppModel
from ._page import TuningPage

__all__ = ["ADDRESS", "make_server", "serve"]

#: the only interface the page is served on
ADDRESS = "127.0.0.1"


def make_server(model: AppModel, port: int, fixed_order: bool = False):
    """A Bokeh/Panel server of the page of ``model`` on ``127.0.0.1:port`` (not started).

    Every browser session gets its own :class:`~dobadrc.app.TuningPage` over the one
    ``model`` (one plant, compiled once).
    """
    import panel as pn

    for name in ("bokeh", "tornado"):
        logging.getLogger(name).setLevel(logging.WARNING)

    def page():
        return TuningPage(model, fixed_order).layout

    origins = [f"{ADDRESS}:{port}", f"localhost:{port}"]
    server = pn.serve({"/": page}, address=ADDRESS, port=port, show=False, start=False,
                      websocket_origin=origins, title="dobadrc tuning", threaded=False,
                      print=False, check_unused_sessions_milliseconds=2000,
                      unused_session_lifetime_milliseconds=10000)  # fmt: skip
    server._tornado.transforms.append(_guard(set(origins)))
    _refuse_early(server, set(origins))
    return server


#: browser sessions served at once (each holds its page, plots and worker, ~6 MB)
MAX_SESSIONS = 16


def _refuse_early(server, hosts: set) -> None:
    """Refuse, before any handler runs (before a session and its page are made): a request
    whose ``Host`` is not the page's own (403), and a new page while :data:`MAX_SESSIONS`
    are open (503).  160 plain requests had grown the server from 200 MB to 1.9 GB."""
    from tornado.web import ErrorHandler

    app = server._tornado
    find = app.find_handler

    def find_handler(request, **kwargs):
        if request.host not in hosts:
            return app.get_handler_delegate(request, ErrorHandler, {"status_code": 403})
        if request.path == "/" and len(server.get_sessions("/")) >= MAX_SESSIONS:
            return app.get_handler_delegate(request, ErrorHandler, {"status_code": 503})
        return find(request, **kwargs)

    app.find_handler = find_handler


#: what the page may load: itself only (Bokeh's and Panel's scripts are served by it)
CSP = (
    "default-src 'self'; script-src 'self' 'unsafe-inline' 'unsafe-eval'; "
    "style-src 'self' 'unsafe-inline'; img-src 'self' data: blob:; "
    "connect-src 'self' ws: wss:; frame-ancestors 'none'"
)


def _guard(hosts: set):
    """A tornado output transform: every response carries :data:`CSP`, and a request whose
    ``Host`` is not the page's own (``127.0.0.1:PORT``, ``localhost:PORT``: a web page the
    user visits that rebinds its name to 127.0.0.1) is answered 403 with no body.  Sessions a
    request made but no browser opened are dropped after 10 s (Bokeh's unused-session
    lifetime), so requests from elsewhere cannot grow the server."""
    from tornado.web import OutputTransform

    class Guard(OutputTransform):
        def __init__(self, request):
            self.ok = request.host in hosts

        def transform_first_chunk(self, status_code, headers, chunk, finishing):
            headers["Content-Security-Policy"] = CSP
            headers["X-Content-Type-Options"] = "nosniff"
            if not self.ok:
                headers["Content-Length"] = "0"
                return 403, headers, b""
            return status_code, headers, chunk

        def transform_chunk(self, chunk, finishing):
            return chunk if self.ok else b""

    return Guard


def serve(config: dict, base_dir: str = ".", port: int = 5006, *, open_browser: bool = True,
          fixed_order: bool = False, log=print) -> None:  # fmt: skip
    """Build the model (the plant once, the engine compiled by a first run), serve the page,
    print its URL and run until Ctrl-C (which stops the server and returns)."""
    from ..simulation._engines import compile_notice

    t0 = time.perf_counter()
    log("dobadrc app: building the plant and its loops ...", flush=True)
    model = AppModel(config, base_dir)
    note = compile_notice()
    log(f"dobadrc app: {note or 'loading the compiled engine'} ...", flush=True)
    first = model.evaluate(model.config)  # compiles (or loads) the engine before serving
    if not first.ok:
        raise ValueError(first.message)
    log(f"dobadrc app: first run done ({time.perf_counter() - t0:.1f} s); starting the "
        "server ...", flush=True)  # fmt: skip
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
