"""Step-by-step continuation of the series solutions (any of methods I, II, III).

One series about the launch point converges only within a small radius (4.9 s for the seed vehicle
started at 50 m/s and 80 deg, against a 140 s burn), so every method is used piecewise: expand
about s_k, choose an order and a step from the tolerance, evaluate at s_k + h, repeat.

Order and step follow Jorba and Zou (2005): the order is ``p = ceil(-ln(tol)/2 + 1)``; the step is
the largest h for which the last two terms of every component are below the local tolerance,
``|c_{i,j}| h^j <= tol_loc * scale_i`` for ``j = p-1, p``, where ``scale_i = max(|y_i|, floor_i)``
is a per-component relative scale with an absolute floor of 1 m or 1 m/s (expressed in the
method's own variables).  The error estimate of a step is the size of its last retained term,
``max_i |c_{i,p}| h^p / scale_i``.  Radius estimates of the segments are made from the stored
coefficients when asked for (:mod:`gravturn.series.radius`).  Dense output is the stored
polynomial of each segment.

Events (ground impact, speed zero, apogee, altitude and flight-path-angle crossings) are sign
changes of event functions evaluated on each step's polynomial: sampled at ``n_samples`` points
and located by bisection to rounding, terminal or recorded.

Statuses returned by :func:`propagate` (mapped to :class:`gravturn.Status` by the caller):
``DONE`` reached ``s_end``; ``EVENT`` a terminal event ended it; ``NONFINITE`` a coefficient was
not finite (e.g. speed zero); ``COLLAPSE`` the step fell below ``1e-13`` of the span;
``MAX_STEPS`` the step budget was spent.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import inline_kernel, kernel
from . import liftoff, method1, method2, method3
from ..dynamics import I_ELL, I_RCOS, I_RSIN, I_RX, I_RZ, I_VSTAR, I_X0, I_Z0
from .arithmetic import horner
from .variables import time_of, to_physical, to_series

__all__ = ["propagate", "propagate_batch", "burnout_physical", "summed_error", "cos_sin_deg", "B_STATUS", "B_STEPS", "B_S", "B_X", "B_ERR", "B_T", "B_EVENT", "B_COLUMNS", "order_for_tol", "make_job", "DONE", "EVENT", "NONFINITE", "COLLAPSE", "MAX_STEPS",
           "METHOD_I", "METHOD_II", "METHOD_III", "RAIL", "REST", "NWORK", "EV_ALTITUDE",
           "EV_VERTICAL_SPEED", "EV_PATH_ANGLE", "EV_SPEED_SIGN", "EV_SPEED", "EV_RAIL_DISTANCE"]

DONE, EVENT, NONFINITE, COLLAPSE, MAX_STEPS = 0, 1, 2, 3, 4
METHOD_I, METHOD_II, METHOD_III, RAIL, REST = 1, 2, 3, 4, 5
NWORK = max(method1.NWORK, method2.NWORK, method3.NWORK, liftoff.NWORK_REST, liftoff.NWORK_RAIL)

# Local tolerance as a fraction of the requested one: the global error at burn-out is the sum of
# some tens of local errors, each smaller than its estimate (the last retained term bounds the
# neglected tail).  Calibrated so that the true burn-out error is close to, and not above, tol
# (see tests/test_error_estimate.py).
LOCAL_FRACTION = 1.0


def make_job(s0: float, s1: float, tol: float, order: int, max_steps: int, floors,
             n_samples: int = 8, first_arc: bool = True) -> np.ndarray:
    """The ``job`` vector of :func:`propagate`."""
    job = np.empty(JOB_SIZE)
    job[J_S0], job[J_S1], job[J_TOL], job[J_ORDER] = s0, s1, tol, order
    job[J_MAX_STEPS], job[J_SAMPLES], job[J_FIRST] = max_steps, n_samples, 1.0 if first_arc else 0.0
    job[J_FLOOR:J_FLOOR + 4] = floors
    return job


def order_for_tol(tol: float) -> int:
    """Taylor order for a tolerance, Jorba-Zou: ``ceil(-ln(tol)/2 + 1)``, at least 4."""
    return max(4, int(math.ceil(-math.log(tol) / 2.0 + 1.0)))


@kernel
def _coefficients(method, s, y, order, prm, C, W):
    if method == 3:
        method3.coefficients(s, y, order, prm, C, W)
    elif method == 1:
        method1.coefficients(s, y, order, prm, C, W)
    elif method == 2:
        method2.coefficients(s, y, order, prm, C, W)
    elif method == 4:
        liftoff.rail_coefficients(s, y, order, prm, C, W)
    else:
        liftoff.rest_coefficients(s, y, order, prm, C, W)


@inline_kernel
def _scales(method, y, floors, out):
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


# Event types (the value function whose sign change is the event)
EV_ALTITUDE, EV_VERTICAL_SPEED, EV_PATH_ANGLE, EV_SPEED_SIGN, EV_SPEED, EV_RAIL_DISTANCE = range(6)


@kernel
def _event_value(etype, level, method, C, W, order, h, prm):
    """Value at local step ``h`` of an event function (its zero is the event).

    EV_ALTITUDE: z - level (m).  EV_VERTICAL_SPEED: w - level (m/s).  EV_PATH_ANGLE:
    w cos(level) - u sin(level), zero where gamma = level (rad), positive above it.
    EV_SPEED_SIGN: the speed series (row 2 of the workspace, v times a positive factor), whose
    zero is where the speed vanishes and the model becomes singular.
    """
    if etype == EV_SPEED_SIGN:
        return horner(W[2], order - 1, h)
    y1 = horner(C[1], order, h)
    if etype == EV_RAIL_DISTANCE:
        return ((horner(C[0], order, h) - prm[I_RX]) * prm[I_RCOS]
                + (y1 - prm[I_RZ]) * prm[I_RSIN] - level)
    if etype == EV_ALTITUDE:
        if method >= 3:
            z = y1
        else:
            # eta or xi = 1 + d near the reference altitude: log1p keeps d's digits
            d = (C[1, 0] - 1.0) + h * horner(C[1, 1:], order - 1, h)
            z = prm[I_Z0] + (prm[I_ELL] if method == 1 else -prm[I_ELL]) * math.log1p(d)
        return z - level
    dy1 = horner(C[3], order, h)
    if method >= 3:
        u = horner(C[2], order, h)
        w = dy1
    else:
        u = prm[I_VSTAR] * horner(C[2], order, h)
        if method == 2:
            u = -u
        w = prm[I_VSTAR] * dy1 / y1
    if etype == EV_VERTICAL_SPEED:
        return w - level
    if etype == EV_SPEED:
        return math.sqrt(u * u + w * w) - level
    return w * math.cos(level) - u * math.sin(level)


@kernel
def _no_root(g, order, h):
    """True if ``sum g_n s^n`` cannot vanish for |s| <= |h|: |g_0| > sum_{n>=1} |g_n| |h|^n."""
    bound = 0.0
    hp = 1.0
    ah = abs(h)
    for n in range(1, order + 1):
        hp *= ah
        bound += abs(g[n]) * hp
    return abs(g[0]) > bound


@inline_kernel
def _no_root_hp(g, order, hp):
    """:func:`_no_root` with the powers ``hp[n] = h^n`` precomputed for the step."""
    bound = 0.0
    for n in range(1, order + 1):
        bound += abs(g[n] * hp[n])
    return abs(g[0]) > bound


@kernel
def _locate_poly(g, order, lo, hi):
    """Bisection for the zero of the polynomial ``g`` between local steps lo and hi."""
    f_lo = horner(g, order, lo)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid == lo or mid == hi:
            break
        f_mid = horner(g, order, mid)
        if f_mid == 0.0:
            return mid
        if (f_mid < 0.0) == (f_lo < 0.0):
            lo = mid
            f_lo = f_mid
        else:
            hi = mid
    return hi


@kernel
def _accept(etype, level, method, C, order, h, prm):
    """A path-angle zero is at gamma = level or at level + 180 deg; keep the first only."""
    if etype != EV_PATH_ANGLE:
        return True
    y1 = horner(C[1], order, h)
    if method >= 3:
        u = horner(C[2], order, h)
        w = horner(C[3], order, h)
    else:
        u = horner(C[2], order, h) * (1.0 if method == 1 else -1.0)
        w = horner(C[3], order, h) / y1
    return u * math.cos(level) + w * math.sin(level) > 0.0


#: Direction code of the ground event: falling (as -1), and a flight that starts exactly on the
#: ground and moves below it hits it at its start (the one zero at the start that counts).
DIR_GROUND = -2.0

#: An event function within this many rounding units of its terms of zero at the start of an arc
#: that starts a new state (the flight, or after a pitch-over kick or a rail release) holds there.
START_ZERO_ULPS = 64.0


@kernel
def _crossed(g_a, g_b, direction, first):
    """True if the change from g_a to g_b is an event of the given direction: a sign change, or
    reaching zero from a nonzero value.

    A function that is zero at a sample and then moves away is not a crossing (it crossed, or
    touched, at the sample before, or it held at the start of the arc, which is no crossing:
    docs/theory.md, "Events at the start").  The one exception is the ground (``direction``
    :data:`DIR_GROUND`): at the very start of a flight (``first``) a flight that starts on it
    and moves below it hits it there.
    """
    if direction <= 0.0 and g_a > 0.0 and g_b <= 0.0:
        return True
    if direction >= 0.0 and g_a < 0.0 and g_b >= 0.0:
        return True
    return first and direction < -1.5 and g_a == 0.0 and g_b < 0.0


@kernel
def _start_scale(etype, level, method, C, W, order, prm, ev, e, poly):
    """The size of the terms of event function ``e`` at local step 0 (its rounding scale): a
    value within :data:`START_ZERO_ULPS` rounding units of it is a zero.  A path angle's
    function ``v sin(gamma - level)`` is scaled by ``|u| + |w|`` (cos and sin of the level are
    rounded: at 90 deg the cosine is 6e-17, not 0)."""
    if poly and etype != EV_PATH_ANGLE:
        sc = abs(ev[e, E_C])
        for i in range(4):
            sc += abs(ev[e, E_A0 + i] * C[i, 0])
        return sc + abs(ev[e, E_AW] * W[2, 0])
    if etype == EV_PATH_ANGLE or etype == EV_SPEED:
        if method >= 3:
            u = C[2, 0]
            w = C[3, 0]
        else:
            u = prm[I_VSTAR] * C[2, 0]
            w = prm[I_VSTAR] * C[3, 0] / C[1, 0]
        if etype == EV_SPEED:
            return math.sqrt(u * u + w * w) + abs(level)
        return abs(u) + abs(w)
    return 0.0


@kernel
def _locate(etype, level, method, C, W, order, prm, lo, hi):
    """Bisection for the zero of an event function between local steps lo and hi."""
    f_lo = _event_value(etype, level, method, C, W, order, lo, prm)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid == lo or mid == hi:
            break
        f_mid = _event_value(etype, level, method, C, W, order, mid, prm)
        if f_mid == 0.0:
            return mid
        if (f_mid < 0.0) == (f_lo < 0.0):
            lo = mid
            f_lo = f_mid
        else:
            hi = mid
    return hi


# Columns of the event table given to :func:`propagate`: the event, and, for events whose
# function is a linear functional of the series rows (sign-equivalent to the event function),
# its weights on rows 0..3, on the speed row W[2] and a constant: g = sum a_i C[i] + aw W[2] + c.
E_TYPE, E_LEVEL, E_DIR, E_TERM, E_A0, E_A1, E_A2, E_A3, E_AW, E_C, E_POLY = range(11)
EV_COLUMNS = 11


def linearize_events(table: np.ndarray, method: int, prm: np.ndarray) -> np.ndarray:
    """Extend an event table (type, level, direction, terminal) with the linear form of each
    event in ``method``'s variables (see :data:`E_POLY`); events without one are sampled."""
    n = table.shape[0]
    out = np.zeros((n, EV_COLUMNS))
    out[:, :4] = table[:, :4]
    for e in range(n):
        t, lv = int(table[e, 0]), table[e, 1]
        a = out[e, E_A0:E_C + 1]  # a0..a3, aw, c (a view)
        poly = True
        if t == EV_SPEED_SIGN:
            a[4] = 1.0
        elif t == EV_ALTITUDE:
            if method >= 3:
                a[1], a[5] = 1.0, -lv
            elif method == 1:
                a[1], a[5] = 1.0, -math.exp((lv - prm[I_Z0]) / prm[I_ELL])
            else:
                a[1], a[5] = -1.0, math.exp(-(lv - prm[I_Z0]) / prm[I_ELL])
        elif t == EV_VERTICAL_SPEED:
            if method >= 3:
                a[3], a[5] = 1.0, -lv
            else:  # w - level has the sign of y1' - (level/v*) y1 (y1 = eta or xi > 0)
                a[3], a[1] = 1.0, -lv / prm[I_VSTAR]
        elif t == EV_RAIL_DISTANCE:
            a[0], a[1] = prm[I_RCOS], prm[I_RSIN]
            a[5] = -(prm[I_RCOS] * prm[I_RX] + prm[I_RSIN] * prm[I_RZ] + lv)
        elif t == EV_SPEED and method == 4:  # on the rail the speed is the velocity along it
            a[2], a[3], a[5] = prm[I_RCOS], prm[I_RSIN], -lv
        elif t == EV_PATH_ANGLE and method >= 3:
            a[2], a[3] = -math.sin(lv), math.cos(lv)
        else:
            poly = False
        out[e, E_POLY] = 1.0 if poly else 0.0
    return out


