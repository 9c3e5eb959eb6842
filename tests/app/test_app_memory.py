"""A closed page leaves nothing behind: requests for pages cannot grow the server.

Panel keeps every slider-with-value-box (``EditableFloatSlider``) alive for ever: its
``jscallback`` lands in ``panel.links.Callback.registry``, a weak-key dictionary whose value
holds its key.  Measured before the page removed its entries: 40 page requests grew the
server from 206 to 349, 404, 477, 556 MB (four rounds, sessions expired in between); after:
347, 359, 360, 360 MB (``dobadrc app`` served, 40 GETs of ``/`` a round, RSS read from
``/proc`` 16 s after each).  The tests count the widgets themselves: an RSS bound needs
minutes of requests to stand clear of the allocator's noise.
"""

import gc
import time

import pytest

pn = pytest.importorskip("panel")

pytestmark = pytest.mark.xdist_group("app")


def _sliders_alive():
    from panel.widgets.slider import EditableFloatSlider

    gc.collect()
    return sum(type(o) is EditableFloatSlider for o in gc.get_objects())


@pytest.fixture(scope="module")
def model():
    from dobadrc.app import AppModel
    from dobadrc.experiments.crane import CraneScenario, crane_config

    return AppModel(crane_config(CraneScenario()))


def _pages(model, n, close):
    from bokeh.document import Document
    from panel.io.state import set_curdoc

    from dobadrc.app import TuningPage

    for _ in range(n):
        with set_curdoc(Document()):
            page = TuningPage(model, False)
        close(page)
    time.sleep(0.5)  # the pages' workers end


def test_a_closed_page_keeps_no_widget_alive(model):
    before = _sliders_alive()
    _pages(model, 5, lambda p: p.close())
    assert _sliders_alive() == before


def test_control_panel_still_keeps_the_sliders_of_a_page_closed_without_the_fix(model):
    # if this fails, Panel lets go of them itself and the registry clean-up in
    # TuningPage.close can go
    def close_as_before(page):
        for widget, watcher in page._watchers:
            widget.param.unwatch(watcher)
        page._alive = False
        page._wake.set()

    before = _sliders_alive()
    _pages(model, 3, close_as_before)
    assert _sliders_alive() > before
