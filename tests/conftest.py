import os
import sys

# The suite compiles the sweeps' batch loop in its own processes, as without the background
# compilation (gravturn.series.warmup): no detached compiler competes with the tests for the
# cores or writes into a test's temporary cache after it is gone.  tests/test_sweep_loops.py
# turns it on where it tests it (set whatever the shell says).
os.environ["GRAVTURN_BACKGROUND_COMPILE"] = "0"

# The property tests draw the same examples on every run, so that a run's verdict (CI's) is
# reproducible; `python3 -m pytest --hypothesis-profile explore` draws new ones each run.
from hypothesis import settings  # noqa: E402

settings.register_profile("repeatable", derandomize=True)
settings.register_profile("explore", derandomize=False)
settings.load_profile("repeatable")

# The tests import the package from src/ when it is not installed (an installed copy wins).
_SRC = os.path.join(os.path.dirname(__file__), os.pardir, "src")
try:
    import gravturn  # noqa: F401
except ImportError:  # pragma: no cover
    sys.path.insert(0, os.path.abspath(_SRC))
sys.path.insert(0, os.path.dirname(__file__))
