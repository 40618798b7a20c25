"""One step of a series solution and the step loop :func:`propagate` of one trajectory (and
:func:`propagate_state`, the same loop for a state augmented with its sensitivities).

Order and step follow Jorba and Zou (2005): the order is ``p = ceil(-ln(tol)/2 + 1)``
(:func:`gravturn.series.job.order_for_tol`); the step is the largest h for which the last two
terms of every component are below the local tolerance, ``|c_{i,j}| h^j <= tol_loc * scale_i``
for ``j = p-1, p``, where ``scale_i = max(|y_i|, floor_i)`` is a per-component relative scale with
an absolute floor of 1 m or 1 m/s (expressed in the method's own variables).  The error estimate
of a step is the size of its last retained term, ``max_i |c_{i,p}| h^p / scale_i``.  Dense output
is the stored polynomial of each segment.  The events of a step are found on its polynomial
(:mod:`gravturn.series.event_location`).
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np

from .._jit import counted_free_kernel, inline_kernel, kernel
from .._jit import kmath as math
from ..layout import E_SWITCH, FULL, I_ATM, I_ELL, I_LAYER, I_VSTAR, I_X0, I_Z0, META_LAYER
from .arithmetic import horner
from .event_location import (E_DIR, E_LEVEL, E_POLY, E_TERM, E_TYPE, EV_PATH_ANGLE,
                             START_ZERO_ULPS, accept, crossed, event_value, linear_event, locate,
                             moves_away, no_root, no_root_hp, put_event, start_scale,
                             zero_at_end)
from .job import (COLLAPSE, DONE, EVENT, MAX_STEPS, METHOD_I, METHOD_III, NONFINITE, RAIL,
                  job_settings)
from .kernels import NWORK, call_coefficients
from .layer_switch import deflate, leave_layer, switch_layer

__all__ = ["StepAt", "EventStep", "SCR_Y", "SCR_SCALE", "SCR_YNEW", "SCR_GPOLY", "SCR_HP",
           "scratch", "scales", "powers", "polynomial_end", "error_of", "log_step", "step_events",
           "keep_to_stop", "advance", "grown", "step_loop", "propagate", "propagate_state",
           "summed_error", "burnout_physical"]


#: Where a step starts (:func:`advance`): the method code, the independent variable, the
#: number of events recorded so far and the step's index (numbers only: free to pass).
StepAt = namedtuple("StepAt", ("method", "s", "n_ev", "k"))
#: The step whose events :func:`step_events` finds: the method, its start, the events
#: recorded so far, whether it starts the arc, whether it starts the flight (or the free
#: flight after a lift-off: the ground's own rule), its signed size, and whether it ends the
#: arc.
EventStep = namedtuple("EventStep", ("method", "s", "n_ev", "start", "first", "hs", "end"))

# rows of the stepper's scratch (:func:`scratch`): the state, its error scales, the state at
# the step's end (the first nstate entries of each), an event polynomial, the powers of the step
SCR_Y, SCR_SCALE, SCR_YNEW, SCR_GPOLY, SCR_HP = range(5)


@inline_kernel
def scratch(order, nstate):
    """The stepper's scratch rows ``SCR_*`` for a series of ``order`` and ``nstate`` state rows
    (4, or more for an augmented system: the state and the end state need ``nstate`` entries)."""
    return np.empty((5, max(order + 1, nstate)))


@inline_kernel
def scales(method, y, floors, out):
    """Per-component error scales ``max(|y_i|, floor_i)`` in the method's variables."""
    if method >= 3:
        for i in range(4):
            out[i] = max(abs(y[i]), floors[i])
    else:
        # y = (chi|beta, eta|xi, chi'|beta', eta'|xi'); eta, xi > 0 are controlled relatively
        # (an absolute error in z/ell); the floor of eta'|xi' is 1 m/s in w = v* eta'/eta.
        out[0] = max(abs(y[0]), floors[0])
        out[1] = abs(y[1])
        out[2] = max(abs(y[2]), floors[2])
        out[3] = max(abs(y[3]), floors[3] * abs(y[1]))


@inline_kernel
def powers(hs, order, hp):
    """``hp[n] = hs^n`` for n = 0..order, by repeated multiplication (the signed step's
    powers)."""
    hp[0] = 1.0
    for n in range(1, order + 1):
        hp[n] = hp[n - 1] * hs


@inline_kernel
def polynomial_end(C, order, hp, y_new, nstate):
    """``y_new[i] = sum_n C[i, n] hp[n]`` for rows 0..nstate-1, summed from n = 0 up (the state
    at the end of a step whose powers are ``hp``)."""
    for i in range(nstate):
        acc = C[i, 0]
        for n in range(1, order + 1):
            acc += C[i, n] * hp[n]
        y_new[i] = acc


