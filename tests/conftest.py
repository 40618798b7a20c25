import os
import sys


# The tests import the package from src/ when it is not installed (an installed copy wins).
_SRC = os.path.join(os.path.dirname(__file__), os.pardir, "src")
try:
    import gravturn  # noqa: F401
except ImportError:  # pragma: no cover
    sys.path.insert(0, os.path.abspath(_SRC))
sys.path.insert(0, os.path.dirname(__file__))