# Layout of the ``job`` vector of :func:`propagate` (few arguments: numba's dispatch cost grows
# with each array argument, and one trajectory takes only microseconds).
J_S0, J_S1, J_TOL, J_ORDER, J_MAX_STEPS, J_SAMPLES, J_FIRST, J_FLOOR = range(8)
JOB_SIZE = J_FLOOR + 4


@inline_kernel
def _record(EV, n_ev, e, s_e):
    """Append the event record ``(e, s_e)`` to the first ``n_ev`` rows of ``EV``, doubling it
    when full; returns ``(EV, n_ev + 1)``."""
    if n_ev == EV.shape[0]:
        EV2 = np.empty((2 * n_ev, 2))
        EV2[:n_ev] = EV
        EV = EV2
    EV[n_ev, 0] = e
    EV[n_ev, 1] = s_e
    return EV, n_ev + 1


@inline_kernel
def _powers(hs, order, hp):
    """``hp[n] = hs^n`` for n = 0..order, by repeated multiplication (the signed step's
    powers)."""
    hp[0] = 1.0
    for n in range(1, order + 1):
        hp[n] = hp[n - 1] * hs


@inline_kernel
def _linear_event(ev, e, C, W, order, g):
    """``g[0..order]``: the polynomial in the local step of event ``e`` of a linearised table
    (:func:`linearize_events`), the weights ``E_A0..E_A3`` on rows 0..3 of ``C``, ``E_AW`` on the
    speed row ``W[2]`` and the constant ``E_C``; rows with a zero weight skipped (most events
    read one row: z, w, the speed)."""
    for n in range(order + 1):
        g[n] = 0.0
    for i in range(4):
        a_i = ev[e, E_A0 + i]
        if a_i != 0.0:
            for n in range(order + 1):
                g[n] += a_i * C[i, n]
    aw = ev[e, E_AW]
    if aw != 0.0:
        for n in range(order):
            g[n] += aw * W[2, n]
    g[0] += ev[e, E_C]


