"""The batch loops: :func:`propagate_lanes` flies ``LANES`` trajectories of one vehicle in lock
step (their coefficients side by side, the quiet steps together, any other step with
:func:`gravturn.series.stepping.advance`), and :func:`propagate_batch`, the sweep kernel, runs
many trajectories to their end states through it or through
:func:`gravturn.series.stepping.propagate`, bit for bit as one-at-a-time runs."""

from __future__ import annotations

import math

import numpy as np

from .._jit import inline_kernel, kernel
from .event_location import E_DIR, E_POLY, linear_event, moves_away, no_root_hp
from .job import COLLAPSE, DONE, EVENT, MAX_STEPS, NONFINITE, job_settings
from .recurrence import NWORK, method_coefficients
from .stepping import (advance, burnout_physical, error_of, log_step, polynomial_end, powers,
                       propagate, scales, summed_error)
from .variables import time_of, to_physical, to_series

__all__ = ["LANES", "R_STATUS", "R_STEPS", "R_S", "R_Q0", "R_ERR", "R_EVENT", "REDO", "RUNNING",
           "B_STATUS", "B_STEPS", "B_S", "B_X", "B_Z", "B_U", "B_W", "B_ERR", "B_T", "B_EVENT",
           "B_COLUMNS", "coefficients_by_lane", "quiet_event_by_lane", "quiet_state_by_lane",
           "quiet_steps", "propagate_lanes", "cos_sin_deg", "batch_row", "propagate_batch"]

#: Trajectories advanced together by the batch loop (:func:`propagate_lanes`): the width of the
#: generated SIMD coefficient kernel (:mod:`gravturn.series.simd`), 8 doubles (one AVX-512
#: register, two AVX2 ones).
LANES = 8

# Columns of the lane results of :func:`propagate_lanes`.
R_STATUS, R_STEPS, R_S, R_Q0, R_ERR, R_EVENT = 0, 1, 2, 3, 7, 8
#: Lane status: the lane recorded more events than a lane keeps (8); run it with propagate.
REDO = -2
#: Lane status: still flying.
RUNNING = -1


# Columns of the output of :func:`propagate_batch`.
B_STATUS, B_STEPS, B_S, B_X, B_Z, B_U, B_W, B_ERR, B_T, B_EVENT = range(10)
B_COLUMNS = 10


@kernel
def coefficients_by_lane(method, S, Y, order, prm, CT, WT):
    """The coefficients of every lane, one after the other, into the lane-minor arrays
    ``CT[i, n, l]``, ``WT[i, n, l]`` (the generated modules replace this by the SIMD kernel of
    :mod:`gravturn.series.simd`, which gives the same bits)."""
    C = np.empty((5, order + 1))
    W = np.empty((NWORK, order + 1))
    for l in range(S.shape[0]):
        method_coefficients(method, S[l], Y[l], order, prm, C, W)
        for i in range(4):
            for n in range(order + 1):
                CT[i, n, l] = C[i, n]
        for i in range(NWORK):
            for n in range(order + 1):
                WT[i, n, l] = W[i, n]


@inline_kernel
def quiet_event_by_lane(CT, WT, HS, ev, e, order, g, hp, QF):
    """``QF[l]`` = 1.0 where event ``e`` (a polynomial one) is proven absent from lane ``l``'s
    step ``HS[l]`` by the tests of :func:`~gravturn.series.stepping.advance` (``linear_event``,
    ``no_root_hp``, ``moves_away`` of :mod:`gravturn.series.event_location`), else 0.0 (``g``,
    ``hp``: scratch vectors of order + 1).  The generated modules use the SIMD form
    (:func:`gravturn.series.simd.quiet_intrinsics`), the same operations on all lanes at
    once."""
    for l in range(HS.shape[0]):
        powers(HS[l], order, hp)
        linear_event(ev, e, CT[:, :, l], WT[:, :, l], order, g)
        QF[l] = 1.0 if (no_root_hp(g, order, hp) or
                        moves_away(g, order, hp, ev[e, E_DIR])) else 0.0


@inline_kernel
def quiet_state_by_lane(CT, HS, SC, order, hp, YN, EN):
    """The state at the end of each lane's step ``HS[l]`` (``YN[:, l]``) and its error estimate
    (``EN[l]``) as :func:`~gravturn.series.stepping.advance` makes them (``polynomial_end``,
    ``error_of``; ``SC[:, l]``: the error scales, ``hp``: a scratch vector).  The generated
    modules use the SIMD form, the same operations on all lanes at once."""
    for l in range(HS.shape[0]):
        powers(HS[l], order, hp)
        polynomial_end(CT[:, :, l], order, hp, YN[:, l])
        EN[l] = error_of(CT[:, :, l], order, abs(hp[order]), SC[:, l])


