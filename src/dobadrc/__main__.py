"""``python -m dobadrc``: same as the ``dobadrc`` console script."""

from ._entry import run

run()
