"""The one place that decides how numerical kernels are compiled.

Kernels are plain Python functions over floats and numpy arrays, decorated with :func:`kernel`.
By default they are compiled by numba in nopython mode and cached on disk (``cache=True``), so a
machine pays the compilation once.  Set the environment variable ``GRAVTURN_NO_JIT=1`` before
importing gravturn to run every kernel as plain Python (for debugging and for the uncompiled test
path); :data:`JIT_ENABLED` tells which mode is active.
"""

from __future__ import annotations

import os

__all__ = ["kernel", "inline_kernel", "JIT_ENABLED"]

JIT_ENABLED: bool = os.environ.get("GRAVTURN_NO_JIT", "").strip().lower() in ("", "0", "false", "no")

if JIT_ENABLED:
    import numba

    def kernel(fn):
        """Compile ``fn`` with numba (nopython, disk cache, numpy error model)."""
        # error_model="numpy": a division by zero gives inf/nan instead of raising, so the step
        # loop can report a non-finite value with where it happened.
        return numba.njit(cache=True, nogil=True, error_model="numpy")(fn)

    def inline_kernel(fn):
        """Like :func:`kernel`, and inlined into its callers at numba IR level (small helpers
        called in the innermost loops: series arithmetic, Horner)."""
        return numba.njit(cache=True, nogil=True, error_model="numpy", inline="always")(fn)
else:
    def kernel(fn):
        """Identity: kernels run as plain Python (GRAVTURN_NO_JIT is set)."""
        return fn

    inline_kernel = kernel