@inline_kernel
def error_of(C, order, ahp, scale):
    """The error estimate of a step of size ``|h|^order = ahp``: the largest scaled last
    term, ``max_i |c_{i,order}| ahp / scale_i``."""
    err = 0.0
    for i in range(4):
        e_i = abs(C[i, order]) * ahp / scale[i]
        if e_i > err:
            err = e_i
    return err


@inline_kernel
def log_step(C, order, scale, log_tol_root_0, log_tol_root_1):
    """The logarithm of the step size of a segment with coefficients ``C`` (rows 0..3) and
    error scales ``scale`` (inf if its last two orders vanish): the largest h with
    ``|c_ij| h^j <= tol scale_i`` for j = order - 1, order, i.e. the minimum over j of
    ``log((tol / max_i |c_ij| / scale_i)^(1/j))``, taken on the logarithms (one exp per step).
    Shared by :func:`advance` and the quiet lane steps, so that both take the same steps."""
    lh = math.inf
    for j in range(order - 1, order + 1):
        amax = 0.0
        for i in range(4):
            a = abs(C[i, j]) / scale[i]
            if a > amax:
                amax = a
        if amax > 0.0:
            lj = math.log(amax) * (-1.0 / j) + (log_tol_root_1 if j == order - 1
                                                else log_tol_root_0)
            if lj < lh:
                lh = lj
    return lh


@inline_kernel
def step_events(q, C, W, prm, ev, EV, settings, SCR):
    """The events in the step ``q`` (:data:`EventStep`; at an arc's start a function zero to
    rounding holds, at its end it is reached); ``settings``: the job's; ``SCR``: the scratch
    rows (``SCR_HP``: the powers of ``hs``).  An event polynomial whose variation over the step
    is below its value, or moving away from the event's side, has no root in it; any other is
    sampled at ``n_samples`` points and a sign change located.  A recorded event is appended to
    ``EV``; the terminal one nearest the start ends the step.  Returns ``(i_stop, h_stop,
    n_ev)``: that event's index (-1: none), its local step, the records' count (-1: full)."""
    method, s, n_ev, start, first, hs, end = q
    gpoly, hp = SCR[SCR_GPOLY], SCR[SCR_HP]
    order, n_samples = settings.order, settings.n_samples
    impact = False
    h_stop = hs
    i_stop = -1
    for e in range(ev.shape[0]):
        etype = int(ev[e, E_TYPE])
        level = ev[e, E_LEVEL]
        edir = ev[e, E_DIR]
        poly = ev[e, E_POLY] != 0.0
        if method == RAIL and etype == EV_PATH_ANGLE:
            continue  # on a rail the path angle is the rail's: it holds or never happens
        if poly:
            linear_event(ev, e, C, W, order, gpoly)
        efn = (etype, level, method, poly)
        zero_end = False
        if end:  # (the arc's end: a value zero to rounding there is zero)
            zero_end = zero_at_end(efn, C, W, gpoly, hs, prm, ev, e)
        if poly and not zero_end:  # the proofs of no event: variation below |g(0)|, moving away
            if not impact:
                if no_root_hp(gpoly, order, hp) or moves_away(gpoly, order, hp, edir):
                    continue
            if impact and no_root(gpoly, order, h_stop):
                continue
        g_a = gpoly[0] if poly else event_value(etype, level, method, C, W, order, 0.0, prm)
        if ev[e, E_TERM] == E_SWITCH:  # (a layer's boundary at the start: layer_switch.deflate)
            if abs(g_a) <= START_ZERO_ULPS * 2.220446049250313e-16 * \
                    start_scale(efn, C, W, prm, ev, e):
                deflate(gpoly, order, 1.0 if hs > 0.0 else -1.0)
                g_a = gpoly[0]
        elif start and g_a != 0.0 and abs(g_a) <= START_ZERO_ULPS * 2.220446049250313e-16 * \
                start_scale(efn, C, W, prm, ev, e):
            g_a = 0.0  # zero to rounding at the start: it holds there (no crossing)
        a = 0.0
        b_zero = hs if zero_end else math.nan  # (the end's sample, where it is zero)
        for j in range(1, n_samples + 1):
            b = hs if j == n_samples else hs * j / n_samples  # (the end itself, any count)
            if impact and abs(b) >= abs(h_stop):
                b = h_stop  # sample up to the terminal event itself, then stop
            if poly:  # (inline, not a helper taking the arrays: their references counted)
                g_b = horner(gpoly, order, b)
            else:
                g_b = event_value(etype, level, method, C, W, order, b, prm)
            if b == b_zero:
                g_b = 0.0
            if crossed(g_a, g_b, edir, first and j == 1):
                # at the start of the flight the ground is hit where it is (see crossed)
                he = a if g_a == 0.0 else (b if b == b_zero else
                                           locate(efn, C, W, gpoly, order, prm, a, b))
                if not accept(etype, level, method, C, order, he, prm):
                    g_a = g_b
                    a = b
                    continue
                if ev[e, E_TERM] != 0.0:
                    if not impact or abs(he) < abs(h_stop):
                        impact = True
                        h_stop = he
                        i_stop = e
                    break
                n_ev = put_event(EV, n_ev, e, s + he)
                if n_ev < 0:
                    return i_stop, h_stop, n_ev
            g_a = g_b
            a = b
            if impact and b == h_stop:
                break
    return i_stop, h_stop, n_ev


