"""The tangents of a flight carried over the steps of its step loop: jet transport at first
order.

A one-stage flight (:func:`lean_tangents`, ``gt.sensitivity``'s one-call path) flies the
state and its tangent columns ``S_j = dy/dk_j`` in one step loop
(:func:`~.stepping.step_loop`) with the column kernel (:func:`~.kernels.
column_kernel_address`: the state and its columns, each along its own parameter seeds): the
step size, its error and the events read the state's rows only, so the steps are the plain
flight's to the bit while the tangents stay finite.  For the other flights the plain loop
(:func:`~.stepping.propagate`) chooses every step, locates every event and ends the flight;
:func:`tangent_sweep` then walks its segments once more with the column kernel, from each
segment's start state and over its stored signed step, and moves the columns to the
segment's end: the tangents ride on the state's steps as the one-loop path's rows do.

A segment in the standard atmosphere flies the layer the plain loop recorded for it (the
meta row's column 3, :func:`~.stepping.step_loop`); the density is continuous across a
boundary, so the tangents pass it unchanged.
"""

from __future__ import annotations

import numpy as np

from .._jit import inline_kernel, kernel
from .._jit import kmath as math
from ..layout import (DONE, EV_COLUMNS, EVENT, I_ATM, I_C, I_LAYER, I_TANGENTS, J_ORDER,
                      META_LAYER)
from .arithmetic import horner
from .kernels import NWORK, call_coefficients
from .stepping import step_loop
from .layer_switch import set_layer

__all__ = ["tangent_sweep", "lean_tangents", "columns_fit", "end_rows"]


@inline_kernel
def columns_fit(nstate, prm, order):
    """Whether a state of ``nstate`` rows is 4 per tangent column of the parameters' tangent
    table, at an order of 3 or more (the meta row's layer column): the column kernel writes
    4 rows a column, so a table of another count would read and write past the arrays (the
    callers raise ValueError)."""
    return not (order < META_LAYER or prm[I_TANGENTS] <= 0.0 or
                nstate != 4 * (1 + int(prm[int(prm[I_TANGENTS])])))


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
    if not columns_fit(nstate, prm, order):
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


@kernel
def lean_tangents(kernels, method, job, ev, tangent, motion):
    """A one-stage flight and its keys' total derivatives at its end in one compiled call:
    the step loop (:func:`~.stepping.step_loop`) of the state and its tangent columns, the
    column kernel computing both at every step (the step size, its error and the events
    read the state's rows only: the plain flight's steps, to the bit, while the tangents
    stay finite), the right-hand side at the end (the plain kernel's order-1 coefficients
    there), the end's motion (burn-out: the burn time's; the ground: ``-(S_k)_z / z'``) and
    :func:`end_rows`.

    ``kernels = (plain, column)`` addresses; ``ev`` the plain flight's events; ``tangent =
    (prm_t, y0t)``: the plain flight's packed parameters with the tangent table, and its start
    state (method III's variables are the physical ones) with the keys' start tangents (the
    step loop switches ``ev`` and ``prm_t`` in place in the standard atmosphere: give
    copies); ``motion`` (4, keys): rows burn, start, d_m0, d_c
    (:func:`gravturn.sensitivities.endpoint.key_motion`).  Returns the plain flight's
    ``(status, n, BLOCK, s, x, z, u, w, EV)`` (``BLOCK`` the state's rows and the meta row of
    each segment, as :func:`~.stepping.propagate` returns them) and the Jacobian's rows (8,
    keys) -- NaN where the flight ends neither at burn-out nor on the ground (the caller
    takes the general path then: a tangent that is not finite ends this loop, not the plain
    flight).  Raises ValueError where :func:`columns_fit` is False."""
    prm_t, y0 = tangent
    order = int(job[J_ORDER])
    nstate = y0.shape[0]
    if not columns_fit(nstate, prm_t, order):
        raise ValueError("lean_tangents: the state's rows are not 4 per tangent column of "
                         "the parameters' tangent table (or the order is below 3)")
    st, n, TB, s, yall, EV = step_loop(kernels[1], method, y0, prm_t, job, ev)
    B = np.empty((n, 5, order + 1))
    for k in range(n):
        for i in range(4):
            for m in range(order + 1):
                B[k, i, m] = TB[k, i, m]
        for m in range(order + 1):
            B[k, 4, m] = TB[k, nstate, m]
    nk = motion.shape[1]
    y = np.array([yall[0], yall[1], yall[2], yall[3]])
    C = np.empty((5, order + 1))
    W = np.empty((NWORK, order + 1))
    call_coefficients(kernels[0], s, y, order, prm_t, C, W)
    ground = st == EVENT and EV.shape[0] > 0 and int(EV[EV.shape[0] - 1, 0]) == 0
    dy = np.empty((4, nk))
    dt = np.empty(nk)
    dm = np.empty(nk)
    for j in range(nk):
        if st == DONE:
            dtau = motion[0, j]
        elif ground:
            dtau = -yall[4 + 4 * j + 1] / C[1, 1]
        else:
            dtau = math.nan
        for i in range(4):
            dy[i, j] = yall[4 + 4 * j + i] + C[i, 1] * dtau
        if ground:
            dy[1, j] = 0.0  # (on the ground to rounding: S_z - z' S_z / z')
        dt[j] = motion[1, j] + dtau
        dm[j] = motion[2, j] - s * motion[3, j] - prm_t[I_C] * dtau
    return st, n, B, s, y[0], y[1], y[2], y[3], EV, end_rows(dt, y, dy, dm)
