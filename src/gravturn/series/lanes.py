"""Lanes: :func:`propagate_lanes` flies ``LANES`` trajectories in lock step, each with its own
parameters, job and event table (a sweep or a Monte Carlo over any case key) -- their
coefficients side by side, the quiet steps (no event, no collapse) together, any other step
with :func:`gravturn.series.stepping.advance` -- so that every lane takes the very steps of a
one-at-a-time :func:`gravturn.series.stepping.propagate`.

The lanes' numbers live in two arrays, lanes innermost (so that the compiler keeps a row in
vector registers): ``F[row, l]`` (floats, rows ``F_*``) and ``N[row, l]`` (counts, rows
``N_*``); ``P2[0]`` and ``P2[1]`` are the quiet steps' lane-minor scratch of ``order + 1``
rows (an event polynomial, the step's powers)."""

from __future__ import annotations


import numpy as np

from .._jit import counted_free_kernel, inline_kernel, kernel
from .._jit import kmath as math
from .event_location import (E_A0, E_AW, E_C, E_DIR, E_POLY, E_TYPE, EV_PATH_ANGLE,
                             START_ZERO_ULPS)
from ..layout import (COLLAPSE, DONE, FULL, J_MAX_STEPS, K_KERNEL, K_LANE_KERNEL, K_METHOD,
                      MAX_STEPS, NONFINITE, R_ERR, R_EVENT, R_Q0, R_S, R_STATUS, R_STEPS, REDO,
                      RUNNING)
from .job import job_settings
from .kernels import LANES, NWORK, call_coefficients, call_lane_coefficients
from .stepping import SCR_Y, StepAt, advance, log_step, scales, scratch

__all__ = ["LANES", "R_STATUS", "R_STEPS", "R_S", "R_Q0", "R_ERR", "R_EVENT", "REDO", "RUNNING",
           "coefficients_by_lane", "lane_powers", "quiet_event_by_lane", "quiet_state_by_lane",
           "quiet_steps", "start_lanes", "lane_inputs", "any_running", "take_quiet", "lane_copy",
           "propagate_lanes", "lane_results"]

# rows of the lanes' floats F: the independent variable, the quiet step's signed size, its
# no-event flag, error estimate and end, the summed error, the job's end, direction and
# collapse threshold, the quiet step's last-step and taken flags, the logarithms of the
# tolerance roots; 3 rows of the event tests' sums, 4 of error scales, 4 of error floors,
# 4 of the state at the quiet step's end
(F_S, F_HS, F_QF, F_EN, F_SN, F_ERR, F_SEND, F_DIR, F_HMIN, F_LAST, F_OK, F_LTR0,
 F_LTR1) = range(13)
F_AUX, F_SC, F_FLOOR, F_YN = 13, 16, 20, 24
F_ROWS = 28
# rows of the lanes' counts N: status, segments, recorded events
N_ST, N_K, N_NEV = range(3)



@kernel
def coefficients_by_lane(kernel, S, Y, order, PL, CT, WT):
    """The coefficients of every lane by the scalar ``kernel`` (lane ``l`` with its parameters
    ``PL[l]``), one lane after the other, into the lane-minor arrays ``CT[i, n, l]``,
    ``WT[i, n, l]`` (for a method without a lane kernel)."""
    C = np.empty((5, order + 1))
    W = np.empty((NWORK, order + 1))
    for l in range(S.shape[0]):
        call_coefficients(kernel, S[l], Y[l], order, PL[l], C, W)
        for i in range(4):
            for n in range(order + 1):
                CT[i, n, l] = C[i, n]
        for i in range(NWORK):
            for n in range(order + 1):
                WT[i, n, l] = W[i, n]


@inline_kernel
def lane_powers(F, HPL):
    """``HPL[n, l] = HS[l]^n`` (``HS``: row ``F_HS``) for n = 0..order, by repeated
    multiplication (the operations of :func:`~gravturn.series.stepping.powers`, the lanes
    innermost)."""
    n_lanes = LANES  # (a constant: the lane loops unroll into whole vectors)
    for l in range(n_lanes):
        HPL[0, l] = 1.0
    for n in range(1, HPL.shape[0]):
        for l in range(n_lanes):
            HPL[n, l] = HPL[n - 1, l] * F[F_HS, l]


