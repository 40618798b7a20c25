"""The one place that decides how numerical kernels are compiled.

Kernels are plain Python functions over floats and numpy arrays, decorated with :func:`kernel`.
By default they are compiled by numba in nopython mode and cached on disk (``cache=True``), so a
machine pays the compilation once.  Set the environment variable ``GRAVTURN_NO_JIT=1`` before
importing gravturn to run every kernel as plain Python (for debugging and for the uncompiled test
path); :data:`JIT_ENABLED` tells which mode is active.  The ``gravturn`` command sets it for
the commands that fly a handful of trajectories (:mod:`gravturn.cli`): there the interpreted
step loops, calling the same compiled coefficient kernels, give the same numbers without
numba's import and compilation.

The cache directory is keyed by a hash of every kernel source file of the package
(``<cache>/gravturn/numba-<hash>``; ``NUMBA_CACHE_DIR`` or ``GRAVTURN_CACHE_DIR`` override the
base; :mod:`gravturn._cachepath`).  :data:`CACHE_DIR` tells where it is: when that directory is not writable, a private
per-process directory (``tempfile.mkdtemp``, mode 0700), with a warning; ``None`` without a
disk cache.
"""

from __future__ import annotations

import atexit
import os
import shutil
import tempfile
import warnings

__all__ = ["kernel", "inline_kernel", "counted_free_kernel", "kmath", "JIT_ENABLED", "CACHE_DIR",
           "SVML"]

from ._cachepath import kernel_cache_path

JIT_ENABLED: bool = os.environ.get("GRAVTURN_NO_JIT", "").strip().lower() in ("", "0", "false", "no")


def _writable(path: str) -> bool:
    try:
        os.makedirs(path, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=path):
            pass
    except OSError:
        return False
    return True


def _cache_dir() -> str | None:
    """The numba cache directory: the user's cache, else a private per-process directory.

    When the user's cache (or the directory ``GRAVTURN_CACHE_DIR``/``NUMBA_CACHE_DIR`` names) is
    not writable, the kernels are cached in a fresh directory made by :func:`tempfile.mkdtemp`
    (mode 0700, removed at exit) -- never in a fixed, predictable directory of the world-writable
    temporary directory, where another user could plant machine code to be loaded.  A one-line
    warning says so (the kernels then compile in every process).  ``None`` when no directory
    can be made at all: the kernels run without a disk cache.
    """
    path = kernel_cache_path()
    if _writable(path):
        return path
    try:
        private = tempfile.mkdtemp(prefix="gravturn-numba-")  # mode 0700, unpredictable name
    except OSError:
        private = None
    if private is not None:
        atexit.register(shutil.rmtree, private, ignore_errors=True)
        where = f"a private temporary directory {private} for this process"
    else:
        where = "no disk cache"
    warnings.warn(f"gravturn: the numba cache {path} is not writable; using {where} (set "
                  f"GRAVTURN_CACHE_DIR to a writable directory to keep compiled kernels)",
                  RuntimeWarning, stacklevel=2)
    return private


#: The kernel cache directory: numba's step loops, and (``<CACHE_DIR>/engine``) the machine
#: code of the generated coefficient kernels, which the interpreted step loops call too.
CACHE_DIR: str | None = _cache_dir()
#: True when numba vectorises math functions with Intel's SVML (it does when the ``icc_rt``
#: package is installed, unless ``NUMBA_DISABLE_INTEL_SVML=1``).  SVML's exp and log are not the
#: C library's to the bit, and a loop over the lanes of the sweep's batch kernel could use them
#: where the one-trajectory loop does not; sweeps then run every trajectory through the
#: one-trajectory loop (slower, still bit-equal to simulate).
SVML = False

if JIT_ENABLED:
    import numba
    import numba.core.config

    if CACHE_DIR is not None:
        numba.core.config.CACHE_DIR = CACHE_DIR
    _CACHE = CACHE_DIR is not None
    SVML = bool(getattr(numba.core.config, "USING_SVML", False))

    def kernel(fn):
        """Compile ``fn`` with numba (nopython, disk cache, numpy error model)."""
        # error_model="numpy": a division by zero gives inf/nan instead of raising, so the step
        # loop can report a non-finite value with where it happened.  _nrt=True said outright:
        # numba compiles a kernel that does not say with the flag of its first caller, and a
        # first caller without reference counting (counted_free_kernel) would leave it
        # without, for every later caller.
        return numba.njit(cache=_CACHE, nogil=True, error_model="numpy", _nrt=True)(fn)

    def inline_kernel(fn):
        """Like :func:`kernel`, and inlined into its callers at numba IR level (small helpers
        called in the innermost loops: series arithmetic, Horner)."""
        return numba.njit(cache=_CACHE, nogil=True, error_model="numpy", inline="always",
                          _nrt=True)(fn)

    def counted_free_kernel(fn):
        """Like :func:`kernel`, compiled without numba's reference counting (``_nrt=False``),
        for the step of the step loops (:func:`gravturn.series.stepping.advance`): every view
        of an array and every array argument of a reference-counted function costs an atomic
        increment and decrement (perf on the paper's flight: about a third of the plain step
        loop's samples; the loop 8.5 us before, 7.3 us after).  Such a function allocates
        nothing and returns no array (the caller owns every array it is given: an array
        returned to a counted caller would be released once too often)."""
        return numba.njit(cache=_CACHE, nogil=True, error_model="numpy", _nrt=False)(fn)
else:
    def kernel(fn):
        """Identity: kernels run as plain Python (GRAVTURN_NO_JIT is set)."""
        return fn

    inline_kernel = kernel
    counted_free_kernel = kernel


def _ieee_math():
    """The math functions of the kernels as numba's numpy error model computes them: the C
    library's value wherever Python's math module returns one, and -inf, inf or nan where it
    would raise (a logarithm of 0 or of a negative number, an overflowing exponential, ...),
    so that the interpreted kernels reach the same non-finite values, and statuses, as the
    compiled ones."""
    import math as _m
    import types
    inf, nan = _m.inf, _m.nan
    ns = types.SimpleNamespace(**{k: getattr(_m, k) for k in dir(_m) if not k.startswith("_")})

    def log(x):
        return _m.log(x) if x > 0.0 else (-inf if x == 0.0 else nan)

    def log1p(x):
        return _m.log1p(x) if x > -1.0 else (-inf if x == -1.0 else nan)

    def sqrt(x):
        return _m.sqrt(x) if x >= 0.0 else nan

    def exp(x):
        try:
            return _m.exp(x)
        except OverflowError:
            return inf

    def acos(x):
        return _m.acos(x) if -1.0 <= x <= 1.0 else nan

    def cos(x):
        return _m.cos(x) if _m.isfinite(x) else nan

    def sin(x):
        return _m.sin(x) if _m.isfinite(x) else nan

    ns.log, ns.log1p, ns.sqrt, ns.exp, ns.acos, ns.cos, ns.sin = log, log1p, sqrt, exp, acos, cos, sin
    return ns


if JIT_ENABLED:
    import math as kmath
else:
    #: What the kernels call ``math`` (``from .._jit import kmath as math``): Python's math
    #: module for numba to compile, or, interpreted, its functions with numba's error model.
    kmath = _ieee_math()
