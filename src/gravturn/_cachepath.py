"""Where the compiled step loops are kept on disk, and whether they are there: known without
importing numba, so that the ``gravturn`` command can choose how to run its step loops
before they are imported (:mod:`gravturn._jit`).

numba invalidates a cached kernel when *its own* source file changes, but not when a kernel it
calls (in another module) changes, which would silently run stale machine code; the directory
is therefore keyed by a hash of every kernel source file of the package.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

__all__ = ["KERNEL_SOURCES", "source_hash", "kernel_cache_path", "loop_marker", "loops_cached",
           "marked", "mark"]

_HERE = Path(__file__).resolve().parent
#: The kernel source files (globs under the package), whose hash keys the cache directory.
KERNEL_SOURCES = ("_jit.py", "layout.py", "dynamics.py", "series/*.py")


def source_hash() -> str:
    """The first 16 hex digits of the sha256 of every kernel source file."""
    h = hashlib.sha256()
    for pattern in KERNEL_SOURCES:
        for p in sorted(_HERE.glob(pattern)):
            h.update(p.name.encode())
            h.update(p.read_bytes())
    return h.hexdigest()[:16]


def kernel_cache_path(base: str | None = None) -> str:
    """``<base>/numba-<hash>``; the base by default ``GRAVTURN_CACHE_DIR``, else
    ``NUMBA_CACHE_DIR``, else the user's cache directory (``$XDG_CACHE_HOME/gravturn`` or
    ``~/.cache/gravturn``)."""
    base = base or os.environ.get("GRAVTURN_CACHE_DIR") or os.environ.get("NUMBA_CACHE_DIR")
    if not base:
        xdg = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
        base = os.path.join(xdg, "gravturn")
    return os.path.join(base, f"numba-{source_hash()}")


def loop_marker(cache_dir: str, name: str) -> str:
    """The file that says the step loop ``name`` ("step", "batch") was compiled into the
    cache directory ``cache_dir``."""
    return os.path.join(cache_dir, f"{name}-loop.compiled")


def marked(cache_dir: str | None, name: str) -> bool:
    """True if the marker of the compiled code ``name`` is in ``cache_dir`` (None: no cache)."""
    return cache_dir is not None and os.path.exists(loop_marker(cache_dir, name))


def mark(cache_dir: str | None, name: str) -> None:
    """Leave the marker that says the code ``name`` is compiled into ``cache_dir``: what the
    ``gravturn`` command reads to choose between the compiled and the interpreted loops, and
    the words of the next process's wait (none where it cannot be written)."""
    if cache_dir is None:
        return
    try:
        with open(loop_marker(cache_dir, name), "a"):
            pass
    except OSError:
        pass  # (no marker: the command keeps the interpreted loops, a wait says compiling)


def loops_cached(name: str = "step") -> bool:
    """True if the step loop ``name`` has been compiled into this machine's cache (a later
    process loads it in a fraction of a second)."""
    return os.path.exists(loop_marker(kernel_cache_path(), name))
