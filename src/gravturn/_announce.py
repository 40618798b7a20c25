"""Say on stderr what a long wait is for (compiling, loading), only when it is long.

``with announce("compiling kernels for method III, order 15 (once per machine)"):`` prints
``gravturn: compiling ... (once per machine)...`` if the block runs longer than half a second,
and ``gravturn: ... done in 9.8 s`` when it ends; a fast block (a kernel loaded from the disk
cache) prints nothing.  ``GRAVTURN_QUIET=1`` silences it.
"""

from __future__ import annotations

import os
import sys
import threading
import time
from contextlib import contextmanager
from typing import Iterator

__all__ = ["announce", "compiling_or_loading", "AFTER"]

#: Seconds a block may take before it is announced.
AFTER = 0.5


def compiling_or_loading(subject: str, cached: bool) -> str:
    """What a wait for the compiled code ``subject`` ("the step loop") says: ``"compiling
    the step loop (once per machine)"``, or where this machine's cache holds it (``cached``)
    ``"loading the step loop (compiled on this machine before)"`` -- importing numba and
    loading its machine code can take over half a second too."""
    if cached:
        return f"loading {subject} (compiled on this machine before)"
    return f"compiling {subject} (once per machine)"


@contextmanager
def announce(what: str, after: float = AFTER) -> Iterator[None]:
    """Announce ``what`` on stderr if the block takes longer than ``after`` seconds."""
    if os.environ.get("GRAVTURN_QUIET", "").strip() not in ("", "0"):
        yield
        return
    shown = threading.Event()
    lock = threading.Lock()
    t0 = time.perf_counter()

    def say() -> None:
        with lock:
            shown.set()
            print(f"gravturn: {what}...", file=sys.stderr, flush=True)

    timer = threading.Timer(after, say)
    timer.daemon = True
    timer.start()
    try:
        yield
    finally:
        timer.cancel()
        with lock:
            if shown.is_set():
                print(f"gravturn: {what}: done in {time.perf_counter() - t0:.1f} s",
                      file=sys.stderr, flush=True)
