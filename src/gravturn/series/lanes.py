"""Lanes: :func:`propagate_lanes` flies ``LANES`` trajectories of one vehicle in lock step --
their coefficients side by side, the quiet steps (no event, no collapse) together, any other
step with :func:`gravturn.series.stepping.advance` -- so that every lane takes the very steps
of a one-at-a-time :func:`gravturn.series.stepping.propagate`."""

from __future__ import annotations

import math

import numpy as np

from .._jit import inline_kernel, kernel
from .event_location import E_A0, E_AW, E_C, E_DIR, E_POLY
from ..layout import (COLLAPSE, DONE, MAX_STEPS, NONFINITE, R_ERR, R_EVENT, R_Q0, R_S, R_STATUS,
                      R_STEPS, REDO, RUNNING)
from .job import job_settings
from .kernels import LANES, NWORK, call_coefficients, call_lane_coefficients
from .stepping import advance, log_step, scales

__all__ = ["LANES", "R_STATUS", "R_STEPS", "R_S", "R_Q0", "R_ERR", "R_EVENT", "REDO", "RUNNING",
           "coefficients_by_lane",
           "lane_powers", "quiet_event_by_lane", "quiet_state_by_lane", "quiet_steps",
           "propagate_lanes",
           "lane_results"]



@kernel
def coefficients_by_lane(kernel, S, Y, order, prm, CT, WT):
    """The coefficients of every lane by the scalar ``kernel``, one lane after the other, into
    the lane-minor arrays ``CT[i, n, l]``, ``WT[i, n, l]`` (for a method without a lane
    kernel)."""
    C = np.empty((5, order + 1))
    W = np.empty((NWORK, order + 1))
    for l in range(S.shape[0]):
        call_coefficients(kernel, S[l], Y[l], order, prm, C, W)
        for i in range(4):
            for n in range(order + 1):
                CT[i, n, l] = C[i, n]
        for i in range(NWORK):
            for n in range(order + 1):
                WT[i, n, l] = W[i, n]


@inline_kernel
def lane_powers(HS, order, HPL):
    """``HPL[n, l] = HS[l]^n`` for n = 0..order, by repeated multiplication (the operations of
    :func:`~gravturn.series.stepping.powers`, the lanes innermost)."""
    n_lanes = HS.shape[0]
    for l in range(n_lanes):
        HPL[0, l] = 1.0
    for n in range(1, order + 1):
        for l in range(n_lanes):
            HPL[n, l] = HPL[n - 1, l] * HS[l]


@inline_kernel
def quiet_event_by_lane(CT, WT, HPL, ev, e, order, GL, AUX, QF):
    """``QF[l]`` = 1.0 where event ``e`` (a polynomial one) is proven absent from lane ``l``'s
    step (powers ``HPL[:, l]``) by the tests of :func:`~gravturn.series.stepping.advance`
    (``linear_event``, ``no_root_hp``, ``moves_away`` of
    :mod:`gravturn.series.event_location`), else 0.0: their operations in their order for
    each lane, the lanes innermost so that the compiler keeps them in vector registers
    (``GL``: scratch (order + 1, lanes), ``AUX``: (3, lanes))."""
    n_lanes = QF.shape[0]
    for n in range(order + 1):
        for l in range(n_lanes):
            GL[n, l] = 0.0
    for i in range(4):
        a_i = ev[e, E_A0 + i]
        if a_i != 0.0:
            for n in range(order + 1):
                for l in range(n_lanes):
                    GL[n, l] += a_i * CT[i, n, l]
    aw = ev[e, E_AW]
    if aw != 0.0:
        for n in range(order):
            for l in range(n_lanes):
                GL[n, l] += aw * WT[2, n, l]
    c = ev[e, E_C]
    for l in range(n_lanes):
        GL[0, l] += c
        AUX[0, l] = 0.0  # no_root_hp's bound
        AUX[1, l] = GL[1, l] * HPL[1, l]  # moves_away's d1
        AUX[2, l] = 0.0  # moves_away's dvar
    for n in range(1, order + 1):
        for l in range(n_lanes):
            AUX[0, l] += abs(GL[n, l] * HPL[n, l])
    for n in range(2, order + 1):
        for l in range(n_lanes):
            AUX[2, l] += n * abs(GL[n, l] * HPL[n, l])
    edir = ev[e, E_DIR]
    for l in range(n_lanes):
        g0, d1, dvar = GL[0, l], AUX[1, l], AUX[2, l]
        away = (edir < 0.0 and g0 >= 0.0 and d1 > dvar) or \
            (edir > 0.0 and g0 <= 0.0 and -d1 > dvar)
        QF[l] = 1.0 if (abs(g0) > AUX[0, l] or away) else 0.0


@inline_kernel
def quiet_state_by_lane(CT, HPL, SC, order, YN, EN):
    """The state at the end of each lane's step (powers ``HPL[:, l]``; ``YN[:, l]``) and its
    error estimate (``EN[l]``) with the operations of
    :func:`~gravturn.series.stepping.advance` (``polynomial_end``, ``error_of``; ``SC[:, l]``:
    the error scales), the lanes innermost."""
    n_lanes = EN.shape[0]
    for i in range(4):
        for l in range(n_lanes):
            YN[i, l] = CT[i, 0, l]
        for n in range(1, order + 1):
            for l in range(n_lanes):
                YN[i, l] += CT[i, n, l] * HPL[n, l]
    for l in range(n_lanes):
        EN[l] = 0.0
    for i in range(4):
        for l in range(n_lanes):
            e_i = abs(CT[i, order, l]) * abs(HPL[order, l]) / SC[i, l]
            if e_i > EN[l]:
                EN[l] = e_i