@inline_kernel
def _moves_away(g, order, hp, edir):
    """True if the event polynomial ``g`` moves away from the side of an event of direction
    ``edir`` through the whole step whose powers are ``hp``: along the step (sigma in [0, 1],
    g = sum g_n hs^n sigma^n) the derivative is at least g_1 hs - sum_{n>=2} n |g_n hs^n|, so
    it keeps the sign of g_1 hs (a flight climbing away from the ground needs no sampling)."""
    d1 = g[1] * hp[1]
    dvar = 0.0
    for n in range(2, order + 1):
        dvar += n * abs(g[n] * hp[n])
    return (edir < 0.0 and g[0] >= 0.0 and d1 > dvar) or \
        (edir > 0.0 and g[0] <= 0.0 and -d1 > dvar)


@inline_kernel
def _polynomial_end(C, order, hp, y_new):
    """``y_new[i] = sum_n C[i, n] hp[n]`` for rows 0..3, summed from n = 0 up (the state at the
    end of a step whose powers are ``hp``)."""
    for i in range(4):
        acc = C[i, 0]
        for n in range(1, order + 1):
            acc += C[i, n] * hp[n]
        y_new[i] = acc


@inline_kernel
def _error_of(C, order, ahp, scale):
    """The error estimate of a step of size ``|h|^order = ahp``: the largest scaled last
    term, ``max_i |c_{i,order}| ahp / scale_i``."""
    err = 0.0
    for i in range(4):
        e_i = abs(C[i, order]) * ahp / scale[i]
        if e_i > err:
            err = e_i
    return err


