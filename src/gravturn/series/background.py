"""The background compilation of the sweeps' 8-lane batch loop
(:func:`gravturn.series.warmup.sweep_lanes` decides when).

:func:`start` runs ``python -c STUB batch ORDER CACHE`` (:data:`STUB`) through ``/bin/sh`` in a new
session: the shell starts the compiler in the background and exits at once (waited for
here), so the compiler is not this process's child -- nothing to reap, no "subprocess still
running" at exit -- and outlives the process that started it.  The compiler lowers its
priority before it imports anything, imports the gravturn this process runs (its package's
directory first on ``PYTHONPATH``), refuses a cache other than the one it is given, takes the
cache's lock on the batch loop (``batch-loop.lock``, ``fcntl.flock``: one compiler at a time
per cache; the lock goes with the process) and writes what it did to ``batch-loop.log`` in
the cache.  ``GRAVTURN_BACKGROUND_COMPILE=0`` (or ``false``, ``no``, ``off``): no background
process (the first sweep compiles the batch loop itself).  On a cluster or in a container,
where a process outside the job's is unwelcome or killed with it, set that, and compile the
loops once in the image (``python -c "from gravturn.series import warmup;
warmup.batch_loop(15)"``).
"""

from __future__ import annotations

import os
import subprocess
import sys
import threading
import time

from .. import _jit
from .._cachepath import kernel_cache_path, marked

__all__ = ["LOCK_NAME", "LOG_NAME", "lasting_cache", "allowed", "compiling", "start", "main"]

#: The lock a compiler holds in the cache directory while it compiles the batch loop.
LOCK_NAME = "batch-loop.lock"
#: What the background compilers did, appended, in the cache directory.
LOG_NAME = "batch-loop.log"
_OFF = ("0", "false", "no", "off")
#: The compiler's command: its priority lowered before numba's import (its first seconds).
STUB = ("import os, sys\ntry:\n    os.nice(10)\nexcept OSError:\n    pass\n"
        "from gravturn.series import background, warmup\n"
        "sys.exit(background.main(sys.argv[1:], warmup.batch_loop))")
_STARTED: list[bool] = []
_GUARD = threading.Lock()


def lasting_cache() -> bool:
    """True if this process's kernel cache is the machine's (not the private temporary one
    of an unwritable cache, which nothing after this process would read)."""
    return _jit.CACHE_DIR is not None and _jit.CACHE_DIR == kernel_cache_path()


def allowed() -> bool:
    """Whether a background process may compile the batch loop: not when
    ``GRAVTURN_BACKGROUND_COMPILE`` says no, without file locks or a Python executable, or
    without a lasting cache."""
    if os.environ.get("GRAVTURN_BACKGROUND_COMPILE", "").strip().lower() in _OFF:
        return False
    try:
        import fcntl  # noqa: F401
    except ImportError:  # pragma: no cover - not POSIX
        return False
    return bool(sys.executable) and os.path.exists("/bin/sh") and lasting_cache()


def compiling() -> bool:
    """True if another process holds the cache's lock on the batch loop (compiles it)."""
    import fcntl
    try:
        with open(os.path.join(_jit.CACHE_DIR, LOCK_NAME), "a") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
            fcntl.flock(lock, fcntl.LOCK_UN)
    except OSError:
        return True
    return False


def _say(text: str) -> None:
    if os.environ.get("GRAVTURN_QUIET", "").strip() in ("", "0"):
        print(f"gravturn: {text}", file=sys.stderr, flush=True)


def start(order: int) -> None:
    """Start the background compilation of the batch loop (module docstring) once per
    process, unless another process compiles it; say so once on stderr."""
    with _GUARD:
        if _STARTED:
            return
        _STARTED.append(True)
        wait = "until it is ready, sweeps fly one trajectory at a time"
        if compiling():
            _say(f"the batch loop of sweeps is being compiled in the background; {wait}")
            return
        root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
        path = os.environ.get("PYTHONPATH", "")
        env = {**os.environ, "GRAVTURN_QUIET": "1",
               "PYTHONPATH": root + (os.pathsep + path if path else "")}
        cmd = [sys.executable, "-c", STUB, "batch", str(order), _jit.CACHE_DIR]
        try:
            with open(os.path.join(_jit.CACHE_DIR, LOG_NAME), "ab") as log:
                subprocess.run(["/bin/sh", "-c", '"$@" &', "sh", *cmd],
                               stdin=subprocess.DEVNULL, stdout=log, stderr=log, env=env,
                               start_new_session=True, timeout=60, check=True)
        except (OSError, subprocess.SubprocessError):
            return  # no compiler: the sweeps keep flying one row at a time
    _say(f"compiling the batch loop of sweeps in the background (once per machine; log: "
         f"{os.path.join(_jit.CACHE_DIR, LOG_NAME)}); {wait}")


def _log(text: str) -> None:
    print(f"{time.strftime('%Y-%m-%d %H:%M:%S')} pid {os.getpid()}: {text}", file=sys.stderr,
          flush=True)


def main(args: list[str], compile_batch_loop) -> int:
    """The compiler (:data:`STUB` runs it): ``args = [batch, ORDER, CACHE]`` compiles the
    batch loop (``compile_batch_loop(ORDER)``: :func:`gravturn.series.warmup.batch_loop`)
    into the kernel cache ``CACHE``; exit 0, also when there is nothing to do (it is there,
    or another process holds the lock); 2 for other arguments; 3 when ``CACHE`` is not this
    process's lasting cache (another gravturn, another environment)."""
    import fcntl
    if len(args) != 3 or args[0] != "batch" or not args[1].isdigit():
        print("usage: python -c \"$STUB\" batch ORDER CACHE (gravturn.series.background)",
              file=sys.stderr)
        return 2
    cache = args[2]
    if not lasting_cache() or _jit.CACHE_DIR != cache:
        _log(f"not compiling: this process's kernel cache is {_jit.CACHE_DIR}, not {cache}")
        return 3
    with open(os.path.join(cache, LOCK_NAME), "a") as lock:
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            _log("not compiling: another process compiles the batch loop")
            return 0
        if marked(cache, "batch"):
            _log("not compiling: the batch loop is in the cache")
            return 0
        t = time.perf_counter()
        compile_batch_loop(int(args[1]))
        _log(f"compiled the batch loop of sweeps in {time.perf_counter() - t:.1f} s")
    return 0
