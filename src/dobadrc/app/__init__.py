"""The interactive tuning page (``dobadrc app``): move a slider, see the sensitivities, the
margins and the loop respond.

:mod:`~dobadrc.app.model` computes (a configuration in, an evaluation out; no page),
:mod:`~dobadrc.app.page` draws it with Panel and Bokeh, :mod:`~dobadrc.app.server` serves it
on 127.0.0.1.  Needs the ``app`` extra (``pip install 'dobadrc[app]'``); only the model is
imported here, so that the model is usable without Panel.
"""

from .model import AppModel, ChannelAnalysis, Evaluation

__all__ = ["AppModel", "ChannelAnalysis", "Evaluation"]