@inline_kernel
def _log_step(C, order, scale, log_tol_root_0, log_tol_root_1):
    """The logarithm of the step size of a segment with coefficients ``C`` (rows 0..3) and
    error scales ``scale`` (inf if its last two orders vanish): the largest h with
    ``|c_ij| h^j <= tol scale_i`` for j = order - 1, order, i.e. the minimum over j of
    ``log((tol / max_i |c_ij| / scale_i)^(1/j))``, taken on the logarithms (one exp per step).
    Shared by :func:`_advance` and the quiet lane steps, so that both take the same steps."""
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
def _advance(method, s, y, C, W, order, prm, ev, EV, n_ev, k, first_arc, s_end, direction,
             log_tol_root_0, log_tol_root_1, h_min, n_samples, floors, scale, y_new, gpoly, hp):
    """One step of :func:`propagate` from ``s``, given the coefficients ``C``, ``W`` of the
    segment there (``C`` is row ``k`` of the segment blocks: its row 4 receives the start,
    step and error): the step size, the events in the step, the state at its end
    (written to ``y``).  :func:`propagate` and the SIMD-lane batch loop share it, so that both
    take the same steps to the bit.

    Returns ``(code, s, EV, n_ev)``: ``code`` -1 to go on from the new ``s``, or the status
    that ends the flight (``NONFINITE``, ``COLLAPSE``: the segment is not kept; ``DONE``,
    ``EVENT``: it is); ``EV``, ``n_ev`` the recorded events (``EV`` may have grown).
    """
    n_ev_before = n_ev
    n_ev_types = ev.shape[0]
    # a non-finite value anywhere in the recurrence reaches the top orders; the state itself
    # is column 0
    for i in range(4):
        if not (math.isfinite(C[i, 0]) and math.isfinite(C[i, 1]) and
                math.isfinite(C[i, order - 1]) and math.isfinite(C[i, order])):
            return NONFINITE, s, EV, n_ev
    _scales(method, y, floors, scale)
    h = math.exp(_log_step(C, order, scale, log_tol_root_0, log_tol_root_1))
    remaining = abs(s_end - s)
    last = False
    if h >= remaining:
        h = remaining
        last = True
    elif h < h_min or not math.isfinite(h):
        return COLLAPSE, s, EV, n_ev
    hs = direction * h
    _powers(hs, order, hp)
    # events: a polynomial whose variation over the step is below its value has no root in
    # it; otherwise sample the step and locate the sign change by bisection
    impact = False
    h_stop = hs
    i_stop = -1
    for e in range(n_ev_types):
        etype = int(ev[e, E_TYPE])
        level = ev[e, E_LEVEL]
        edir = ev[e, E_DIR]
        poly = ev[e, E_POLY] != 0.0
        if method == 4 and etype == EV_PATH_ANGLE:
            continue  # on a rail the path angle is the rail's: it holds or never happens
        if poly:
            # the event polynomial, then the proofs that the step holds no event
            _linear_event(ev, e, C, W, order, gpoly)
            if not impact:
                # its variation over the step is below |g(0)|, or it moves away from the
                # event's side
                if _no_root_hp(gpoly, order, hp) or _moves_away(gpoly, order, hp, edir):
                    continue
            if impact and _no_root(gpoly, order, h_stop):
                continue
        if poly:
            g_a = gpoly[0]
        else:
            g_a = _event_value(etype, level, method, C, W, order, 0.0, prm)
        start = first_arc and k == 0
        if start and g_a != 0.0 and abs(g_a) <= START_ZERO_ULPS * 2.220446049250313e-16 * \
                _start_scale(etype, level, method, C, W, order, prm, ev, e, poly):
            g_a = 0.0  # zero to rounding at the start: it holds there (no crossing)
        a = 0.0
        for j in range(1, n_samples + 1):
            b = hs * j / n_samples
            if impact and abs(b) >= abs(h_stop):
                b = h_stop  # sample up to the terminal event itself, then stop
            if poly:
                g_b = horner(gpoly, order, b)
            else:
                g_b = _event_value(etype, level, method, C, W, order, b, prm)
            if _crossed(g_a, g_b, edir, start and j == 1):
                if g_a == 0.0:
                    he = a  # the ground at the start of the flight (see _crossed)
                elif poly:
                    he = _locate_poly(gpoly, order, a, b)
                else:
                    he = _locate(etype, level, method, C, W, order, prm, a, b)
                if not _accept(etype, level, method, C, order, he, prm):
                    g_a = g_b
                    a = b
                    continue
                if ev[e, E_TERM] != 0.0:
                    if not impact or abs(he) < abs(h_stop):
                        impact = True
                        h_stop = he
                        i_stop = e
                    break
                EV, n_ev = _record(EV, n_ev, e, s + he)
            g_a = g_b
            a = b
            if impact and b == h_stop:
                break
    if impact:
        # drop recorded events beyond the terminal one (they belong to the same step)
        keep = 0
        for q in range(n_ev):
            if q < n_ev_before or direction * (EV[q, 1] - (s + h_stop)) <= 0.0:
                EV[keep, 0] = EV[q, 0]
                EV[keep, 1] = EV[q, 1]
                keep += 1
        EV, n_ev = _record(EV, keep, i_stop, s + h_stop)
        hs = h_stop
    if impact:
        for i in range(4):
            y_new[i] = horner(C[i], order, hs)
        ahp = abs(hs) ** order
    else:
        _polynomial_end(C, order, hp, y_new)
        ahp = abs(hp[order])
    err = _error_of(C, order, ahp, scale)
    C[4, 0] = s
    C[4, 1] = hs
    C[4, 2] = err
    for i in range(4):
        y[i] = y_new[i]
    if impact:
        return EVENT, s + hs, EV, n_ev
    if last:
        return DONE, s_end, EV, n_ev
    return -1, s + hs, EV, n_ev


