"""``python -m gravturn.cli``: the ``gravturn`` command, as the console script runs it."""

import sys

from . import run

sys.exit(run())