@inline_kernel
def quiet_steps(method, S, Y, CT, WT, order, ev, ST, s_end, direction, log_tol_root_0,
                 log_tol_root_1, h_min, floors, SC, HS, g, hp, QF, YN, EN, SN, LAST, OK, sc):
    """The step of every running lane whose step is quiet -- finite coefficients, no collapse,
    every event proven absent from the step by the tests of
    :func:`~gravturn.series.stepping.advance` (its polynomial's variation below its value, or
    moving away from the event's side) -- with the operations of ``advance``, lane by lane in
    the same order, the lanes side by side (:func:`quiet_event_by_lane`,
    :func:`quiet_state_by_lane`: SIMD vectors in the generated modules).

    ``OK[l]`` says which lanes it took; for them ``SN[l]`` (the independent variable reached),
    ``YN[:, l]`` (the state there), ``EN[l]`` (the error estimate) and ``LAST[l]`` (the end
    was reached).  The other running lanes (an event to locate, a collapse, a non-finite
    value) are left to ``advance`` itself, which then repeats the same first operations; so
    are all lanes when the event table has an event without a polynomial form (it is
    sampled at every step).
    """
    n_lanes = S.shape[0]
    for e in range(ev.shape[0]):
        if ev[e, E_POLY] == 0.0:
            for l in range(n_lanes):
                OK[l] = False
            return
    for l in range(n_lanes):
        OK[l] = ST[l] == RUNNING
        HS[l] = 0.0
        for i in range(4):
            SC[i, l] = 1.0
    for l in range(n_lanes):
        for i in range(4):
            if not (math.isfinite(CT[i, 0, l]) and math.isfinite(CT[i, 1, l]) and
                    math.isfinite(CT[i, order - 1, l]) and math.isfinite(CT[i, order, l])):
                OK[l] = False
    # the step size (log and exp per lane)
    for l in range(n_lanes):
        if not OK[l]:
            continue
        scales(method, Y[l], floors, sc)
        for i in range(4):
            SC[i, l] = sc[i]
        h = math.exp(log_step(CT[:, :, l], order, sc, log_tol_root_0, log_tol_root_1))
        remaining = abs(s_end - S[l])
        LAST[l] = False
        if h >= remaining:
            h = remaining
            LAST[l] = True
        elif h < h_min or not math.isfinite(h):
            OK[l] = False
            continue
        HS[l] = direction * h
    # events: the no-root tests of advance on each event polynomial
    for e in range(ev.shape[0]):
        quiet_event_by_lane(CT, WT, HS, ev, e, order, g, hp, QF)
        for l in range(n_lanes):
            if QF[l] == 0.0:
                OK[l] = False
    # the state at the end of the step and the error estimate
    quiet_state_by_lane(CT, HS, SC, order, hp, YN, EN)
    for l in range(n_lanes):
        SN[l] = s_end if LAST[l] else S[l] + HS[l]


