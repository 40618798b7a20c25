"""The first call of each step loop in a process, on a tiny problem, said on stderr when it takes
long: numba compiles the loop then (on the first use on a machine; later processes load it
from the disk cache, said as loading where that, with numba's import, takes over half a
second).

Sweeps (:func:`sweep_lanes`): the 8-lane batch loop has twice the throughput of the step loop
but takes 11-18 s to compile, which a first sweep of thousands of points would never win back
(7 us a point: 2 million points).  Until it is in this machine's cache, a sweep flies its
rows one at a time (:func:`~.batch.propagate_rows`, the same numbers bit for bit, 2-4 s to
compile) while a background process compiles the batch loop into the cache
(:mod:`.background`); the next sweep, in this process or another, takes it.
"""

from __future__ import annotations

import threading

import numpy as np

from .. import _jit
from .._announce import announce, compiling_or_loading
from .._cachepath import mark, marked
from . import background
from ..layout import I_A, I_C, I_CAE, I_ELL, I_KA, I_M0, I_T, I_TANGENTS, N_PARAMS
from .batch import B_COLUMNS, batch_spec, propagate_batch, propagate_rows
from .event_location import linearize_events
from .job import METHOD_III, make_job
from .kernels import kernel_address, lane_kernel_address
from .stepping import propagate, propagate_state
from .tangents import lean_tangents, tangent_sweep

__all__ = ["step_loop", "state_loop", "tangent_loop", "lean_loop", "batch_loop", "rows_loop",
           "sweep_lanes"]

_LOCK = threading.Lock()
_DONE: set[str] = set()


def _tiny(order: int):
    prm = np.zeros(N_PARAMS)
    prm[I_T], prm[I_C], prm[I_M0], prm[I_KA], prm[I_A], prm[I_CAE], prm[I_ELL] = \
        1.0, 1.0, 10.0, 1.0, 1.0, 1.0, 1.0
    ev = linearize_events(np.array([[3.0, 0.0, -1.0, 0.0]]), METHOD_III, prm)  # speed sign
    return prm, make_job(0.0, 0.1, 1e-6, order, 3, np.ones(4)), ev


def _once(name: str, subject: str, call) -> None:
    """``call()`` the first time ``name`` is asked for in this process, announced as compiling
    or loading ``subject`` if it takes long."""
    if name in _DONE or not _jit.JIT_ENABLED:
        return
    with _LOCK:
        if name in _DONE:
            return
        with announce(compiling_or_loading(subject, marked(_jit.CACHE_DIR, name))), \
                np.errstate(all="ignore"):
            call()
        _DONE.add(name)
        mark(_jit.CACHE_DIR, name)


def _one_trajectory(loop, order: int) -> None:
    """``loop`` (``propagate`` or ``propagate_state``) on a tiny one-trajectory problem, with
    method III's kernel at ``order``."""
    prm, job, ev = _tiny(order)
    loop(kernel_address(METHOD_III, order), METHOD_III, np.array([0.0, 1.0, 0.5, 0.5]), prm,
         job, ev)


def step_loop(order: int) -> None:
    """Make sure the one-trajectory loop is compiled (or loaded) in this process (with method
    III's kernel at ``order``, which the caller is about to need)."""
    _once("step", "the step loop",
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
    _once("tangent", "the sensitivities' tangent loop", call)


def lean_loop(order: int, kernels: tuple) -> None:
    """Make sure the one-call flight with its tangents (:func:`~.tangents.lean_tangents`, the
    one-stage sensitivities) is compiled (or loaded) in this process (with the plain and the
    column kernels ``kernels`` of ``order``, which the caller is about to need)."""
    def call():
        prm, job, ev = _tiny(order)
        prm[I_TANGENTS] = N_PARAMS
        prm_t = np.concatenate((prm, [0.0]))
        lean_tangents(kernels, METHOD_III, job, ev, (prm_t, np.array([0.0, 1.0, 0.5, 0.5])),
                      np.zeros((4, 0)))
    _once("lean tangent", "the sensitivities' one-stage loop",
          call)


def state_loop(order: int) -> None:
    """Make sure the step loop of an augmented state (:func:`~.stepping.propagate_state`, the
    sensitivities' loop) is compiled (or loaded) in this process."""
    _once("state", "the step loop of the sensitivities",
          lambda: _one_trajectory(propagate_state, order))


def _two_rows(loop, order: int, lanes: bool) -> None:
    """``loop`` (``propagate_batch`` or ``propagate_rows``) on two rows of one group, so that
    the lane loop is compiled too (method III's kernels at ``order``; the 8-lane one only
    for ``lanes``: the rows loop does not call it)."""
    prm, job, ev = _tiny(order)
    X0 = np.array([[0.0, 1.0, 0.7, 45.0], [0.0, 1.0, 0.7, 40.0]])
    spec = batch_spec(kernel_address(METHOD_III, order),
                      lane_kernel_address(METHOD_III, order) if lanes else 0, METHOD_III, True)
    loop(spec, X0, prm[None, :].copy(), np.zeros(2, dtype=np.int64), job[None, :].copy(),
         ev[None].copy(), np.empty((2, B_COLUMNS)))


def batch_loop(order: int) -> None:
    """Make sure the sweep's batch loop is compiled (or loaded) in this process."""
    _once("batch", "the batch loop of sweeps",
          lambda: _two_rows(propagate_batch, order, True))


def rows_loop(order: int) -> None:
    """Make sure the sweep's one-row-at-a-time loop (:func:`~.batch.propagate_rows`) is
    compiled (or loaded) in this process."""
    _once("rows", "the one-row loop of sweeps",
          lambda: _two_rows(propagate_rows, order, False))


def _batch_cached() -> bool:
    """True if the batch loop is loaded in this process or in this machine's cache."""
    return "batch" in _DONE or marked(_jit.CACHE_DIR, "batch")


def sweep_lanes(order: int) -> bool:
    """Whether a sweep flies its rows with the batch loop (True: it is loaded in this
    process) or one at a time with :func:`~.batch.propagate_rows` (False: that is loaded).

    The batch loop where it is loaded or in this machine's cache, and where it runs
    interpreted (``GRAVTURN_NO_JIT``).  Else the rows one at a time: where the lanes would fly
    every row alone anyway (numba with SVML, :data:`gravturn._jit.SVML`) or no lasting cache
    would keep a compiled batch loop (every process would compile it again); and otherwise
    while a background process compiles the batch loop (:mod:`.background`), or, where none
    may (:func:`.background.allowed`: ``GRAVTURN_BACKGROUND_COMPILE=0``), the batch loop
    compiled here, now.
    """
    if not _jit.JIT_ENABLED or (_batch_cached() and not _jit.SVML):
        batch_loop(order)
        return True
    kept = background.lasting_cache() and not _jit.SVML  # (a compiled batch loop would last)
    if kept and not background.allowed():
        batch_loop(order)
        return True
    if kept:
        background.start(order)  # (first: it compiles on another core meanwhile)
    rows_loop(order)
    return False
