"""The tuning page (Panel, Bokeh plots): widgets that edit the configuration, plots and numbers
that follow it.

Per channel: the scheme, the order (where the plant allows), ``(wn, zeta, eps)`` and the eps
reading, or ``(wc, wo)`` for LESO-ADRC, as sliders with typed value boxes, and an input
limit; for the loop: the beta scale, the sample time and the discretisation.  Every change is
debounced (:data:`DEBOUNCE_S`) and computed in a worker thread; a computation overtaken by a
newer change is dropped, so the page stays responsive.  Results arrive in two steps: the
simulation with its plots first, then the margins (cached per design).
"""

from __future__ import annotations

import copy
import functools
import html
import io
import math
import os
import threading
import time

from ..design import SCHEMES
from ._model import MARGINS_ON, AppModel, Evaluation
from ._numbers import numbers_html
from ._plots import Plots

__all__ = ["DEBOUNCE_S", "SETTLE_S", "TuningPage"]

#: seconds a change waits for the next one before it is computed
DEBOUNCE_S = 0.05
#: seconds the margins wait after the plots were sent (the browser draws meanwhile)
SETTLE_S = 0.25
#: print the server side of every update's latency (``DOBADRC_APP_TRACE=1``)
TRACE = bool(os.environ.get("DOBADRC_APP_TRACE"))


