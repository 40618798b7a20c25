"""The first call of each step loop in a process, on a tiny problem, said on stderr when it takes
long: numba compiles the loop then (on the first use on a machine; later processes load it
from the disk cache in a fraction of a second, and nothing is said).

Sweeps (:func:`sweep_lanes`): the 8-lane batch loop has twice the throughput of the step loop
but takes 11-18 s to compile, which a first sweep of thousands of points would never win back
(7 us a point: 2 million points).  Until it is in this machine's cache, a sweep flies its
rows one at a time (:func:`~.batch.propagate_rows`, the same numbers bit for bit, 1.6-2.8 s
to compile) while a background process compiles the batch loop into the cache
(``python -m gravturn.series.warmup batch ORDER``, at low priority, one at a time per cache
under a file lock); the next sweep, in this process or another, takes it.
``GRAVTURN_BACKGROUND_COMPILE=0``: no background process, the first sweep compiles the batch
loop itself, as before.
"""

from __future__ import annotations

import os
import subprocess
import sys
import threading

import numpy as np

from .. import _jit
from .._announce import announce
from .._cachepath import kernel_cache_path, loop_marker
from ..layout import I_A, I_C, I_CAE, I_ELL, I_KA, I_M0, I_T, I_TANGENTS, N_PARAMS
from .batch import B_COLUMNS, batch_spec, propagate_batch, propagate_rows
from .event_location import linearize_events
from .job import METHOD_III, make_job
from .kernels import kernel_address, lane_kernel_address
from .stepping import propagate, propagate_state
from .tangents import lean_tangents, tangent_sweep

__all__ = ["step_loop", "state_loop", "tangent_loop", "lean_loop", "batch_loop", "rows_loop",
           "sweep_lanes", "background_allowed", "main"]

_LOCK = threading.Lock()
_DONE: set[str] = set()


def _tiny(order: int):
    prm = np.zeros(N_PARAMS)
    prm[I_T], prm[I_C], prm[I_M0], prm[I_KA], prm[I_A], prm[I_CAE], prm[I_ELL] = \
        1.0, 1.0, 10.0, 1.0, 1.0, 1.0, 1.0
    ev = linearize_events(np.array([[3.0, 0.0, -1.0, 0.0]]), METHOD_III, prm)  # speed sign
    return prm, make_job(0.0, 0.1, 1e-6, order, 3, np.ones(4)), ev


def _once(name: str, what: str, call) -> None:
    """``call()`` the first time ``name`` is asked for in this process, announced as ``what``
    if it takes long."""
    if name in _DONE or not _jit.JIT_ENABLED:
        return
    with _LOCK:
        if name in _DONE:
            return
        with announce(what), np.errstate(all="ignore"):
            call()
        _DONE.add(name)
        _mark(name)


def _mark(name: str) -> None:
    """Leave the file that says the loop ``name`` is in the disk cache (what the ``gravturn``
    command reads to choose between the compiled and the interpreted loops)."""
    if _jit.CACHE_DIR is None:
        return
    try:
        with open(loop_marker(_jit.CACHE_DIR, name), "a"):
            pass
    except OSError:
        pass  # no marker: the command keeps the interpreted loops


def _one_trajectory(loop, order: int) -> None:
    """``loop`` (``propagate`` or ``propagate_state``) on a tiny one-trajectory problem, with
    method III's kernel at ``order``."""
    prm, job, ev = _tiny(order)
    loop(kernel_address(METHOD_III, order), METHOD_III, np.array([0.0, 1.0, 0.5, 0.5]), prm,
         job, ev)


def step_loop(order: int) -> None:
    """Make sure the one-trajectory loop is compiled (or loaded) in this process (with method
    III's kernel at ``order``, which the caller is about to need)."""
    _once("step", "compiling the step loop (once per machine)",
          lambda: _one_trajectory(propagate, order))


def tangent_loop(order: int, kernel: int) -> None:
    """Make sure the tangents' sweep over a flight's segments
    (:func:`~.tangents.tangent_sweep`, the sensitivities' loop) is compiled (or loaded) in
    this process (with the column kernel at ``kernel`` of ``order``, which the caller is about
    to need; none of its columns)."""
    def call():
        prm, job, ev = _tiny(order)
        prm[I_TANGENTS] = N_PARAMS
        prm = np.concatenate((prm, [0.0]))
        B = np.zeros((1, 5, order + 1))
        B[0, :4, 0] = (0.0, 1.0, 0.5, 0.5)
        tangent_sweep(kernel, B, 1, B[0, :4, 0].copy(), prm, order)
    _once("tangent", "compiling the sensitivities' tangent loop (once per machine)", call)


def lean_loop(order: int, kernels: tuple) -> None:
    """Make sure the one-call flight with its tangents (:func:`~.tangents.lean_tangents`, the
    one-stage sensitivities) is compiled (or loaded) in this process (with the plain and the
    column kernels ``kernels`` of ``order``, which the caller is about to need)."""
    def call():
        prm, job, ev = _tiny(order)
        prm[I_TANGENTS] = N_PARAMS
        prm_t = np.concatenate((prm, [0.0]))
        lean_tangents(kernels, METHOD_III, np.array([0.0, 1.0, 0.5, 0.5]), prm, job, ev,
                      (prm_t, np.array([0.0, 1.0, 0.5, 0.5])), np.zeros((4, 0)))
    _once("lean tangent", "compiling the sensitivities' one-stage loop (once per machine)",
          call)


