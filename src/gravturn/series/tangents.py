"""The tangents of a flight carried over the steps of its plain step loop: jet transport at
first order, after the flight.

The plain loop (:func:`~.stepping.propagate`) chooses every step, locates every event and ends
the flight; :func:`tangent_sweep` then walks its segments once more with the column kernel
(:func:`~.kernels.column_kernel_address`: the state and its tangent columns, each along its
own parameter seeds), from each segment's start state and over its stored signed step, and
moves the tangent columns ``S_j = dy/dk_j`` to the segment's end.  The tangents ride on the
state's steps exactly as an augmented step loop's rows would, without their cost in the loop
(the event tests, the step control): the kernel runs in a loop of a few instructions.

A segment in the standard atmosphere flies the layer the plain loop recorded for it (the
meta row's column 3, :func:`~.stepping.step_loop`); the density is continuous across a
boundary, so the tangents pass it unchanged.
"""

from __future__ import annotations

import numpy as np

from .._jit import kernel
from .._jit import kmath as math
from ..layout import EV_COLUMNS, I_ATM, I_LAYER, I_TANGENTS, META_LAYER
from .arithmetic import horner
from .kernels import NWORK, call_coefficients
from .layer_switch import set_layer

__all__ = ["tangent_sweep", "end_rows"]


@kernel
def tangent_sweep(kernel, BLOCK, n, y0, prm, order):
    """The tangent columns over the first ``n`` segments of a plain flight.

    Parameters
    ----------
    kernel : int
        The column kernel's address (:func:`~.kernels.column_kernel_address`) of the arc's
        formulation at ``order``.
    BLOCK : ndarray, shape (>= n, 5, order + 1)
        The plain loop's segments: rows 0..3 the state's coefficients (column 0 the state at
        the segment's start), row 4 the meta row (start, signed step, error, layer).
    n : int
        The number of segments.
    y0 : ndarray, shape (4 (1 + ncol),)
        The state at the flight's start and the tangents there (``dy0/dk_j``).
    prm : ndarray
        The arc's packed parameters with the tangent table (the number of columns ``ncol``
        and their seeds, :func:`gravturn.engine.columns.tangent_table`); its layer slots are
        changed in place in the standard atmosphere.
    order : int
        The series order of the flight (the kernel's).

    Returns
    -------
    TB : ndarray, shape (n, 4 (1 + ncol) + 1, order + 1)
        Each segment's coefficients of the state and of every tangent column (dense output),
        its last row the plain segment's meta row.
    yT : ndarray, shape (4 ncol,)
        The tangent columns at the end of the last segment.
    """
    nstate = y0.shape[0]
    if order < META_LAYER or prm[I_TANGENTS] <= 0.0 or \
            nstate != 4 * (1 + int(prm[int(prm[I_TANGENTS])])):
        # (the kernel writes 4 rows a column: a table of another count would write past TB)
        raise ValueError("tangent_sweep: the state's rows are not 4 per tangent column of "
                         "the parameters' tangent table (or the order is below 3)")
    TB = np.empty((n, nstate + 1, order + 1))
    W = np.empty((max(NWORK, nstate), order + 1))
    no_events = np.empty((0, EV_COLUMNS))
    y = y0.copy()
    layered = prm[I_ATM] == 2.0
    for k in range(n):
        for i in range(4):
            y[i] = BLOCK[k, i, 0]
        if layered and prm[I_LAYER] != BLOCK[k, 4, META_LAYER]:
            set_layer(prm, no_events, int(BLOCK[k, 4, META_LAYER]))
        C = TB[k]
        call_coefficients(kernel, BLOCK[k, 4, 0], y, order, prm, C, W)
        hs = BLOCK[k, 4, 1]
        for i in range(4, nstate):
            y[i] = horner(C[i], order, hs)
        for m in range(order + 1):
            C[nstate, m] = BLOCK[k, 4, m]
    return TB, y[4:].copy()


@kernel
def end_rows(dt, y, dy, dmass):
    """The rows of a sensitivity Jacobian (:data:`gravturn.sensitivities.QUANTITIES`: t, x,
    z, u, w, speed, gamma_deg, mass) at a flight's end state ``y = (x, z, u, w)``: the end
    time's ``dt``, the state's ``dy`` (4 rows), the speed's and the path angle's from them
    (``(u du + w dw)/v``, ``(u dw - w du)/v^2`` in degrees), the mass's ``dmass``; one
    column per key."""
    k = dy.shape[1]
    u = y[2]
    w = y[3]
    v2 = u * u + w * w
    v = math.sqrt(v2)
    deg = 180.0 / math.pi / v2
    out = np.empty((8, k))
    for j in range(k):
        out[0, j] = dt[j]
        for i in range(4):
            out[1 + i, j] = dy[i, j]
        out[5, j] = (u * dy[2, j] + w * dy[3, j]) / v
        out[6, j] = (u * dy[3, j] - w * dy[2, j]) * deg
        out[7, j] = dmass[j]
    return out
