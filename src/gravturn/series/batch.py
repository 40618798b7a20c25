"""The sweep kernel :func:`propagate_batch`: many trajectories to their end states, the
consecutive rows of one vehicle ``LANES`` at a time through
:func:`gravturn.series.lanes.propagate_lanes`, a row alone through
:func:`gravturn.series.stepping.propagate`, bit for bit as one-at-a-time runs."""

from __future__ import annotations

import math

import numpy as np

from .._jit import kernel
from ..layout import (B_COLUMNS, B_ERR, B_EVENT, B_S, B_STATUS, B_STEPS, B_T, B_U, B_W, B_X, B_Z,
                      DONE, EVENT)
from .lanes import LANES, R_ERR, R_EVENT, R_Q0, R_S, R_STATUS, R_STEPS, REDO, propagate_lanes
from .stepping import burnout_physical, propagate, summed_error
from .variables import time_of, to_physical, to_series

__all__ = ["B_STATUS", "B_STEPS", "B_S", "B_X", "B_Z", "B_U", "B_W", "B_ERR", "B_T", "B_EVENT",
           "B_COLUMNS", "cos_sin_deg", "batch_row", "propagate_batch"]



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


@kernel
def propagate_batch(kernel, lane_kernel, method, X0, polar, PRM, GROUP, JOB, EV, OUT):
    """:func:`~gravturn.series.stepping.propagate` for many initial states, to the end state
    only (the sweep kernel).

    Row ``i`` starts from the physical state ``X0[i] = (x, z, u, w)`` -- or, with ``polar``,
    ``(x, z, speed, gamma_deg)``, turned into ``u = speed cos(gamma)``, ``w = speed sin(gamma)``
    exactly as :meth:`gravturn.Launch.from_speed` does -- with the parameters ``PRM[g]``, job
    ``JOB[g]`` and linearised events ``EV[g]`` of its group ``g = GROUP[i]`` (trajectories that
    share a vehicle share a group).  ``OUT[i]`` receives (status, number of steps, independent
    variable reached, x, z, u, w, summed error estimate, time reached, index of the terminal
    event or -1): at burn-out the state converted as
    :func:`~gravturn.series.stepping.burnout_physical` does, after a terminal event as
    :func:`~gravturn.series.variables.to_physical` does -- the operations of the
    single-trajectory path of :func:`gravturn.simulate`, so that a sweep reproduces
    one-at-a-time runs exactly.  Consecutive rows of one group run ``LANES`` at a time in lock
    step (:func:`propagate_lanes`, the same steps as ``propagate``); a row alone in its run of
    a group goes through ``propagate`` itself; ``kernel``, ``lane_kernel``: the addresses of
    the method's coefficient kernels (:mod:`gravturn.series.kernels`).  No Python object is touched: the loop runs
    without the GIL.
    """
    phys = np.empty(4)
    ys = np.empty(4)
    ye = np.empty(4)
    YS = np.empty((LANES, 4))
    R = np.empty((LANES, 9))
    n_rows = X0.shape[0]
    i = 0
    while i < n_rows:
        g = GROUP[i]
        prm = PRM[g]
        m = 1
        while m < LANES and i + m < n_rows and GROUP[i + m] == g:
            m += 1
        for j in range(m):
            phys[0] = X0[i + j, 0]
            phys[1] = X0[i + j, 1]
            if polar:
                c, sn = cos_sin_deg(X0[i + j, 3])
                phys[2] = X0[i + j, 2] * c
                phys[3] = X0[i + j, 2] * sn
            else:
                phys[2] = X0[i + j, 2]
                phys[3] = X0[i + j, 3]
            to_series(method, phys, prm, YS[j])
        if m > 1:
            for j in range(m, LANES):  # padding lanes: a copy of a real one
                for c4 in range(4):
                    YS[j, c4] = YS[0, c4]
            propagate_lanes(kernel, lane_kernel, method, YS, m, prm, JOB[g], EV[g], R)
        for j in range(m):
            if m > 1 and R[j, R_STATUS] != REDO:
                for c4 in range(4):
                    ys[c4] = R[j, R_Q0 + c4]
                end = (int(R[j, R_STATUS]), int(R[j, R_STEPS]), R[j, R_S], R[j, R_ERR],
                       int(R[j, R_EVENT]))
            else:
                st, n, BLOCK, s_end, q0, q1, q2, q3, EVR = propagate(kernel, method, YS[j], prm,
                                                                     JOB[g], EV[g])
                ys[0] = q0
                ys[1] = q1
                ys[2] = q2
                ys[3] = q3
                event = int(EVR[EVR.shape[0] - 1, 0]) if EVR.shape[0] > 0 else -1
                end = (st, n, s_end, summed_error(BLOCK, n), event)
            batch_row(method, prm, end, ys, ye, OUT[i + j])
        i += m