def state_loop(order: int) -> None:
    """Make sure the step loop of an augmented state (:func:`~.stepping.propagate_state`, the
    sensitivities' loop) is compiled (or loaded) in this process."""
    _once("state", "compiling the step loop of the sensitivities (once per machine)",
          lambda: _one_trajectory(propagate_state, order))


def _two_rows(loop, order: int) -> None:
    """``loop`` (``propagate_batch`` or ``propagate_rows``) on two rows of one group, so that
    the lane loop is compiled too (method III's kernels at ``order``)."""
    prm, job, ev = _tiny(order)
    X0 = np.array([[0.0, 1.0, 0.7, 45.0], [0.0, 1.0, 0.7, 40.0]])
    spec = batch_spec(kernel_address(METHOD_III, order),
                      lane_kernel_address(METHOD_III, order), METHOD_III, True)
    loop(spec, X0, prm[None, :].copy(), np.zeros(2, dtype=np.int64), job[None, :].copy(),
         ev[None].copy(), np.empty((2, B_COLUMNS)))


def batch_loop(order: int) -> None:
    """Make sure the sweep's batch loop is compiled (or loaded) in this process."""
    _once("batch", "compiling the batch loop of sweeps (once per machine)",
          lambda: _two_rows(propagate_batch, order))


def rows_loop(order: int) -> None:
    """Make sure the sweep's one-row-at-a-time loop (:func:`~.batch.propagate_rows`) is
    compiled (or loaded) in this process."""
    _once("rows", "compiling the step loop of sweeps (once per machine)",
          lambda: _two_rows(propagate_rows, order))


def _batch_cached() -> bool:
    """True if the batch loop is loaded in this process or in this machine's cache."""
    return "batch" in _DONE or (_jit.CACHE_DIR is not None and
                                os.path.exists(loop_marker(_jit.CACHE_DIR, "batch")))


def background_allowed() -> bool:
    """Whether a background process may compile the batch loop: not with
    ``GRAVTURN_BACKGROUND_COMPILE=0``, nor without a lasting cache (a private temporary one
    is this process's alone), nor where file locks are missing."""
    if os.environ.get("GRAVTURN_BACKGROUND_COMPILE", "").strip().lower() in ("0", "false", "no"):
        return False
    try:
        import fcntl  # noqa: F401
    except ImportError:  # pragma: no cover - not POSIX
        return False
    return _jit.CACHE_DIR is not None and _jit.CACHE_DIR == kernel_cache_path()


_SPAWNED: list = []


def _spawn(order: int) -> None:
    """Start the background compilation of the batch loop, once per process, and say so."""
    with _LOCK:
        if _SPAWNED:
            return
        try:
            proc = subprocess.Popen(
                [sys.executable, "-m", "gravturn.series.warmup", "batch", str(order)],
                stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL, start_new_session=True,
                env={**os.environ, "GRAVTURN_QUIET": "1"})
        except OSError:
            proc = None  # no process: sweeps keep the step loop, the next one tries again
        if proc is None:
            return
        _SPAWNED.append(proc)
    if os.environ.get("GRAVTURN_QUIET", "").strip() in ("", "0"):
        print("gravturn: compiling the batch loop of sweeps in the background (once per "
              "machine); until it is ready, sweeps fly one trajectory at a time",
              file=sys.stderr, flush=True)


def sweep_lanes(order: int) -> bool:
    """Whether a sweep flies its rows with the batch loop (True: loaded in this process) or
    with :func:`~.batch.propagate_rows` (False: loaded, and the batch loop compiling in a
    background process, module docstring).  True where the batch loop is loaded or cached,
    where no background process may compile it (:func:`background_allowed`: then it is
    compiled here, now) and interpreted (``GRAVTURN_NO_JIT``)."""
    if _SPAWNED:
        _SPAWNED[0].poll()  # (reaps the finished process)
    if not _jit.JIT_ENABLED or _batch_cached() or not background_allowed():
        batch_loop(order)
        return True
    rows_loop(order)
    _spawn(order)
    return False


def main(argv: list[str] | None = None) -> int:
    """``python -m gravturn.series.warmup batch ORDER``: compile the batch loop into this
    machine's cache, at low priority; nothing to do (exit 0 at once) when it is there or
    another process holds the cache's lock on it."""
    import fcntl
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 2 or args[0] != "batch" or not args[1].isdigit():
        print("usage: python -m gravturn.series.warmup batch ORDER", file=sys.stderr)
        return 2
    if _jit.CACHE_DIR is None or _batch_cached():
        return 0
    try:
        os.nice(10)
    except OSError:  # pragma: no cover
        pass
    with open(os.path.join(_jit.CACHE_DIR, "batch-loop.lock"), "a") as lock:
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            return 0  # another process compiles it
        if not os.path.exists(loop_marker(_jit.CACHE_DIR, "batch")):
            batch_loop(int(args[1]))
    return 0


if __name__ == "__main__":  # pragma: no cover - run as a process (tests/test_sweep_loops.py)
    sys.exit(main())
