"""The first call of each step loop in a process, on a tiny problem, said on stderr when it takes
long: numba compiles the loop then (on the first use on a machine; later processes load it
from the disk cache in a fraction of a second, and nothing is said)."""

from __future__ import annotations

import threading

import numpy as np

from .. import _jit
from .._announce import announce
from .._cachepath import loop_marker
from ..layout import I_A, I_C, I_CAE, I_ELL, I_KA, I_M0, I_T, I_TANGENTS, N_PARAMS
from .batch import B_COLUMNS, batch_spec, propagate_batch
from .event_location import linearize_events
from .job import METHOD_III, make_job
from .kernels import kernel_address, lane_kernel_address
from .stepping import propagate, propagate_state
from .tangents import lean_tangents, tangent_sweep

__all__ = ["step_loop", "state_loop", "tangent_loop", "lean_loop", "batch_loop"]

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


def batch_loop(order: int) -> None:
    """Make sure the sweep's batch loop is compiled (or loaded) in this process: two rows of
    one group, so that the lane loop is compiled too (method III's kernels at ``order``)."""
    def call():
        prm, job, ev = _tiny(order)
        X0 = np.array([[0.0, 1.0, 0.7, 45.0], [0.0, 1.0, 0.7, 40.0]])
        spec = batch_spec(kernel_address(METHOD_III, order),
                          lane_kernel_address(METHOD_III, order), METHOD_III, True)
        propagate_batch(spec, X0, prm[None, :].copy(), np.zeros(2, dtype=np.int64),
                        job[None, :].copy(), ev[None].copy(), np.empty((2, B_COLUMNS)))
    _once("batch", "compiling the batch loop of sweeps (once per machine)", call)
