import os
import sys

# The generated order-specialised kernels (gravturn.series.codegen) cost ~10 s of compilation
# per (method, order) on a fresh machine; the suite runs the loop kernels, and
# tests/test_codegen.py checks that the generated ones agree with them.
os.environ.setdefault("GRAVTURN_NO_CODEGEN", "1")

# The tests import the package from src/ when it is not installed (an installed copy wins).
_SRC = os.path.join(os.path.dirname(__file__), os.pardir, "src")
try:
    import gravturn  # noqa: F401
except ImportError:  # pragma: no cover
    sys.path.insert(0, os.path.abspath(_SRC))
sys.path.insert(0, os.path.dirname(__file__))