@inline_kernel
def quiet_event_by_lane(CT, WT, EW, e, F, P2):
    """Row ``F_QF`` = 1.0 where event ``e`` (a polynomial one; lane ``l``'s linear form
    ``EW[e, :, l]``) is proven absent from lane ``l``'s step (powers ``P2[1][:, l]``) by the
    tests of :func:`~gravturn.series.stepping.advance` (``linear_event``, ``no_root_hp``,
    ``moves_away`` of :mod:`gravturn.series.event_location`), else 0.0: their operations in
    their order for each lane, the lanes innermost so that the compiler keeps them in vector
    registers (``P2[0]``: the event polynomials; rows ``F_AUX..F_AUX+2``: their sums).  A
    row of weights zero on every lane is skipped, as ``linear_event`` skips it."""
    GL, HPL = P2[0], P2[1]
    order = CT.shape[1] - 1
    n_lanes = LANES  # (a constant: the lane loops unroll into whole vectors)
    for n in range(order + 1):
        for l in range(n_lanes):
            GL[n, l] = 0.0
    for i in range(4):
        used = False
        for l in range(n_lanes):
            if EW[e, E_A0 + i, l] != 0.0:
                used = True
        if used:
            for n in range(order + 1):
                for l in range(n_lanes):
                    GL[n, l] += EW[e, E_A0 + i, l] * CT[i, n, l]
    used = False
    for l in range(n_lanes):
        if EW[e, E_AW, l] != 0.0:
            used = True
    if used:
        for n in range(order):
            for l in range(n_lanes):
                GL[n, l] += EW[e, E_AW, l] * WT[2, n, l]
    for l in range(n_lanes):
        GL[0, l] += EW[e, E_C, l]
        F[F_AUX, l] = 0.0  # no_root_hp's bound
        F[F_AUX + 1, l] = GL[1, l] * HPL[1, l]  # moves_away's d1
        F[F_AUX + 2, l] = 0.0  # moves_away's dvar
    for n in range(1, order + 1):
        for l in range(n_lanes):
            F[F_AUX, l] += abs(GL[n, l] * HPL[n, l])
    # moves_away is asked only where the bound does not prove the step free (as advance asks
    # it): its sum is skipped when every lane is proven by the bound alone
    bounded = True
    for l in range(n_lanes):
        if not abs(GL[0, l]) > F[F_AUX, l]:
            bounded = False
    if not bounded:
        for n in range(2, order + 1):
            for l in range(n_lanes):
                F[F_AUX + 2, l] += n * abs(GL[n, l] * HPL[n, l])
    for l in range(n_lanes):
        edir = EW[e, E_DIR, l]
        g0, d1, dvar = GL[0, l], F[F_AUX + 1, l], F[F_AUX + 2, l]
        away = (edir < 0.0 and g0 >= 0.0 and d1 > dvar) or \
            (edir > 0.0 and g0 <= 0.0 and -d1 > dvar)
        F[F_QF, l] = 1.0 if (abs(g0) > F[F_AUX, l] or away) else 0.0


@kernel
def near_zero_at_end(CT, WT, EW, F, l, HPL):
    """Whether one of lane ``l``'s events may be zero to rounding at the end of the arc's last
    step (powers ``HPL[:, l]``, rows ``F_YN..`` the state there;
    :func:`~gravturn.series.event_location.zero_at_end`, where ``advance`` takes it as zero,
    reached): a bound four times its rounding scale (the terms' size at the step's start and
    at its end, more than ``advance``'s at the end; ``|u| + |w|`` bounds the speed) plus the
    rounding of its value, so that every such step goes to ``advance``."""
    order = CT.shape[1] - 1
    eps = 2.220446049250313e-16
    for e in range(EW.shape[0]):
        g = EW[e, E_C, l]
        size = abs(g)
        for n in range(order + 1):
            c = EW[e, E_AW, l] * WT[2, n, l] if n < order else 0.0
            terms = abs(c)
            for i in range(4):
                c += EW[e, E_A0 + i, l] * CT[i, n, l]
                terms += abs(EW[e, E_A0 + i, l] * CT[i, n, l])
            g += c * HPL[n, l]
            size += terms * abs(HPL[n, l])
        sc = abs(EW[e, E_C, l]) + abs(EW[e, E_AW, l]) * (
            abs(WT[2, 0, l]) + abs(F[F_YN + 2, l]) + abs(F[F_YN + 3, l]))
        for i in range(4):
            sc += abs(EW[e, E_A0 + i, l]) * (abs(CT[i, 0, l]) + abs(F[F_YN + i, l]))
        if EW[e, E_TYPE, l] == EV_PATH_ANGLE:  # (term_scale's |u| + |w|: cos 90 deg is 6e-17)
            for i in (2, 3):
                sc += abs(CT[i, 0, l]) + abs(F[F_YN + i, l])
        if abs(g) <= 4.0 * START_ZERO_ULPS * eps * sc + 4.0 * (order + 2) * eps * size:
            return True
    return False