@inline_kernel
def keep_to_stop(EV, n_ev_before, n_ev, i_stop, s_stop, direction):
    """The records of a step ended by terminal event ``i_stop`` at ``s_stop``: the events
    recorded in the step beyond it dropped (those of earlier steps, the first ``n_ev_before``,
    kept), the terminal event appended; returns the count of records (-1: ``EV`` is full)."""
    keep = 0
    for q in range(n_ev):
        if q < n_ev_before or direction * (EV[q, 1] - s_stop) <= 0.0:
            EV[keep, 0] = EV[q, 0]
            EV[keep, 1] = EV[q, 1]
            keep += 1
    return put_event(EV, keep, i_stop, s_stop)


@counted_free_kernel
def advance(at, C, W, prm, ev, EV, settings, SCR):
    """One step of :func:`propagate` from ``at`` (a :data:`StepAt`: the method, the start ``s``,
    the count of recorded events and the step's index ``k``), given the coefficients ``C``,
    ``W`` of the segment there (``C`` is row ``k`` of the segment blocks, ``nstate + 1`` rows:
    its last row, ``nstate``, receives the start, step and error) and the state
    ``SCR[SCR_Y, :nstate]``: the step size, the events in the step (:func:`step_events`), the
    state at its end (written to ``SCR[SCR_Y]``).  The step size, its error estimate and the
    events read the base rows 0..3 only; rows 4..nstate-1 of an augmented system (its
    sensitivities) ride on the steps of the state, and move with it to the step's end (or to
    the terminal event).
    :func:`propagate` and the lanes (:mod:`gravturn.series.lanes`) share it, so that both take
    the same steps to the bit.  ``settings``: the :class:`~gravturn.series.job.StepSettings` of
    the job; ``SCR``: the stepper's scratch rows (:func:`scratch`; one array, not several or a
    tuple of them: numba counts the references of each array passed).

    Returns ``(code, s, n_ev)``: ``code`` -1 to go on from the new ``s``, the status that
    ends the flight (``NONFINITE``, ``COLLAPSE``: the segment is not kept; ``DONE``,
    ``EVENT``: it is), or ``FULL``: ``EV`` has no room for the step's records, the caller
    grows it and takes the step again (nothing of the step is kept: the state, the segment's
    meta row and the records before ``n_ev`` are as they were); ``n_ev`` the count of recorded
    events in ``EV``.  Compiled without reference counting
    (:func:`~gravturn._jit.counted_free_kernel`): it allocates nothing and returns no array.
    """
    method, s, n_ev, k = at
    y, scale, y_new, hp = SCR[SCR_Y], SCR[SCR_SCALE], SCR[SCR_YNEW], SCR[SCR_HP]
    order = settings.order
    nstate = C.shape[0] - 1  # the segment's last row is its meta row
    # a non-finite value anywhere in the recurrence reaches the top orders; the state itself
    # is column 0
    for i in range(nstate):
        if not (math.isfinite(C[i, 0]) and math.isfinite(C[i, 1]) and
                math.isfinite(C[i, order - 1]) and math.isfinite(C[i, order])):
            return NONFINITE, s, n_ev
    scales(method, y, settings.floors, scale)
    h = math.exp(log_step(C, order, scale, settings.log_tol_root_0, settings.log_tol_root_1))
    remaining = abs(settings.s_end - s)
    last = False
    if h >= remaining:
        h = remaining
        last = True
    elif h < settings.h_min or not math.isfinite(h):
        return COLLAPSE, s, n_ev
    hs = settings.direction * h
    powers(hs, order, hp)
    n_ev_before = n_ev
    i_stop, h_stop, n_ev = step_events(
        # (the start holds a zero to rounding: a fresh arc's, and any arc's in the physical
        # variables -- methods I and II's are of the mass variables, whose window is wider than
        # the arc's before; the end: the arc's, or its budget's last step, the start from
        # rest's one step)
        EventStep(method, s, n_ev, k == 0 and (settings.first_arc or method >= METHOD_III),
                  settings.first_arc and k == 0, hs, last or k + 1 >= settings.max_steps), C, W,
        prm, ev, EV, settings, SCR)
    if n_ev < 0:
        return FULL, s, n_ev_before
    if i_stop >= 0:
        n_ev = keep_to_stop(EV, n_ev_before, n_ev, i_stop, s + h_stop, settings.direction)
        if n_ev < 0:
            return FULL, s, n_ev_before
        hs = h_stop
        for i in range(nstate):
            y_new[i] = horner(C[i], order, hs)
        ahp = abs(hs) ** order
    else:
        polynomial_end(C, order, hp, y_new, nstate)
        ahp = abs(hp[order])
    err = error_of(C, order, ahp, scale)
    C[nstate, 0] = s
    C[nstate, 1] = hs
    C[nstate, 2] = err
    for i in range(nstate):
        y[i] = y_new[i]
    if i_stop >= 0:
        return EVENT, s + hs, n_ev
    if last:
        return DONE, settings.s_end, n_ev
    return -1, s + hs, n_ev