@inline_kernel
def _job_settings(job):
    """The settings of :func:`propagate` and :func:`propagate_lanes` from a ``job`` vector:
    start and end, order, step budget, event samples, first-arc flag, error floors, direction,
    span, the logarithms of the tolerance roots of the step-size rule and the collapse
    threshold."""
    s0 = job[J_S0]
    s_end = job[J_S1]
    order = int(job[J_ORDER])
    tol_loc = job[J_TOL] * LOCAL_FRACTION
    span = abs(s_end - s0)
    return (s0, s_end, order, int(job[J_MAX_STEPS]), int(job[J_SAMPLES]), job[J_FIRST] != 0.0,
            job[J_FLOOR:J_FLOOR + 4], 1.0 if s_end >= s0 else -1.0, span,
            math.log(tol_loc) / order, math.log(tol_loc) / (order - 1), 1e-13 * span)


@kernel
def propagate(method, y0, prm, job, ev):
    """Continue a series solution from ``s0`` to ``s_end`` (either direction).

    Parameters
    ----------
    method : int
        1, 2 or 3 (methods I, II, III), 4 (rail), 5 (start from rest).
    y0 : ndarray, shape (4,)
        Initial state in the method's variables.
    prm : ndarray
        Packed parameters (:mod:`gravturn.dynamics`).
    job : ndarray, shape (JOB_SIZE,)
        ``s0, s_end`` (independent variable at the start and the end: local t, tau or mu),
        ``tol`` (relative, with absolute floors), the series ``order``, the step budget, the
        number of event samples per step, whether this arc starts a new state (the flight, or
        the free flight after a kick or a rail release: an event function zero to rounding at
        its start holds there and is no crossing, except the ground, :data:`DIR_GROUND`), and
        the 4 absolute floors of the error scales.
    ev : ndarray, shape (n_events, EV_COLUMNS)
        Events: type (EV_*), level (physical units, angles in rad), direction (+1 rising,
        -1 falling, 0 both, :data:`DIR_GROUND` the ground), terminal (1) or recorded (0), and
        the linear form of the event function (:func:`linearize_events`).

    Returns
    -------
    status, n, BLOCK, s_reached, y0, y1, y2, y3, EV
        Status code (``EVENT`` when a terminal event ended it: the last recorded event); number
        of segments; ``BLOCK[k]`` (5, order + 1): rows 0..3 the coefficients of the segment, row
        4 starting with (start, signed step, error estimate); the independent
        variable and the state reached; the recorded events ``EV[q] = (event index, s)``.
        (Few returned arrays: numba boxes each one at a cost of ~0.3 us.)
    """
    (s0, s_end, order, max_steps, n_samples, first_arc, floors, direction, span, log_tol_root_0,
     log_tol_root_1, h_min) = _job_settings(job)
    cap = 32
    # one block per segment: rows 0..3 the coefficients, row 4 (start, step, error)
    BLOCK = np.empty((cap, 5, order + 1))
    W = np.empty((NWORK, order + 1))
    scale = np.empty(4)
    y = y0.copy()
    y_new = np.empty(4)
    gpoly = np.empty(order + 1)
    hp = np.empty(order + 1)
    EV = np.empty((8, 2))
    n_ev = 0
    s = s0
    k = 0
    status = DONE
    while True:
        if span == 0.0:
            break
        if k >= max_steps:
            status = MAX_STEPS
            break
        if k == cap:
            B2 = np.empty((2 * cap, 5, order + 1))
            B2[:cap] = BLOCK
            BLOCK, cap = B2, 2 * cap
        C = BLOCK[k]
        _coefficients(method, s, y, order, prm, C, W)
        code, s, EV, n_ev = _advance(method, s, y, C, W, order, prm, ev, EV, n_ev, k, first_arc,
                                     s_end, direction, log_tol_root_0, log_tol_root_1, h_min,
                                     n_samples, floors, scale, y_new, gpoly, hp)
        if code == NONFINITE or code == COLLAPSE:
            status = code
            break
        k += 1
        if code >= 0:
            status = code
            break
    return status, k, BLOCK[:k], s, y[0], y[1], y[2], y[3], EV[:n_ev]