@inline_kernel
def quiet_state_by_lane(CT, F, HPL):
    """The state at the end of each lane's step (powers ``HPL[:, l]``; rows ``F_YN..``) and its
    error estimate (row ``F_EN``) with the operations of
    :func:`~gravturn.series.stepping.advance` (``polynomial_end``, ``error_of``; rows
    ``F_SC..``: the error scales), the lanes innermost."""
    order = CT.shape[1] - 1
    n_lanes = LANES  # (a constant: the lane loops unroll into whole vectors)
    for i in range(4):
        for l in range(n_lanes):
            F[F_YN + i, l] = CT[i, 0, l]
        for n in range(1, order + 1):
            for l in range(n_lanes):
                F[F_YN + i, l] += CT[i, n, l] * HPL[n, l]
    for l in range(n_lanes):
        F[F_EN, l] = 0.0
    for i in range(4):
        for l in range(n_lanes):
            e_i = abs(CT[i, order, l]) * abs(HPL[order, l]) / F[F_SC + i, l]
            if e_i > F[F_EN, l]:
                F[F_EN, l] = e_i


@counted_free_kernel
def quiet_steps(method, Y, CT, WT, EW, N, F, P2):
    """The step of every running lane whose step is quiet -- finite coefficients, no collapse,
    every event proven absent from the step by the tests of
    :func:`~gravturn.series.stepping.advance` (its polynomial's variation below its value, or
    moving away from the event's side) -- with the operations of ``advance``, lane by lane in
    the same order, the lanes side by side (:func:`quiet_event_by_lane`,
    :func:`quiet_state_by_lane`); every event of the tables ``EW`` must have a polynomial
    form (else no step is quiet: the caller does not call this).

    Row ``F_OK`` says which lanes it took; for them rows ``F_SN`` (the independent variable
    reached), ``F_YN..`` (the state there), ``F_EN`` (the error estimate) and ``F_LAST`` (the
    end was reached).  The other running lanes (an event to locate, a collapse, a non-finite
    value) are left to ``advance`` itself, which then repeats the same first operations.
    Compiled without reference counting, as ``advance`` (its views of the lanes' rows are
    free): it allocates nothing and returns nothing.
    """
    n_lanes = LANES  # (a constant: the lane loops unroll into whole vectors)
    order = CT.shape[1] - 1
    for l in range(n_lanes):
        F[F_OK, l] = 1.0 if N[N_ST, l] == RUNNING else 0.0
        F[F_HS, l] = 0.0
        for i in range(4):
            F[F_SC + i, l] = 1.0
    for l in range(n_lanes):
        for i in range(4):
            if not (math.isfinite(CT[i, 0, l]) and math.isfinite(CT[i, 1, l]) and
                    math.isfinite(CT[i, order - 1, l]) and math.isfinite(CT[i, order, l])):
                F[F_OK, l] = 0.0
    # the step size (log and exp per lane)
    for l in range(n_lanes):
        if F[F_OK, l] == 0.0:
            continue
        sc = F[F_SC:F_SC + 4, l]
        scales(method, Y[l], (F[F_FLOOR, l], F[F_FLOOR + 1, l], F[F_FLOOR + 2, l],
                              F[F_FLOOR + 3, l]), sc)
        h = math.exp(log_step(CT[:, :, l], order, sc, F[F_LTR0, l], F[F_LTR1, l]))
        remaining = abs(F[F_SEND, l] - F[F_S, l])
        F[F_LAST, l] = 0.0
        if h >= remaining:
            h = remaining
            F[F_LAST, l] = 1.0
        elif h < F[F_HMIN, l] or not math.isfinite(h):
            F[F_OK, l] = 0.0
            continue
        F[F_HS, l] = F[F_DIR, l] * h
    # events: the no-root tests of advance on each event polynomial
    lane_powers(F, P2[1])
    for e in range(EW.shape[0]):
        quiet_event_by_lane(CT, WT, EW, e, F, P2)
        for l in range(n_lanes):
            if F[F_QF, l] == 0.0:
                F[F_OK, l] = 0.0
    # the state at the end of the step and the error estimate
    quiet_state_by_lane(CT, F, P2[1])
    for l in range(n_lanes):
        F[F_SN, l] = F[F_SEND, l] if F[F_LAST, l] != 0.0 else F[F_S, l] + F[F_HS, l]