@inline_kernel
def grown(EV):
    """The records ``EV`` in a table twice as long."""
    EV2 = np.empty((2 * EV.shape[0], 2))
    for q in range(EV.shape[0]):  # (a loop: a slice assignment compiles numba's shape messages)
        EV2[q, 0] = EV[q, 0]
        EV2[q, 1] = EV[q, 1]
    return EV2


@inline_kernel
def step_loop(kernel, method, y0, prm, job, ev):
    """The step loop of :func:`propagate` and :func:`propagate_state` (inlined into both):
    ``nstate = len(y0)`` state rows (4, or more for a system augmented with its variational
    equations), each segment a block of ``nstate + 1`` rows, its last the meta row.  Returns
    ``(status, n, BLOCK, s_reached, y, EV)`` (``y`` the state reached, a view of scratch)."""
    settings = job_settings(job)
    order = settings.order
    nstate = y0.shape[0]
    cap = 32
    # one block per segment: rows 0..nstate-1 the coefficients, row nstate (start, step, error)
    BLOCK = np.empty((cap, nstate + 1, order + 1))
    # the workspace: the speed series in row 2, an augmented system's output rows after it
    W = np.empty((max(NWORK, nstate), order + 1))
    SCR = scratch(order, nstate)
    y = SCR[SCR_Y]
    for i in range(nstate):
        y[i] = y0[i]
    EV = np.empty((8, 2))
    n_ev = 0
    s = settings.s0
    k = 0
    status = DONE
    while True:
        if settings.span == 0.0:
            break
        if k >= settings.max_steps:
            status = MAX_STEPS
            break
        if k == cap:
            B2 = np.empty((2 * cap, nstate + 1, order + 1))
            for q in range(cap):  # (a loop: a slice assignment compiles numba's shape messages)
                for i in range(nstate + 1):
                    for n in range(order + 1):
                        B2[q, i, n] = BLOCK[q, i, n]
            BLOCK, cap = B2, 2 * cap
        C = BLOCK[k]
        call_coefficients(kernel, s, y, order, prm, C, W)
        if prm[I_ATM] == 2.0 and leave_layer(prm, ev, C, settings.direction):
            call_coefficients(kernel, s, y, order, prm, C, W)  # (in the layer it moves into)
        C[nstate, META_LAYER] = prm[I_LAYER]  # (the layer the segment flies: tangents.py)
        # (int64 counts: numba would otherwise compile advance once more for literal zeros)
        code, s, n_ev = advance(StepAt(method, s, np.int64(n_ev), np.int64(k)), C, W, prm, ev,
                                EV, settings, SCR)
        while code == FULL:  # (the step again, with room for its records)
            EV = grown(EV)
            code, s, n_ev = advance(StepAt(method, s, np.int64(n_ev), np.int64(k)), C, W, prm,
                                    ev, EV, settings, SCR)
        if code == NONFINITE or code == COLLAPSE:
            status = code
            break
        k += 1
        if code == EVENT and ev[int(EV[n_ev - 1, 0]), E_TERM] == E_SWITCH:
            # a boundary of the standard atmosphere's layers: the next layer, no stop
            n_ev -= 1
            switch_layer(prm, ev, int(EV[n_ev, 0]))
            if s != settings.s_end:
                continue
            code = DONE
        if code >= 0:
            status = code
            break
    return status, k, BLOCK[:k], s, y[:nstate], EV[:n_ev]