@kernel
def propagate_lanes(method, YS, m, prm, job, ev, R):
    """:func:`~gravturn.series.stepping.propagate` for the first ``m`` of the ``LANES`` initial
    states ``YS[l]`` (the method's variables) with one parameter vector, job and event table,
    in lock step: each iteration computes the coefficients of all lanes at once, then the quiet
    steps of all lanes side by side (:func:`quiet_steps`) and any other with
    :func:`~gravturn.series.stepping.advance`, the step of ``propagate``, so that every lane
    takes the very steps of a one-at-a-time run.  A lane
    that has ended is carried along (its coefficients are computed and ignored); lanes
    ``m..LANES-1`` are padding.

    ``R[l]`` receives (status, number of segments, independent variable reached, the state
    reached (4 columns), summed error estimate, index of the last recorded event or -1); the
    status is ``REDO`` for a lane that recorded more than 8 events (only non-terminal events
    are recorded without ending the flight): the caller runs it with ``propagate``.
    """
    n_lanes = YS.shape[0]
    (s0, s_end, order, max_steps, n_samples, first_arc, floors, direction, span, log_tol_root_0,
     log_tol_root_1, h_min) = job_settings(job)
    # coefficients lane-minor (CT[i, n, l]: the SIMD kernel stores whole vectors), and one
    # lane's copy for the scalar step
    CT = np.empty((5, order + 1, n_lanes))
    WT = np.empty((NWORK, order + 1, n_lanes))
    C = np.empty((5, order + 1))
    W = np.empty((NWORK, order + 1))
    SC = np.empty((4, n_lanes))
    YN = np.empty((4, n_lanes))
    HS = np.empty(n_lanes)
    QF = np.empty(n_lanes)
    EN = np.empty(n_lanes)
    SN = np.empty(n_lanes)
    LAST = np.empty(n_lanes, np.bool_)
    OK = np.empty(n_lanes, np.bool_)
    scale = np.empty(4)
    y_new = np.empty(4)
    gpoly = np.empty(order + 1)
    hp = np.empty(order + 1)
    Y = YS.copy()
    S = np.full(n_lanes, s0)
    K = np.zeros(n_lanes, np.int64)
    NEV = np.zeros(n_lanes, np.int64)
    ST = np.full(n_lanes, RUNNING, np.int64)
    ERR = np.zeros(n_lanes)
    EVL = np.empty((n_lanes, 8, 2))  # recorded events of each lane (see REDO)
    for l in range(n_lanes):
        if l >= m or span == 0.0:
            ST[l] = DONE  # padding, or nothing to fly
    while True:
        running = False
        for l in range(n_lanes):
            if ST[l] == RUNNING:
                if K[l] >= max_steps:
                    ST[l] = MAX_STEPS
                else:
                    running = True
        if not running:
            break
        coefficients_by_lane(method, S, Y, order, prm, CT, WT)
        quiet_steps(method, S, Y, CT, WT, order, ev, ST, s_end, direction, log_tol_root_0,
                     log_tol_root_1, h_min, floors, SC, HS, gpoly, hp, QF, YN, EN, SN, LAST, OK,
                     scale)
        for l in range(n_lanes):
            if ST[l] != RUNNING:
                continue
            if OK[l]:
                S[l] = SN[l]
                for i in range(4):
                    Y[l, i] = YN[i, l]
                ERR[l] += EN[l]  # summed_error's order: segment by segment
                K[l] += 1
                if LAST[l]:
                    ST[l] = DONE
                continue
            for i in range(4):  # (row 4 is written by advance)
                for n in range(order + 1):
                    C[i, n] = CT[i, n, l]
            for i in range(NWORK):
                for n in range(order + 1):
                    W[i, n] = WT[i, n, l]
            code, s_l, EV, n_ev = advance(method, S[l], Y[l], C, W, order, prm, ev, EVL[l],
                                           NEV[l], K[l], first_arc, s_end, direction,
                                           log_tol_root_0, log_tol_root_1, h_min, n_samples,
                                           floors, scale, y_new, gpoly, hp)
            S[l] = s_l
            NEV[l] = n_ev
            if EV.shape[0] != EVL.shape[1]:
                # more recorded events than a lane keeps: the caller runs it alone
                ST[l] = REDO
                continue
            if code == NONFINITE or code == COLLAPSE:
                ST[l] = code
                continue
            ERR[l] += C[4, 2]  # summed_error's order: segment by segment
            K[l] += 1
            if code >= 0:
                ST[l] = code
    for l in range(m):
        R[l, R_STATUS] = ST[l]
        R[l, R_STEPS] = K[l]
        R[l, R_S] = S[l]
        for i in range(4):
            R[l, R_Q0 + i] = Y[l, i]
        R[l, R_ERR] = ERR[l]
        R[l, R_EVENT] = EVL[l, NEV[l] - 1, 0] if NEV[l] > 0 else -1.0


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
def batch_row(method, prm, st, n, s_end, q0, q1, q2, q3, err, event, OUT, i, ys, ye):
    """Row ``i`` of the output of :func:`propagate_batch` from the end of one trajectory
    (``ys``, ``ye``: scratch vectors of 4)."""
    if st == DONE:
        x, z, u, w = burnout_physical(method, q0, q1, q2, q3, prm)
        t_end = math.nan  # the caller's burn-out time
    else:
        ys[0] = q0
        ys[1] = q1
        ys[2] = q2
        ys[3] = q3
        to_physical(method, ys, prm, ye)
        x, z, u, w = ye[0], ye[1], ye[2], ye[3]
        t_end = time_of(method, s_end, prm)
    OUT[i, B_STATUS] = st
    OUT[i, B_STEPS] = n
    OUT[i, B_S] = s_end
    OUT[i, B_X] = x
    OUT[i, B_Z] = z
    OUT[i, B_U] = u
    OUT[i, B_W] = w
    OUT[i, B_ERR] = err
    OUT[i, B_T] = t_end
    OUT[i, B_EVENT] = event if st == EVENT else -1


@kernel
def propagate_batch(method, X0, polar, PRM, GROUP, JOB, EV, OUT):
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
    a group goes through ``propagate`` itself.  No Python object is touched: the loop runs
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
            propagate_lanes(method, YS, m, prm, JOB[g], EV[g], R)
        for j in range(m):
            if m > 1 and R[j, R_STATUS] != REDO:
                batch_row(method, prm, int(R[j, R_STATUS]), int(R[j, R_STEPS]), R[j, R_S],
                           R[j, R_Q0], R[j, R_Q0 + 1], R[j, R_Q0 + 2], R[j, R_Q0 + 3],
                           R[j, R_ERR], int(R[j, R_EVENT]), OUT, i + j, ys, ye)
                continue
            st, n, BLOCK, s_end, q0, q1, q2, q3, EVR = propagate(method, YS[j], prm, JOB[g],
                                                                 EV[g])
            event = int(EVR[EVR.shape[0] - 1, 0]) if EVR.shape[0] > 0 else -1
            batch_row(method, prm, st, n, s_end, q0, q1, q2, q3, summed_error(BLOCK, n), event,
                       OUT, i + j, ys, ye)
        i += m