@inline_kernel
def lane_results(m, N, F, Y, EVL, R):
    """``R[l]`` for the first ``m`` lanes (see :func:`propagate_lanes`) from their counts
    ``N``, floats ``F``, states ``Y`` and recorded events ``EVL``."""
    for l in range(m):
        R[l, R_STATUS] = N[N_ST, l]
        R[l, R_STEPS] = N[N_K, l]
        R[l, R_S] = F[F_S, l]
        for i in range(4):
            R[l, R_Q0 + i] = Y[l, i]
        R[l, R_ERR] = F[F_ERR, l]
        R[l, R_EVENT] = EVL[l, N[N_NEV, l] - 1, 0] if N[N_NEV, l] > 0 else -1.0


@inline_kernel
def start_lanes(m, JL, F, N):
    """The lanes' start from their jobs ``JL[l]`` (:func:`~gravturn.series.job.job_settings`):
    independent variable, end, direction, collapse threshold, tolerance roots, error floors;
    lanes ``m..`` (padding) and lanes with nothing to fly are done from the start."""
    for l in range(F.shape[1]):
        st = job_settings(JL[l])
        F[F_S, l] = st.s0
        F[F_SEND, l] = st.s_end
        F[F_DIR, l] = st.direction
        F[F_HMIN, l] = st.h_min
        F[F_LTR0, l] = st.log_tol_root_0
        F[F_LTR1, l] = st.log_tol_root_1
        for i in range(4):
            F[F_FLOOR + i, l] = st.floors[i]
        F[F_ERR, l] = 0.0
        N[N_ST, l] = DONE if (l >= m or st.span == 0.0) else RUNNING
        N[N_K, l] = 0
        N[N_NEV, l] = 0


@inline_kernel
def lane_inputs(PL, EL, PT, EW):
    """The lanes' parameters ``PT[j, l] = PL[l, j]`` and event tables ``EW[e, j, l] =
    EL[l, e, j]`` lane-minor (the lane kernel loads whole vectors); returns False if an event
    has no polynomial form (sampled at every step: no step is quiet)."""
    quiet = True
    for l in range(PL.shape[0]):
        for j in range(PL.shape[1]):
            PT[j, l] = PL[l, j]
        for e in range(EL.shape[1]):
            for j in range(EL.shape[2]):
                EW[e, j, l] = EL[l, e, j]
            if EL[l, e, E_POLY] == 0.0:
                quiet = False
    return quiet


@inline_kernel
def any_running(N, JL):
    """True while a lane flies; a lane that has spent its own step budget (its job ``JL[l]``:
    the lanes of a chain of arcs have each their own) ends ``MAX_STEPS``."""
    running = False
    for l in range(N.shape[1]):
        if N[N_ST, l] == RUNNING:
            if N[N_K, l] >= JL[l, J_MAX_STEPS]:
                N[N_ST, l] = MAX_STEPS
            else:
                running = True
    return running


@inline_kernel
def take_quiet(l, F, N, Y):
    """Lane ``l`` takes its quiet step (:func:`quiet_steps`): its end, state, summed error
    (segment by segment, :func:`~gravturn.series.stepping.summed_error`'s order) and count."""
    F[F_S, l] = F[F_SN, l]
    for i in range(4):
        Y[l, i] = F[F_YN + i, l]
    F[F_ERR, l] += F[F_EN, l]
    N[N_K, l] += 1
    if F[F_LAST, l] != 0.0:
        N[N_ST, l] = DONE


@inline_kernel
def lane_copy(CT, WT, l, C, W):
    """Lane ``l``'s coefficients as the scalar step's ``C`` (rows 0..3; advance writes row 4)
    and ``W``."""
    for i in range(4):
        for n in range(CT.shape[1]):
            C[i, n] = CT[i, n, l]
    for i in range(WT.shape[0]):
        for n in range(WT.shape[1]):
            W[i, n] = WT[i, n, l]


