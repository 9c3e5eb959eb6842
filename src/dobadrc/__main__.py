"""``python -m dobadrc``: same as the ``dobadrc`` console script."""

import sys

from .cli import main

sys.exit(main())