# Columns of the output of :func:`propagate_batch`.
B_STATUS, B_STEPS, B_S, B_X, B_Z, B_U, B_W, B_ERR, B_T, B_EVENT = range(10)
B_COLUMNS = 10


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
def burnout_physical(method, q0, q1, q2, q3, prm):
    """The burn-out state in physical variables, with the operations (and their order) of the
    single-trajectory path of :func:`gravturn.simulate`.  A kernel of its own, compiled without
    fast-math flags, so that a fast-math caller cannot contract or reorder it."""
    if method == METHOD_III:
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


@kernel
def summed_error(BLOCK, n):
    """Sum of the error estimates of the first ``n`` segments, left to right (no fast math)."""
    err = 0.0
    for k in range(n):
        err += BLOCK[k, 4, 2]
    return err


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


@kernel
def _coefficients_lanes(method, S, Y, order, prm, CT, WT):
    """The coefficients of every lane, one after the other, into the lane-minor arrays
    ``CT[i, n, l]``, ``WT[i, n, l]`` (the generated modules replace this by the SIMD kernel of
    :mod:`gravturn.series.simd`, which gives the same bits)."""
    C = np.empty((5, order + 1))
    W = np.empty((NWORK, order + 1))
    for l in range(S.shape[0]):
        _coefficients(method, S[l], Y[l], order, prm, C, W)
        for i in range(4):
            for n in range(order + 1):
                CT[i, n, l] = C[i, n]
        for i in range(NWORK):
            for n in range(order + 1):
                WT[i, n, l] = W[i, n]


