"""The interactive tuning page (``dobadrc app``): move a slider, see the sensitivities, the
margins and the loop respond.

:mod:`~dobadrc.app._model` computes (a configuration in, an evaluation out; no page),
:mod:`~dobadrc.app._page` draws it with Panel and Bokeh, :mod:`~dobadrc.app._server` serves it
on 127.0.0.1.  Needs the ``app`` extra (``pip install 'dobadrc[app]'``); only the model is
imported here, so that the model is usable without Panel.
"""

from ._model import AppModel, ChannelAnalysis, Evaluation
from ._page import TuningPage
from ._server import ADDRESS, make_server, serve

__all__ = [
    "ADDRESS",
    "AppModel",
    "ChannelAnalysis",
    "Evaluation",
    "make_server",
    "serve",
    "TuningPage",
]
