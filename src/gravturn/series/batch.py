"""The sweep kernels: :func:`propagate_batch` flies many trajectories to their end states, each
with its own vehicle or sharing one, ``LANES`` consecutive rows at a time through
:func:`gravturn.series.lanes.propagate_lanes`, a row alone through
:func:`gravturn.series.stepping.propagate`, bit for bit as one-at-a-time runs;
:func:`propagate_rows` flies every row alone (the same outputs, a loop that compiles in a
fraction of the time)."""

from __future__ import annotations


import numpy as np

from .._jit import JIT_ENABLED, inline_kernel, kernel
from .._jit import kmath as math
from ..layout import (B_COLUMNS, B_ERR, B_EVENT, B_S, B_STATUS, B_STEPS, B_T, B_U, B_W, B_X, B_Z,
                      DONE, EVENT, K_KERNEL, K_LANE_KERNEL, K_METHOD, K_POLAR, K_SIZE, K_WIDTH)
from .lanes import LANES, R_ERR, R_EVENT, R_Q0, R_S, R_STATUS, R_STEPS, REDO, propagate_lanes
from .stepping import burnout_physical, propagate, summed_error
from .variables import time_of, to_physical, to_series

__all__ = ["B_STATUS", "B_STEPS", "B_S", "B_X", "B_Z", "B_U", "B_W", "B_ERR", "B_T", "B_EVENT",
           "B_COLUMNS", "K_KERNEL", "K_LANE_KERNEL", "K_METHOD", "K_WIDTH", "K_POLAR", "K_SIZE",
           "cos_sin_deg", "batch_row", "batch_spec", "start_row", "copy_row", "copy_group",
           "fly_row", "propagate_batch", "propagate_rows"]



@kernel
def cos_sin_deg(angle_deg):
    """:func:`gravturn.model.cos_sin_deg` as a kernel (the same operations: exact at multiples
    of 90 degrees, ``math.cos(math.radians(a))`` otherwise)."""
    q, r = divmod(angle_deg, 90.0)
    if r == 0.0:
        k = int(q) % 4
        if k == 0:
            return 1.0, 0.0
        if k == 1:
            return 0.0, 1.0
        if k == 2:
            return -1.0, 0.0
        return 0.0, -1.0
    a = math.radians(angle_deg)
    return math.cos(a), math.sin(a)


@kernel
def batch_row(method, prm, end, ys, ye, row):
    """The ``row`` of the output of :func:`propagate_batch` (see its columns ``B_*``) from the
    end of one trajectory: ``end = (status, steps, s reached, summed error, event)`` and the
    state reached in the method's variables, ``ys`` (``ye``: a scratch vector of 4)."""
    st, n, s_end, err, event = end
    if st == DONE:
        x, z, u, w = burnout_physical(method, ys[0], ys[1], ys[2], ys[3], prm)
        t_end = math.nan  # the caller's burn-out time
    else:
        to_physical(method, ys, prm, ye)
        x, z, u, w = ye[0], ye[1], ye[2], ye[3]
        t_end = time_of(method, s_end, prm)
    row[B_STATUS] = st
    row[B_STEPS] = n
    row[B_S] = s_end
    row[B_X] = x
    row[B_Z] = z
    row[B_U] = u
    row[B_W] = w
    row[B_ERR] = err
    row[B_T] = t_end
    row[B_EVENT] = event if st == EVENT else -1


def batch_spec(kernel: int, lane_kernel: int, method: int, polar: bool,
               width: int = LANES) -> np.ndarray:
    """The ``spec`` of :func:`propagate_batch` and :func:`propagate_lanes`: the addresses of the
    coefficient kernel and the lane kernel (0: lane by lane by the scalar one), the method
    code, whether the start states are polar, and the lane width (1: every row alone)."""
    # (interpreted, GRAVTURN_NO_JIT, the kernels are Python callables: an object array)
    spec = np.zeros(K_SIZE, dtype=np.int64 if JIT_ENABLED else object)
    spec[K_KERNEL], spec[K_LANE_KERNEL], spec[K_METHOD] = kernel, lane_kernel, method
    spec[K_WIDTH], spec[K_POLAR] = width, 1 if polar else 0
    return spec


@kernel
def start_row(polar, x0, prm, method, phys, ys):
    """The start ``ys`` (the method's variables) of a batch row whose physical start is
    ``x0 = (x, z, u, w)`` or, ``polar``, ``(x, z, speed, gamma_deg)``, turned into ``u = speed
    cos(gamma)``, ``w = speed sin(gamma)`` exactly as :meth:`gravturn.Launch.from_speed`
    does (``phys``: a scratch vector of 4)."""
    phys[0] = x0[0]
    phys[1] = x0[1]
    if polar:
        c, sn = cos_sin_deg(x0[3])
        phys[2] = x0[2] * c
        phys[3] = x0[2] * sn
    else:
        phys[2] = x0[2]
        phys[3] = x0[3]
    to_series(method, phys, prm, ys)


@inline_kernel
def copy_row(A, g, B, j):
    """``B[j] = A[g]`` for rows of 2-D arrays (a loop: numba's slice assignment costs more)."""
    for c in range(A.shape[1]):
        B[j, c] = A[g, c]


@inline_kernel
def copy_group(PRM, JOB, EV, g, PL, JL, EL, j):
    """Row ``j`` of ``PL``, ``JL``, ``EL``: copies of group ``g``'s parameters, job and event
    table (the step loop switches the layers of the standard atmosphere in them)."""
    copy_row(PRM, g, PL, j)
    copy_row(JOB, g, JL, j)
    for e in range(EV.shape[1]):
        for c in range(EV.shape[2]):
            EL[j, e, c] = EV[g, e, c]