@inline_kernel
def _quiet_event(CT, WT, HS, ev, e, order, g, hp, QF):
    """``QF[l]`` = 1.0 where event ``e`` (a polynomial one) is proven absent from lane ``l``'s
    step ``HS[l]`` by the tests of :func:`_advance` (:func:`_linear_event`,
    :func:`_no_root_hp`, :func:`_moves_away`), else 0.0 (``g``, ``hp``: scratch vectors of order + 1).  The
    generated modules use the SIMD form (:func:`gravturn.series.simd.quiet_intrinsics`), the
    same operations on all lanes at once."""
    for l in range(HS.shape[0]):
        _powers(HS[l], order, hp)
        _linear_event(ev, e, CT[:, :, l], WT[:, :, l], order, g)
        QF[l] = 1.0 if (_no_root_hp(g, order, hp) or
                        _moves_away(g, order, hp, ev[e, E_DIR])) else 0.0


@inline_kernel
def _quiet_state(CT, HS, SC, order, hp, YN, EN):
    """The state at the end of each lane's step ``HS[l]`` (``YN[:, l]``) and its error estimate
    (``EN[l]``) as :func:`_advance` makes them (:func:`_polynomial_end`, :func:`_error_of`;
    ``SC[:, l]``: the error scales, ``hp``: a scratch vector).  The generated modules use the
    SIMD form, the same operations on all lanes at once."""
    for l in range(HS.shape[0]):
        _powers(HS[l], order, hp)
        _polynomial_end(CT[:, :, l], order, hp, YN[:, l])
        EN[l] = _error_of(CT[:, :, l], order, abs(hp[order]), SC[:, l])


