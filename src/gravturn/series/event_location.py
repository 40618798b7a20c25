"""Events on a step's polynomial: the event types and the columns of the event table, the linear
form of an event in a method's variables (:func:`linearize_events`), the event functions, the
proofs that a step holds no root, the crossing rules and the location of a zero by bisection."""

from __future__ import annotations


import numpy as np

from .._jit import inline_kernel, kernel
from .._jit import kmath as math
from ..layout import (DIR_GROUND, E_A0, E_A1, E_A2, E_A3, E_AW, E_C, E_DIR, E_LEVEL, E_POLY,
                      E_TERM, E_TYPE, EV_ALTITUDE, EV_COLUMNS, EV_PATH_ANGLE, EV_RAIL_DISTANCE,
                      EV_SPEED, EV_SPEED_SIGN, EV_VERTICAL_SPEED, I_ELL, I_RCOS, I_RSIN, I_RX, I_RZ,
                      I_VSTAR, I_Z0)
from .arithmetic import horner
from .event_functions import linear_form
from .job import METHOD_III, RAIL

__all__ = ["EV_ALTITUDE", "EV_VERTICAL_SPEED", "EV_PATH_ANGLE", "EV_SPEED_SIGN", "EV_SPEED",
           "EV_RAIL_DISTANCE", "E_TYPE", "E_LEVEL", "E_DIR", "E_TERM", "E_A0", "E_A1", "E_A2",
           "E_A3", "E_AW", "E_C", "E_POLY", "EV_COLUMNS", "DIR_GROUND", "START_ZERO_ULPS",
           "zero_at_end", "term_scale", "linearize_events", "event_value", "no_root",
           "no_root_hp", "accept", "crossed", "start_scale", "locate", "put_event", "linear_event",
           "moves_away"]

#: An event function within this many rounding units of its terms of zero at the start of an arc
#: holds there (no crossing), and at the end of an arc's last step is zero there (reached).
START_ZERO_ULPS = 64.0


def linearize_events(table: np.ndarray, method: int, prm: np.ndarray) -> np.ndarray:
    """Extend an event table (type, level, direction, terminal) with the linear form of each
    event in ``method``'s variables (see :data:`E_POLY`); events without one are sampled.

    In the physical variables (method III, the rail, the start from rest) the form is the
    affine event function's own (:func:`~.event_functions.linear_form` of the one
    definition, :data:`~.event_functions.FUNCTIONS`; on the rail
    :data:`~.event_functions.ON_RAIL`); in methods I and II, whose state holds eta or xi and
    their derivatives, a function of the same sign written in those variables; the speed's
    sign is the speed series' (the workspace's row 2)."""
    n = table.shape[0]
    out = np.zeros((n, EV_COLUMNS))
    out[:, :4] = table[:, :4]
    rail = (prm[I_RCOS], prm[I_RSIN], prm[I_RX], prm[I_RZ])
    for e in range(n):
        t, lv = int(table[e, 0]), table[e, 1]
        a = out[e, E_A0:E_C + 1]  # a0..a3, aw, c (a view)
        poly = True
        if t == EV_SPEED_SIGN:
            a[4] = 1.0
        elif method >= METHOD_III or t == EV_RAIL_DISTANCE:
            form = linear_form(t, lv, rail, on_rail=method == RAIL)
            if form is None:
                poly = False
            else:
                a[:4], a[5] = form[:4], form[4]
        elif t == EV_ALTITUDE:  # eta = exp((z - z0)/ell) (method I), xi its inverse (II)
            if method == 1:
                a[1], a[5] = 1.0, -math.exp((lv - prm[I_Z0]) / prm[I_ELL])
            else:
                a[1], a[5] = -1.0, math.exp(-(lv - prm[I_Z0]) / prm[I_ELL])
        elif t == EV_VERTICAL_SPEED:  # w - level has the sign of y1' - (level/v*) y1 (y1 > 0)
            a[3], a[1] = 1.0, -lv / prm[I_VSTAR]
        else:
            poly = False
        out[e, E_POLY] = 1.0 if poly else 0.0
    return out


@kernel
def event_value(etype, level, method, C, W, order, h, prm):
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
def no_root(g, order, h):
    """True if ``sum g_n s^n`` cannot vanish for |s| <= |h|: |g_0| > sum_{n>=1} |g_n| |h|^n."""
    bound = 0.0
    hp = 1.0
    ah = abs(h)
    for n in range(1, order + 1):
        hp *= ah
        bound += abs(g[n]) * hp
    return abs(g[0]) > bound


@inline_kernel
def no_root_hp(g, order, hp):
    """:func:`no_root` with the powers ``hp[n] = h^n`` precomputed for the step."""
    bound = 0.0
    for n in range(1, order + 1):
        bound += abs(g[n] * hp[n])
    return abs(g[0]) > bound


@kernel
def accept(etype, level, method, C, order, h, prm):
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


@kernel
def crossed(g_a, g_b, direction, first):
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
def start_scale(efn, C, W, prm, ev, e):
    """The size of the terms of event function ``e`` (``efn``: see :func:`locate`) at local
    step 0 (its rounding scale): a value within :data:`START_ZERO_ULPS` rounding units of it is
    a zero (:func:`term_scale` there)."""
    return term_scale(efn, C, W, 0.0, prm, ev, e)