@kernel
def propagate_lanes(spec, YS, m, PL, JL, EL, R):
    """:func:`~gravturn.series.stepping.propagate` for the first ``m`` of the ``LANES`` initial
    states ``YS[l]`` (the method's variables), lane ``l`` with its parameter vector ``PL[l]``,
    job ``JL[l]`` and event table ``EL[l]`` (the same order and event types on every lane;
    each its own start, end and step budget), in lock step: each iteration computes the
    coefficients of all lanes at once (the lane kernel, or lane by lane the scalar kernel if
    its address is 0), then the quiet
    steps of all lanes side by side (:func:`quiet_steps`) and any other with
    :func:`~gravturn.series.stepping.advance`, the step of ``propagate``, so that every lane
    takes the very steps of a one-at-a-time run.  A lane that has ended is carried along (its
    coefficients are computed and ignored); lanes ``m..LANES-1`` are padding (copies of a
    real lane).  ``spec``: the kernels' addresses and the method code (``K_*`` of
    :mod:`gravturn.layout`).

    ``R[l]`` receives (status, number of segments, independent variable reached, the state
    reached (4 columns), summed error estimate, index of the last recorded event or -1); the
    status is ``REDO`` for a lane that recorded more than 8 events (only non-terminal events
    are recorded without ending the flight): the caller runs it with ``propagate``.
    """
    kernel, lane_kernel, method = spec[K_KERNEL], spec[K_LANE_KERNEL], spec[K_METHOD]
    n_lanes = YS.shape[0]
    order = job_settings(JL[0]).order
    F = np.empty((F_ROWS, n_lanes))
    N = np.empty((3, n_lanes), np.int64)
    start_lanes(m, JL, F, N)
    PT = np.empty((PL.shape[1], n_lanes))
    EW = np.empty((EL.shape[1], EL.shape[2], n_lanes))
    quiet = lane_inputs(PL, EL, PT, EW)
    # coefficients lane-minor (CT[i, n, l]: the lane kernel stores whole vectors), and one
    # lane's copy for the scalar step
    CT = np.empty((5, order + 1, n_lanes))
    WT = np.empty((NWORK, order + 1, n_lanes))
    C = np.empty((5, order + 1))
    W = np.empty((NWORK, order + 1))
    P2 = np.empty((2, order + 1, n_lanes))
    SCR = scratch(order, 4)
    Y = YS.copy()
    EVL = np.empty((n_lanes, 8, 2))  # recorded events of each lane (see REDO)
    while any_running(N, JL):
        if lane_kernel != 0:
            call_lane_coefficients(lane_kernel, F[F_S], Y, order, PT, CT, WT)
        else:
            coefficients_by_lane(kernel, F[F_S], Y, order, PL, CT, WT)
        if quiet:
            quiet_steps(method, Y, CT, WT, EW, N, F, P2)
        for l in range(n_lanes):
            if N[N_ST, l] != RUNNING:
                continue
            # (a quiet last step -- the arc's or its budget's -- with an event perhaps zero to
            # rounding at its end: advance decides, as it decides for simulate)
            last = F[F_LAST, l] != 0.0 or N[N_K, l] + 1 >= JL[l, J_MAX_STEPS]
            if quiet and F[F_OK, l] != 0.0 and not (last and
                                                    near_zero_at_end(CT, WT, EW, F, l, P2[1])):
                take_quiet(l, F, N, Y)
                continue
            lane_copy(CT, WT, l, C, W)
            for i in range(4):
                SCR[SCR_Y, i] = Y[l, i]
            code, s_l, n_ev = advance(StepAt(method, F[F_S, l], N[N_NEV, l], N[N_K, l]), C, W,
                                      PL[l], EL[l], EVL[l], job_settings(JL[l]), SCR)
            for i in range(4):
                Y[l, i] = SCR[SCR_Y, i]
            F[F_S, l] = s_l
            N[N_NEV, l] = n_ev
            if code == FULL:
                # more recorded events than a lane keeps: the caller runs it alone
                N[N_ST, l] = REDO
            elif code == NONFINITE or code == COLLAPSE:
                N[N_ST, l] = code
            else:
                F[F_ERR, l] += C[4, 2]  # summed_error's order: segment by segment
                N[N_K, l] += 1
                if code >= 0:
                    N[N_ST, l] = code
    lane_results(m, N, F, Y, EVL, R)