@inline_kernel
def _quiet_steps(method, S, Y, CT, WT, order, ev, ST, s_end, direction, log_tol_root_0,
                 log_tol_root_1, h_min, floors, SC, HS, g, hp, QF, YN, EN, SN, LAST, OK, sc):
    """The step of every running lane whose step is quiet -- finite coefficients, no collapse,
    every event proven absent from the step by the tests of :func:`_advance` (its polynomial's
    variation below its value, or moving away from the event's side) -- with the operations of
    :func:`_advance`, lane by lane in the same order, the lanes side by side
    (:func:`_quiet_event`, :func:`_quiet_state`: SIMD vectors in the generated modules).

    ``OK[l]`` says which lanes it took; for them ``SN[l]`` (the independent variable reached),
    ``YN[:, l]`` (the state there), ``EN[l]`` (the error estimate) and ``LAST[l]`` (the end
    was reached).  The other running lanes (an event to locate, a collapse, a non-finite
    value) are left to :func:`_advance` itself, which then repeats the same first operations;
    so are all lanes when the event table has an event without a polynomial form (it is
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
        _scales(method, Y[l], floors, sc)
        for i in range(4):
            SC[i, l] = sc[i]
        h = math.exp(_log_step(CT[:, :, l], order, sc, log_tol_root_0, log_tol_root_1))
        remaining = abs(s_end - S[l])
        LAST[l] = False
        if h >= remaining:
            h = remaining
            LAST[l] = True
        elif h < h_min or not math.isfinite(h):
            OK[l] = False
            continue
        HS[l] = direction * h
    # events: the no-root tests of _advance on each event polynomial
    for e in range(ev.shape[0]):
        _quiet_event(CT, WT, HS, ev, e, order, g, hp, QF)
        for l in range(n_lanes):
            if QF[l] == 0.0:
                OK[l] = False
    # the state at the end of the step and the error estimate
    _quiet_state(CT, HS, SC, order, hp, YN, EN)
    for l in range(n_lanes):
        SN[l] = s_end if LAST[l] else S[l] + HS[l]


@kernel
def propagate_lanes(method, YS, m, prm, job, ev, R):
    """:func:`propagate` for the first ``m`` of the ``LANES`` initial states ``YS[l]`` (the
    method's variables) with one parameter vector, job and event table, in lock step: each
    iteration computes the coefficients of all lanes at once, then the quiet steps of all lanes
    side by side (:func:`_quiet_steps`) and any other with :func:`_advance`, the step of
    :func:`propagate`, so that every lane takes the very steps of a one-at-a-time run.  A lane
    that has ended is carried along (its coefficients are computed and ignored); lanes
    ``m..LANES-1`` are padding.

    ``R[l]`` receives (status, number of segments, independent variable reached, the state
    reached (4 columns), summed error estimate, index of the last recorded event or -1); the
    status is ``REDO`` for a lane that recorded more than 8 events (only non-terminal events
    are recorded without ending the flight): the caller runs it with :func:`propagate`.
    """
    n_lanes = YS.shape[0]
    (s0, s_end, order, max_steps, n_samples, first_arc, floors, direction, span, log_tol_root_0,
     log_tol_root_1, h_min) = _job_settings(job)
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
        _coefficients_lanes(method, S, Y, order, prm, CT, WT)
        _quiet_steps(method, S, Y, CT, WT, order, ev, ST, s_end, direction, log_tol_root_0,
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
            for i in range(4):  # (row 4 is written by _advance)
                for n in range(order + 1):
                    C[i, n] = CT[i, n, l]
            for i in range(NWORK):
                for n in range(order + 1):
                    W[i, n] = WT[i, n, l]
            code, s_l, EV, n_ev = _advance(method, S[l], Y[l], C, W, order, prm, ev, EVL[l],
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
def _batch_row(method, prm, st, n, s_end, q0, q1, q2, q3, err, event, OUT, i, ys, ye):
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
    """:func:`propagate` for many initial states, to the end state only (the sweep kernel).

    Row ``i`` starts from the physical state ``X0[i] = (x, z, u, w)`` -- or, with ``polar``,
    ``(x, z, speed, gamma_deg)``, turned into ``u = speed cos(gamma)``, ``w = speed sin(gamma)``
    exactly as :meth:`gravturn.Launch.from_speed` does -- with the parameters ``PRM[g]``, job
    ``JOB[g]`` and linearised events ``EV[g]`` of its group ``g = GROUP[i]`` (trajectories that
    share a vehicle share a group).  ``OUT[i]`` receives (status, number of steps, independent
    variable reached, x, z, u, w, summed error estimate, time reached, index of the terminal
    event or -1): at burn-out the state converted as :func:`burnout_physical` does, after a
    terminal event as :func:`~gravturn.series.variables.to_physical` does -- the operations of
    the single-trajectory path of :func:`gravturn.simulate`, so that a sweep reproduces
    one-at-a-time runs exactly.  Consecutive rows of one group run ``LANES`` at a time in lock
    step (:func:`propagate_lanes`, the same steps as :func:`propagate`); a row alone in its run
    of a group goes through :func:`propagate` itself.  No Python object is touched: the loop
    runs without the GIL.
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
                _batch_row(method, prm, int(R[j, R_STATUS]), int(R[j, R_STEPS]), R[j, R_S],
                           R[j, R_Q0], R[j, R_Q0 + 1], R[j, R_Q0 + 2], R[j, R_Q0 + 3],
                           R[j, R_ERR], int(R[j, R_EVENT]), OUT, i + j, ys, ye)
                continue
            st, n, BLOCK, s_end, q0, q1, q2, q3, EVR = propagate(method, YS[j], prm, JOB[g],
                                                                 EV[g])
            event = int(EVR[EVR.shape[0] - 1, 0]) if EVR.shape[0] > 0 else -1
            _batch_row(method, prm, st, n, s_end, q0, q1, q2, q3, summed_error(BLOCK, n), event,
                       OUT, i + j, ys, ye)
        i += m