@inline_kernel
def zero_at_end(efn, C, W, gpoly, hs, prm, ev, e):
    """Whether event function ``e`` (``efn``: see :func:`locate`; ``gpoly`` its polynomial
    about the step's start if it has one) is zero to rounding at the end ``hs`` of the step
    with coefficients ``C``, ``W``: within :data:`START_ZERO_ULPS` rounding units of the size
    of its terms there (:func:`term_scale`) -- the arc's last step, where such a value is taken
    as zero as it is at a start (docs/theory.md, "Events at the start")."""
    etype, level, method, poly = efn
    order = C.shape[1] - 1
    g = horner(gpoly, order, hs) if poly else event_value(etype, level, method, C, W, order, hs,
                                                          prm)
    return abs(g) <= START_ZERO_ULPS * 2.220446049250313e-16 * term_scale(efn, C, W, hs, prm,
                                                                          ev, e)


@kernel
def term_scale(efn, C, W, hs, prm, ev, e):
    """The size of the terms of event function ``e`` (``efn``: see :func:`locate`) at local
    step ``hs`` of the segment ``C``, ``W`` (the state and the speed series evaluated there).
    A path angle's function ``v sin(gamma - level)`` is scaled by ``|u| + |w|`` (cos and sin
    of the level are rounded: at 90 deg the cosine is 6e-17, not 0)."""
    etype, level, method, poly = efn
    order = C.shape[1] - 1
    if poly and etype != EV_PATH_ANGLE:
        sc = abs(ev[e, E_C])
        for i in range(4):
            if ev[e, E_A0 + i] != 0.0:
                sc += abs(ev[e, E_A0 + i] * horner(C[i], order, hs))
        if ev[e, E_AW] != 0.0:
            sc += abs(ev[e, E_AW] * horner(W[2], order - 1, hs))
        return sc
    if etype == EV_PATH_ANGLE or etype == EV_SPEED:
        u = horner(C[2], order, hs)
        w = horner(C[3], order, hs)
        if method < 3:
            u, w = prm[I_VSTAR] * u, prm[I_VSTAR] * w / horner(C[1], order, hs)
        if etype == EV_SPEED:
            return math.sqrt(u * u + w * w) + abs(level)
        return abs(u) + abs(w)
    return 0.0


@inline_kernel
def illinois_bracket(g, order, lo, hi, f_lo):
    """Shrink the bracket ``[lo, hi]`` of a sign change of the polynomial ``g`` by the Illinois
    method (regula falsi that halves the value kept at a stale end: both ends move, the width
    falls superlinearly), to a few rounding units: ten evaluations or so where bisection takes
    fifty.  Returns ``(lo, hi, f_lo)``, still a bracket of the sign change (``lo`` on the side
    of ``f_lo``), which the bisection finishes to the last bit."""
    f_hi = horner(g, order, hi)
    if f_hi == 0.0 or (f_hi < 0.0) == (f_lo < 0.0):
        return lo, hi, f_lo  # (no strict sign change: the bisection decides)
    fa, fb = f_lo, f_hi
    side = 0
    for _ in range(40):
        if abs(hi - lo) <= 8.0 * 2.220446049250313e-16 * max(abs(lo), abs(hi)):
            break
        c = (lo * fb - hi * fa) / (fb - fa)
        if not (min(lo, hi) < c < max(lo, hi)):
            c = 0.5 * (lo + hi)
        fc = horner(g, order, c)
        if fc == 0.0:
            return c, c, 0.0
        if (fc < 0.0) == (fa < 0.0):
            lo, fa, f_lo = c, fc, fc
            if side == -1:
                fb *= 0.5
            side = -1
        else:
            hi, fb = c, fc
            if side == 1:
                fa *= 0.5
            side = 1
    return lo, hi, f_lo


@kernel
def locate(efn, C, W, g, order, prm, lo, hi):
    """Bisection for the zero of the event function ``efn = (etype, level, method, poly)``
    between local steps lo and hi: its polynomial ``g`` (a linearised event, ``poly``) or
    :func:`event_value`."""
    etype, level, method, poly = efn
    f_lo = horner(g, order, lo) if poly else event_value(etype, level, method, C, W, order, lo,
                                                         prm)
    if poly:
        lo, hi, f_lo = illinois_bracket(g, order, lo, hi, f_lo)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid == lo or mid == hi:
            break
        f_mid = horner(g, order, mid) if poly else event_value(etype, level, method, C, W,
                                                               order, mid, prm)
        if f_mid == 0.0:
            return mid
        if (f_mid < 0.0) == (f_lo < 0.0):
            lo = mid
            f_lo = f_mid
        else:
            hi = mid
    return hi


@inline_kernel
def put_event(EV, n_ev, e, s_e):
    """Append the event record ``(e, s_e)`` to the first ``n_ev`` rows of ``EV``; returns
    ``n_ev + 1``, or -1 (nothing written) when ``EV`` is full: the step loop grows the table
    and takes the step again (the step allocates nothing, :func:`~gravturn._jit.
    counted_free_kernel`)."""
    if n_ev == EV.shape[0]:
        return -1
    EV[n_ev, 0] = e
    EV[n_ev, 1] = s_e
    return n_ev + 1


@inline_kernel
def linear_event(ev, e, C, W, order, g):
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
def moves_away(g, order, hp, edir):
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