class TuningPage:
    """One browser session's page over an :class:`~dobadrc.app.AppModel`.

    ``layout`` is the Panel object served; :meth:`request` schedules an evaluation of the
    current configuration (called by every widget).
    """

    def __init__(self, model: AppModel, fixed_order: bool):
        import panel as pn

        self.pn = pn
        self.model = model
        self.config = copy.deepcopy(model.config)
        self.fixed_order = fixed_order
        self.last: Evaluation | None = None
        self._gen = 0
        self._wake = threading.Event()
        self._lock = threading.Lock()
        self._doc = pn.state.curdoc
        self._alive = True
        self._watchers: list = []
        self._doc.on_session_destroyed(lambda _ctx: self.close())
        self._build()
        self._margin_job = None  # the latest (evaluation, gen) whose margins are wanted
        self._margin_wake = threading.Event()
        threading.Thread(target=self._worker, daemon=True, name="dobadrc-app").start()
        threading.Thread(target=self._margin_worker, daemon=True,
                         name="dobadrc-app-margins").start()  # fmt: skip
        self.request()

    # --- widgets -------------------------------------------------------------------------
    def _slider(self, name, value, start, end, step, css, *, on_change=None):
        w = self.pn.widgets.EditableFloatSlider(label=name, value=float(value), start=start,
                                                end=end, step=step, css_classes=[css],
                                                sizing_mode="stretch_width")  # fmt: skip
        self._watch(w, on_change or (lambda e: self.request()))
        return w

    def _set_for_all(self, key):
        """A loop widget was changed: from now on its value applies to every channel (until
        then each channel keeps the value its config gives it)."""
        self._loop_set.add(key)
        self.request()

    def _channel_widgets(self, k, ch):
        pn = self.pn
        name = ch.get("name", f"ch{k}")
        scheme = pn.widgets.Select(
            label="scheme",
            value=ch.get("scheme", "dob_adrc"),
            options=list(SCHEMES),
            css_classes=[f"{name}-scheme"],
        )
        order = pn.widgets.IntInput(
            label="order n",
            value=int(ch["order"]),
            start=1,
            end=8,
            disabled=self.fixed_order,
            css_classes=[f"{name}-order"],
        )
        wn0 = float(ch.get("wn", ch.get("wc", 1.0)))
        eps0 = float(ch.get("eps", 0.25))
        w = {
            "scheme": scheme,
            "order": order,
            "wn": self._slider("wn [rad/s]", wn0, wn0 / 10, wn0 * 10, wn0 / 100, f"{name}-wn"),
            "zeta": self._slider("zeta", ch.get("zeta", 1.0), 0.2, 5.0, 0.01, f"{name}-zeta"),
            "eps": self._slider("eps", eps0, 0.02, 0.95, 0.01, f"{name}-eps"),
            "eps_on": pn.widgets.Select(label="eps on", value=ch.get("eps_on", "observer"),
                                        options=["observer", "controller"]),  # fmt: skip
            "wc": self._slider("wc [rad/s]", ch.get("wc", wn0), wn0 / 10, wn0 * 10, wn0 / 100,
                               f"{name}-wc"),  # fmt: skip
            "wo": self._slider("wo [rad/s]", ch.get("wo", wn0 / eps0), wn0 / 10, wn0 * 100,
                               wn0 / 100, f"{name}-wo"),  # fmt: skip
            "limit_lo": pn.widgets.FloatInput(label="input limit: low (empty: none)",
                                              value=_limits(ch)[0],
                                              css_classes=[f"{name}-limit-lo"]),
            "limit_hi": pn.widgets.FloatInput(label="input limit: high (empty: none)",
                                              value=_limits(ch)[1],
                                              css_classes=[f"{name}-limit-hi"]),
        }  # fmt: skip
        for key in ("scheme", "order", "eps_on", "limit_lo", "limit_hi"):
            self._watch(w[key], lambda e: self.request())
        self._watch(scheme, lambda e, w=w: self._show_tuning(w))
        self._show_tuning(w)
        return name, w

    def _show_tuning(self, w):
        leso = w["scheme"].value == "leso_adrc"
        for key in ("wn", "zeta", "eps", "eps_on"):
            w[key].visible = not leso
        for key in ("wc", "wo"):
            w[key].visible = leso

    def _build(self):
        pn = self.pn
        self.channels = [
            self._channel_widgets(k, ch) for k, ch in enumerate(self.config["channel"])
        ]
        chans = self.config["channel"]
        first = chans[0]
        # loop-wide widgets: where the config's channels differ, each keeps its own value
        # until the widget is changed (the label says so)
        self._loop_set = set()

        def label(text, *keys):
            differ = any(len({str(c.get(k)) for c in chans}) > 1 for k in keys)
            return text + (" (per channel, as configured, until changed)" if differ else "")

        self.beta_scale = self._slider(
            label("beta scale (controllers use s * beta, eq 35)", "beta_scale"),
            first.get("beta_scale", 1.0), 0.2, 3.0, 0.01, "beta-scale",
            on_change=lambda e: self._set_for_all("beta_scale"),
        )  # fmt: skip
        ts = first.get("sample_time")
        self.sampled = pn.widgets.Checkbox(label="sampled-data controllers", value=ts is not None)
        self.ts_ms = self._slider(label("sample time [ms]", "sample_time"), 1e3 * (ts or 0.001),
                                  0.1, 50.0, 0.1, "ts",
                                  on_change=lambda e: self._set_for_all("sampling"))  # fmt: skip
        self.method = pn.widgets.Select(
            label=label("discretisation", "discretization"),
            options=["tustin", "zoh", "euler", "direct"],
            value=first.get("discretization", "tustin"),
        )
        for wdg in (self.sampled, self.method):
            self._watch(wdg, lambda e: self._set_for_all("sampling"))
        self.margins_on = pn.widgets.Select(label="margins of", options=list(MARGINS_ON),
                                            value=MARGINS_ON[0])  # fmt: skip
        self._watch(self.margins_on, lambda e: self.request())
        self.numbers = pn.pane.HTML("computing ...", sizing_mode="stretch_width",
                                    css_classes=["numbers"])  # fmt: skip
        self.export_toml = pn.widgets.FileDownload(
            callback=lambda: io.StringIO(self.model.toml(self.current_config())),
            filename="dobadrc_tuning.toml", label="Export config (TOML)", color="primary",
            css_classes=["export-toml"])  # fmt: skip
        self.export_csv = pn.widgets.FileDownload(
            callback=lambda: io.StringIO(self.last.csv() if self.last else ""),
            filename="dobadrc_response.csv", label="Export response (CSV)",
            css_classes=["export-csv"])  # fmt: skip
        cards = [pn.Card(*w.values(), title=f"channel {html.escape(name)}",
                         sizing_mode="stretch_width") for name, w in self.channels]  # fmt: skip
        loop = pn.Card(self.beta_scale, self.sampled, self.ts_ms, self.method,
                       self.margins_on, title="loop",
                       sizing_mode="stretch_width")  # fmt: skip
        self.plots = Plots(self.config["channel"])
        side = pn.Column(pn.pane.Markdown(
            f"### dobadrc: {html.escape(str(self.config.get('name', 'tuning')))}"),
                         *cards, loop, self.export_toml, self.export_csv, width=360)  # fmt: skip
        main = pn.Column(
            self.numbers, pn.pane.Bokeh(self.plots.layout), sizing_mode="stretch_width"
        )
        self.layout = pn.Row(side, main, sizing_mode="stretch_width")

    # --- state ---------------------------------------------------------------------------
    def current_config(self) -> dict:
        """The configuration the widgets describe now."""
        cfg = copy.deepcopy(self.config)
        ts = self.ts_ms.value / 1e3 if self.sampled.value else None
        for ch, (_, w) in zip(cfg["channel"], self.channels, strict=True):
            scheme = w["scheme"].value
            ch["scheme"], ch["order"] = scheme, int(w["order"].value)
            for key in ("wn", "zeta", "eps", "eps_on", "wc", "wo", "limit"):
                ch.pop(key, None)
            if scheme == "leso_adrc":
                ch["wc"], ch["wo"] = float(w["wc"].value), float(w["wo"].value)
            else:
                ch.update(wn=float(w["wn"].value), zeta=float(w["zeta"].value),
                          eps=float(w["eps"].value), eps_on=w["eps_on"].value)  # fmt: skip
            if "beta_scale" in self._loop_set or "beta_scale" not in ch:
                ch["beta_scale"] = float(self.beta_scale.value)
            if "sampling" in self._loop_set:
                ch.pop("sample_time", None)
                ch.pop("discretization", None)
                if ts is not None:
                    ch["sample_time"], ch["discretization"] = ts, self.method.value
            lo, hi = w["limit_lo"].value, w["limit_hi"].value
            if lo is not None or hi is not None:
                ch["limit"] = [-math.inf if lo is None else float(lo),
                               math.inf if hi is None else float(hi)]  # fmt: skip
        return cfg

    def request(self):
        """Schedule an evaluation of the current configuration (debounced)."""
        with self._lock:
            self._gen += 1
            self._t_request = time.perf_counter()
        self._wake.set()

    def _watch(self, widget, fn) -> None:
        """Watch ``widget``'s value, remembered so that :meth:`close` can unwatch it."""
        self._watchers.append((widget, widget.param.watch(fn, "value")))

    def close(self):
        """End this session's worker and let go of its widgets, plots and last result (the
        browser tab is gone).

        Panel keeps every slider-with-value-box alive for ever: its ``jscallback`` is stored
        in ``panel.links.Callback.registry``, a weak-key dictionary whose value (the callback)
        holds its key (the widget), so the entry never goes; each page left 1.5 to 5.8 MB
        behind (measured: 40 pages, 206 -> 556 MB).  The page's own entries are removed here,
        with the watchers, which hold this page."""
        from panel.links import Callback

        self._alive = False
        self._wake.set()
        self._margin_wake.set()
        for widget, watcher in self._watchers:
            widget.param.unwatch(watcher)
        self._watchers.clear()
        if self.layout is not None:
            ours = {id(o) for o in self.layout.select()}
            for source in [k for k in list(Callback.registry.keys()) if id(k) in ours]:
                Callback.registry.pop(source, None)
        self.channels, self.plots, self.last, self.layout = (), None, None, None

    def _schedule(self, fn) -> None:
        """Run ``fn`` on the page's next tick, unless the session has ended (Bokeh's
        document loses its callback manager when its tab closes: scheduling then raises
        inside Bokeh, in this worker thread)."""
        if not self._alive:
            return
        try:
            self._doc.add_next_tick_callback(fn)
        except (AttributeError, RuntimeError, KeyError):
            if self._alive:
                raise

    def _stale(self, gen):
        return gen != self._gen

    def _worker(self):
        while self._alive:
            self._wake.wait()
            time.sleep(DEBOUNCE_S)
            with self._lock:
                self._wake.clear()
                gen = self._gen
            try:
                cfg = self.current_config()
                ev = self.model.evaluate(cfg)
            except Exception as exc:  # noqa: BLE001 (shown on the page, never a dead worker)
                ev = Evaluation({}, False, f"{type(exc).__name__}: {exc}")
            if self._stale(gen):
                continue  # a newer change arrived: this result is not shown
            t_shown = time.perf_counter()
            self._schedule(functools.partial(self._show, ev, gen, t_shown, True))
            if ev.ok:  # the margins in their own thread: the next change never waits for them
                with self._lock:
                    self._margin_job = (ev, gen)
                self._margin_wake.set()

    def _margin_worker(self):
        """The margins of the latest shown evaluation (a plant loop's take seconds on the
        crane), computed after the browser drew it and dropped when a newer change came."""
        while self._alive:
            self._margin_wake.wait()
            with self._lock:
                self._margin_wake.clear()
                job, self._margin_job = self._margin_job, None
            if job is None or not self._alive:
                continue
            ev, gen = job
            time.sleep(SETTLE_S)  # the browser draws first; a drag never waits for margins
            if self._stale(gen):
                continue
            try:
                self.model.margins(ev, self.margins_on.value)
            except Exception as exc:  # noqa: BLE001 (shown on the page, never a dead worker)
                for a in ev.analysis.values():
                    a.margins = {"error": f"{type(exc).__name__}: {exc}"}
            if not self._stale(gen):
                self._schedule(functools.partial(self._show, ev, gen, None, False))

    def _show(self, ev: Evaluation, gen: int, t_done, plots: bool):
        if self._stale(gen) or not self._alive:
            return
        self.last = ev
        t0 = time.perf_counter()
        if ev.ok and plots:
            self.plots.stale(False)
            self.plots.update(ev)
        elif ev.ok:  # the margins came: the loop's Bode plot
            self.plots.update_loop(ev)
        else:  # refused: the plots keep the last accepted values, greyed
            self.plots.stale(True)
        self.numbers.object = numbers_html(ev, gen)
        if TRACE and t_done is not None:
            now = time.perf_counter()
            print(
                f"dobadrc app: update {gen}: computed {1e3 * (t_done - self._t_request):.0f} "
                f"ms after the change, shown (sent) {1e3 * (now - self._t_request):.0f} ms "
                f"after ({1e3 * (now - t0):.0f} ms to update the plots)",
                flush=True,
            )


def _limits(ch) -> tuple:
    """The channel's ``limit`` as ``(lo, hi)`` for the two inputs (``None``: no limit on
    that side): a number ``L`` is ``(-L, L)``, a pair ``[lo, hi]`` as given."""
    lim = ch.get("limit")
    if lim is None:
        return None, None
    lo, hi = (-float(lim), float(lim)) if isinstance(lim, int | float) else map(float, lim)
    return (lo if math.isfinite(lo) else None), (hi if math.isfinite(hi) else None)