@inline_kernel
def fly_row(kernel, method, y0, prm, job, ev, scr, row):
    """One row alone: :func:`~gravturn.series.stepping.propagate` from ``y0`` (the method's
    variables) and the output ``row`` of its end (:func:`batch_row`; ``scr``: a scratch
    array of shape (2, 4))."""
    ys, ye = scr[0], scr[1]
    st, n, BLOCK, s_end, q0, q1, q2, q3, EVR = propagate(kernel, method, y0, prm, job, ev)
    ys[0] = q0
    ys[1] = q1
    ys[2] = q2
    ys[3] = q3
    event = int(EVR[EVR.shape[0] - 1, 0]) if EVR.shape[0] > 0 else -1
    batch_row(method, prm, (st, n, s_end, summed_error(BLOCK, n), event), ys, ye, row)


@kernel
def propagate_batch(spec, X0, PRM, GROUP, JOB, EV, OUT):
    """:func:`~gravturn.series.stepping.propagate` for many initial states, to the end state
    only (the sweep kernel).

    Row ``i`` starts from the physical state ``X0[i]`` (:func:`start_row`; ``spec`` of
    :func:`batch_spec` says whether it is polar) with the parameters ``PRM[g]``, job
    ``JOB[g]`` and linearised events ``EV[g]`` of its group ``g = GROUP[i]`` (trajectories
    that share a vehicle may share a group; every row may have a group of its own: a Monte
    Carlo over vehicle keys).  ``OUT[i]`` receives (status, number of steps, independent
    variable reached, x, z, u, w, summed error estimate, time reached, index of the terminal
    event or -1): at burn-out the state converted as
    :func:`~gravturn.series.stepping.burnout_physical` does, after a terminal event as
    :func:`~gravturn.series.variables.to_physical` does -- the operations of the
    single-trajectory path of :func:`gravturn.simulate`, so that a sweep reproduces
    one-at-a-time runs exactly.  Consecutive rows run ``spec[K_WIDTH]`` (at most ``LANES``)
    at a time in lock step (:func:`propagate_lanes`, the same steps as ``propagate``), each
    lane with its row's parameters, job and events; a row alone goes through ``propagate``
    itself.  No Python object is touched: the loop runs without the GIL.
    """
    kernel, method = spec[K_KERNEL], spec[K_METHOD]
    polar = spec[K_POLAR] != 0
    width = min(spec[K_WIDTH], LANES)
    SC = np.empty((2, 4))
    ys, ye = SC[0], SC[1]
    phys = np.empty(4)
    YS = np.empty((LANES, 4))
    PL = np.empty((LANES, PRM.shape[1]))
    JL = np.empty((LANES, JOB.shape[1]))
    EL = np.empty((LANES, EV.shape[1], EV.shape[2]))
    R = np.empty((LANES, 9))
    n_rows = X0.shape[0]
    i = 0
    while i < n_rows:
        m = min(width, n_rows - i)
        for j in range(LANES if m > 1 else 1):  # lanes m.. (padding): copies of the first
            copy_group(PRM, JOB, EV, GROUP[i + j] if j < m else GROUP[i], PL, JL, EL, j)
            start_row(polar, X0[i + j] if j < m else X0[i], PL[j], method, phys, YS[j])
        if m > 1:
            propagate_lanes(spec, YS, m, PL, JL, EL, R)
        for j in range(m):
            if m > 1 and R[j, R_STATUS] != REDO:
                for c4 in range(4):
                    ys[c4] = R[j, R_Q0 + c4]
                end = (int(R[j, R_STATUS]), int(R[j, R_STEPS]), R[j, R_S], R[j, R_ERR],
                       int(R[j, R_EVENT]))
                batch_row(method, PL[j], end, ys, ye, OUT[i + j])
            else:
                fly_row(kernel, method, YS[j], PL[j], JL[j], EL[j], SC, OUT[i + j])
        i += m


@kernel
def propagate_rows(spec, X0, PRM, GROUP, JOB, EV, OUT):
    """:func:`propagate_batch` with every row alone, through
    :func:`~gravturn.series.stepping.propagate` (the step loop of :func:`gravturn.simulate`;
    ``spec[K_WIDTH]`` is not read): the same ``OUT``, bit for bit.  It has no lane loop, so it
    compiles in a fraction of the batch loop's time (measured: 3.1-3.5 s against 11-18 s,
    docs/benchmarks.md): the loop a sweep flies until the batch loop is in this
    machine's cache (:func:`gravturn.series.warmup.sweep_lanes`).  Each row flies copies of
    its group's parameters, job and events (the standard atmosphere switches layers in
    them)."""
    kernel, method = spec[K_KERNEL], spec[K_METHOD]
    polar = spec[K_POLAR] != 0
    SC = np.empty((2, 4))
    phys = np.empty(4)
    y0 = np.empty(4)
    PL = np.empty((1, PRM.shape[1]))
    JL = np.empty((1, JOB.shape[1]))
    EL = np.empty((1, EV.shape[1], EV.shape[2]))
    for i in range(X0.shape[0]):
        copy_group(PRM, JOB, EV, GROUP[i], PL, JL, EL, 0)
        start_row(polar, X0[i], PL[0], method, phys, y0)
        fly_row(kernel, method, y0, PL[0], JL[0], EL[0], SC, OUT[i])