@inline_kernel
def quiet_steps(method, S, Y, CT, WT, ev, ST, settings, SC, HS, GL, HPL, AUX, QF, YN, EN, SN,
                LAST, OK, sc):
    """The step of every running lane whose step is quiet -- finite coefficients, no collapse,
    every event proven absent from the step by the tests of
    :func:`~gravturn.series.stepping.advance` (its polynomial's variation below its value, or
    moving away from the event's side) -- with the operations of ``advance``, lane by lane in
    the same order, the lanes side by side (:func:`quiet_event_by_lane`,
    :func:`quiet_state_by_lane`).

    ``OK[l]`` says which lanes it took; for them ``SN[l]`` (the independent variable reached),
    ``YN[:, l]`` (the state there), ``EN[l]`` (the error estimate) and ``LAST[l]`` (the end
    was reached).  The other running lanes (an event to locate, a collapse, a non-finite
    value) are left to ``advance`` itself, which then repeats the same first operations; so
    are all lanes when the event table has an event without a polynomial form (it is
    sampled at every step).  ``settings``: the :class:`~gravturn.series.job.StepSettings` of the
    job; the other arrays are scratch of :func:`propagate_lanes`.  (Arrays, not tuples of them:
    numba counts the references of an array each time a tuple holding it is passed or read,
    which cost 10% in this loop.)
    """
    (s0_, s_end, order, max_steps_, n_samples_, first_arc_, floors, direction, span_,
     log_tol_root_0, log_tol_root_1, h_min) = settings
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
    lane_powers(HS, order, HPL)
    for e in range(ev.shape[0]):
        quiet_event_by_lane(CT, WT, HPL, ev, e, order, GL, AUX, QF)
        for l in range(n_lanes):
            if QF[l] == 0.0:
                OK[l] = False
    # the state at the end of the step and the error estimate
    quiet_state_by_lane(CT, HPL, SC, order, YN, EN)
    for l in range(n_lanes):
        SN[l] = s_end if LAST[l] else S[l] + HS[l]


@inline_kernel
def lane_results(m, ST, K, S, Y, ERR, EVL, NEV, R):
    """``R[l]`` for the first ``m`` lanes (see :func:`propagate_lanes`) from their statuses,
    segments, independent variables, states, summed errors and recorded events."""
    for l in range(m):
        R[l, R_STATUS] = ST[l]
        R[l, R_STEPS] = K[l]
        R[l, R_S] = S[l]
        for i in range(4):
            R[l, R_Q0 + i] = Y[l, i]
        R[l, R_ERR] = ERR[l]
        R[l, R_EVENT] = EVL[l, NEV[l] - 1, 0] if NEV[l] > 0 else -1.0


@kernel
def propagate_lanes(kernel, lane_kernel, method, YS, m, prm, job, ev, R):
    """:func:`~gravturn.series.stepping.propagate` for the first ``m`` of the ``LANES`` initial
    states ``YS[l]`` (the method's variables) with one parameter vector, job and event table,
    in lock step: each iteration computes the coefficients of all lanes at once (the lane
    kernel at address ``lane_kernel``, or lane by lane the scalar ``kernel`` if it is 0), then
    the quiet
    steps of all lanes side by side (:func:`quiet_steps`) and any other with
    :func:`~gravturn.series.stepping.advance`, the step of ``propagate``, so that every lane
    takes the very steps of a one-at-a-time run.  A lane that has ended is carried along (its
    coefficients are computed and ignored); lanes ``m..LANES-1`` are padding.

    ``R[l]`` receives (status, number of segments, independent variable reached, the state
    reached (4 columns), summed error estimate, index of the last recorded event or -1); the
    status is ``REDO`` for a lane that recorded more than 8 events (only non-terminal events
    are recorded without ending the flight): the caller runs it with ``propagate``.
    """
    n_lanes = YS.shape[0]
    settings = job_settings(job)
    s0, order, max_steps, span = settings.s0, settings.order, settings.max_steps, settings.span
    # coefficients lane-minor (CT[i, n, l]: the lane kernel stores whole vectors), and one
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
    GL = np.empty((order + 1, n_lanes))  # the quiet steps' lane-minor scratch
    HPL = np.empty((order + 1, n_lanes))
    AUX = np.empty((3, n_lanes))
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
        if lane_kernel != 0:
            call_lane_coefficients(lane_kernel, S, Y, order, prm, CT, WT)
        else:
            coefficients_by_lane(kernel, S, Y, order, prm, CT, WT)
        quiet_steps(method, S, Y, CT, WT, ev, ST, settings, SC, HS, GL, HPL, AUX, QF, YN, EN, SN,
                    LAST, OK, scale)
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
            code, s_l, EV, n_ev = advance(method, S[l], Y[l], C, W, prm, ev, EVL[l], NEV[l], K[l],
                                          settings, scale, y_new, gpoly, hp)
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
    lane_results(m, ST, K, S, Y, ERR, EVL, NEV, R)