@kernel
def propagate(kernel, method, y0, prm, job, ev):
    """Continue a series solution from ``s0`` to ``s_end`` (either direction).

    Parameters
    ----------
    kernel : int
        The address of the coefficient kernel of the method at the job's order
        (:func:`gravturn.series.kernels.kernel_address`).
    method : int
        1, 2 or 3 (methods I, II, III), 4 (rail), 5 (start from rest).
    y0 : ndarray, shape (4,)
        Initial state in the method's variables.
    prm : ndarray
        Packed parameters (:mod:`gravturn.dynamics`).
    job : ndarray, shape (JOB_SIZE,)
        (:func:`~gravturn.series.job.make_job`) ``s0, s_end`` (independent variable at the
        start and the end: local t, tau or mu), ``tol`` (relative, with absolute floors), the
        series ``order``, the step budget, the number of event samples per step, whether this
        arc starts a new state (the flight, or the free flight after a kick or a rail release:
        the ground is hit at once where the flight starts on it and moves below it,
        :data:`~gravturn.series.event_location.DIR_GROUND`; at any arc's start an event
        function zero to rounding holds there and is no crossing, at its end it is reached),
        and the 4 absolute floors of the error scales.
    ev : ndarray, shape (n_events, EV_COLUMNS)
        Events: type (EV_*), level (physical units, angles in rad), direction (+1 rising,
        -1 falling, 0 both, ``DIR_GROUND`` the ground), terminal (1) or recorded (0), and the
        linear form of the event function
        (:func:`~gravturn.series.event_location.linearize_events`).

    Returns
    -------
    status, n, BLOCK, s_reached, y0, y1, y2, y3, EV
        Status code (``EVENT`` when a terminal event ended it: the last recorded event); number
        of segments; ``BLOCK[k]`` (5, order + 1): rows 0..3 the coefficients of the segment, row
        4 starting with (start, signed step, error estimate); the independent
        variable and the state reached; the recorded events ``EV[q] = (event index, s)``.
        (Few returned arrays: numba boxes each one at a cost of ~0.3 us.)
    """
    status, k, BLOCK, s, y, EV = step_loop(kernel, method, y0, prm, job, ev)
    return status, k, BLOCK, s, y[0], y[1], y[2], y[3], EV


@kernel
def propagate_state(kernel, method, y0, prm, job, ev):
    """:func:`propagate` of a state of any number of rows ``nstate = len(y0)``: a system
    augmented with its variational equations (the kernel of
    :func:`gravturn.series.kernels.variational_kernel_address`), whose rows 0..3 are the
    state and whose other rows ride on its steps (:func:`advance`).

    Returns
    -------
    status, n, BLOCK, s_reached, y, EV
        As :func:`propagate`, with ``BLOCK[k]`` of ``nstate + 1`` rows (the last the meta row:
        start, signed step, error estimate) and ``y`` the whole state reached (``nstate``).
    """
    status, k, BLOCK, s, y, EV = step_loop(kernel, method, y0, prm, job, ev)
    return status, k, BLOCK, s, y.copy(), EV


@kernel
def summed_error(BLOCK, n):
    """Sum of the error estimates of the first ``n`` segments, left to right (no fast math);
    a segment's meta row is its last (row 4 of a plain state, ``nstate`` of an augmented
    one)."""
    meta = BLOCK.shape[1] - 1
    err = 0.0
    for k in range(n):
        err += BLOCK[k, meta, 2]
    return err


@kernel
def burnout_physical(method, q0, q1, q2, q3, prm):
    """The burn-out state in physical variables, with the operations (and their order) of the
    single-trajectory path of :func:`gravturn.simulate`.  A kernel of its own, compiled without
    fast-math flags, so that a fast-math caller cannot contract or reorder it."""
    if method >= METHOD_III:  # physical variables (method III, the rail, the start from rest)
        return q0, q1, q2, q3
    ell = prm[I_ELL]
    vs = prm[I_VSTAR]
    x = prm[I_X0] + ell * q0
    if method == METHOD_I:
        z = prm[I_Z0] + ell * math.log(q1)
        u = vs * q2
    else:
        z = prm[I_Z0] + (-ell) * math.log(q1)
        u = -vs * q2
    return x, z, u, vs * q3 / q1
