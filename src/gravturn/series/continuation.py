"""Step-by-step continuation of the series solutions (any of methods I, II, III).

One series about the launch point converges only within a small radius (4.9 s for the seed vehicle
started at 50 m/s and 80 deg, against a 140 s burn), so every method is used piecewise: expand
about s_k, choose an order and a step from the tolerance, evaluate at s_k + h, repeat.

Order and step follow Jorba and Zou (2005): the order is ``p = ceil(-ln(tol)/2 + 1)``; the step is
the largest h for which the last two terms of every component are below the local tolerance,
``|c_{i,j}| h^j <= tol_loc * scale_i`` for ``j = p-1, p``, where ``scale_i = max(|y_i|, floor_i)``
is a per-component relative scale with an absolute floor of 1 m or 1 m/s (expressed in the
method's own variables).  The error estimate of a step is the size of its last retained term,
``max_i |c_{i,p}| h^p / scale_i``; the radius estimate is the root test on the last two
coefficients.  Dense output is the stored polynomial of each segment.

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

from .._jit import kernel
from . import liftoff, method1, method2, method3
from ..dynamics import I_ELL, I_RCOS, I_RSIN, I_RX, I_RZ, I_VSTAR, I_Z0
from .arithmetic import horner

__all__ = ["propagate", "order_for_tol", "DONE", "EVENT", "NONFINITE", "COLLAPSE", "MAX_STEPS",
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


@kernel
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


@kernel
def _crossed(g_a, g_b, direction, first):
    """True if the sign change from g_a to g_b is an event of the given direction.

    At the very start of a flight (``first``) a function that starts at exactly zero counts only
    if it then moves strictly to the event side (a launch from the ground that climbs is not an
    impact).
    """
    if direction <= 0.0 and ((g_a > 0.0 and g_b <= 0.0) or (first and g_a == 0.0 and g_b < 0.0)):
        return True
    if direction >= 0.0 and ((g_a < 0.0 and g_b >= 0.0) or (first and g_a == 0.0 and g_b > 0.0)):
        return True
    return False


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


@kernel
def propagate(method, y0, s0, s_end, prm, tol, order, max_steps, floors, ev_type, ev_level,
              ev_dir, ev_terminal, n_samples, first_arc):
    """Continue a series solution from ``s0`` to ``s_end`` (either direction).

    Parameters
    ----------
    method : int
        1, 2 or 3 (methods I, II, III).
    y0 : ndarray, shape (4,)
        Initial state in the method's variables.
    s0, s_end : float
        Independent variable at the start and the end (t, tau or mu).
    prm : ndarray
        Packed parameters.
    tol : float
        Requested tolerance (relative, with absolute floors).
    order : int
        Series order.
    max_steps : int
        Step budget.
    floors : ndarray, shape (4,)
        Absolute floors of the error scales, in the method's variables.
    ev_type, ev_level, ev_dir, ev_terminal : ndarray
        Events: type (EV_*), level (physical units, angles in rad), direction (+1 rising,
        -1 falling, 0 both) and whether the event ends the integration.
    n_samples : int
        Points per step at which the event functions are sampled before bisection.
    first_arc : bool
        True for the first arc of a flight (an event function starting at zero may fire at its
        first sample; on later arcs it was already seen at the end of the previous one).

    Returns
    -------
    status, n, S, H, ERR, RHO, COEF, y_end, s_reached, n_ev, EV_IDX, EV_S
        Status code (``EVENT`` when a terminal event ended it: the last recorded event), number
        of segments, and per segment its start, signed step, error estimate, radius estimate and
        coefficient block ``COEF[k] (4, order + 1)``; the final state and independent variable;
        the recorded events (index into the event arrays, independent variable).
    """
    direction = 1.0 if s_end >= s0 else -1.0
    span = abs(s_end - s0)
    cap = 64
    S = np.empty(cap)
    H = np.empty(cap)
    ERR = np.empty(cap)
    RHO = np.empty(cap)
    COEF = np.empty((cap, 4, order + 1))
    W = np.empty((NWORK, order + 1))
    scale = np.empty(4)
    y = y0.copy()
    y_new = np.empty(4)
    n_ev_types = ev_type.shape[0]
    ev_cap = 16
    EV_IDX = np.empty(ev_cap, np.int64)
    EV_S = np.empty(ev_cap)
    n_ev = 0
    s = s0
    k = 0
    status = DONE
    tol_loc = tol * LOCAL_FRACTION
    h_min = 1e-13 * span
    while True:
        if span == 0.0:
            break
        if k >= max_steps:
            status = MAX_STEPS
            break
        if k == cap:
            cap2 = 2 * cap
            S2 = np.empty(cap2)
            H2 = np.empty(cap2)
            E2 = np.empty(cap2)
            R2 = np.empty(cap2)
            C2 = np.empty((cap2, 4, order + 1))
            S2[:cap] = S
            H2[:cap] = H
            E2[:cap] = ERR
            R2[:cap] = RHO
            C2[:cap] = COEF
            S, H, ERR, RHO, COEF, cap = S2, H2, E2, R2, C2, cap2
        C = COEF[k]
        n_ev_before = n_ev
        _coefficients(method, s, y, order, prm, C, W)
        finite = True
        for i in range(4):
            for n in range(order + 1):
                if not math.isfinite(C[i, n]):
                    finite = False
        if not finite:
            status = NONFINITE
            break
        _scales(method, y, floors, scale)
        h = math.inf
        rho = math.inf
        for i in range(4):
            for j in range(order - 1, order + 1):
                a = abs(C[i, j])
                if a > 0.0:
                    r = (scale[i] / a) ** (1.0 / j)
                    if r < rho:
                        rho = r
                    hij = r * tol_loc ** (1.0 / j)
                    if hij < h:
                        h = hij
        remaining = abs(s_end - s)
        last = False
        if h >= remaining:
            h = remaining
            last = True
        elif h < h_min or not math.isfinite(h):
            status = COLLAPSE
            break
        hs = direction * h
        # events: sample every event function over the step, locate sign changes by bisection
        impact = False
        h_stop = hs
        i_stop = -1
        for e in range(n_ev_types):
            g_a = _event_value(ev_type[e], ev_level[e], method, C, W, order, 0.0, prm)
            a = 0.0
            for j in range(1, n_samples + 1):
                b = hs * j / n_samples
                if impact and abs(b) >= abs(h_stop):
                    b = h_stop  # sample up to the terminal event itself, then stop
                g_b = _event_value(ev_type[e], ev_level[e], method, C, W, order, b, prm)
                if _crossed(g_a, g_b, ev_dir[e], first_arc and k == 0 and j == 1):
                    he = _locate(ev_type[e], ev_level[e], method, C, W, order, prm, a, b)
                    if not _accept(ev_type[e], ev_level[e], method, C, order, he, prm):
                        g_a = g_b
                        a = b
                        continue
                    if ev_terminal[e]:
                        if not impact or abs(he) < abs(h_stop):
                            impact = True
                            h_stop = he
                            i_stop = e
                        break
                    if n_ev == ev_cap:
                        ev_cap2 = 2 * ev_cap
                        EI2 = np.empty(ev_cap2, np.int64)
                        ES2 = np.empty(ev_cap2)
                        EI2[:ev_cap] = EV_IDX
                        ES2[:ev_cap] = EV_S
                        EV_IDX, EV_S, ev_cap = EI2, ES2, ev_cap2
                    EV_IDX[n_ev] = e
                    EV_S[n_ev] = s + he
                    n_ev += 1
                g_a = g_b
                a = b
                if impact and b == h_stop:
                    break
        if impact:
            # drop recorded events beyond the terminal one (they belong to the same step)
            keep = 0
            for q in range(n_ev):
                if q < n_ev_before or direction * (EV_S[q] - (s + h_stop)) <= 0.0:
                    EV_IDX[keep] = EV_IDX[q]
                    EV_S[keep] = EV_S[q]
                    keep += 1
            n_ev = keep
            if n_ev == ev_cap:
                EI2 = np.empty(2 * ev_cap, np.int64)
                ES2 = np.empty(2 * ev_cap)
                EI2[:ev_cap] = EV_IDX
                ES2[:ev_cap] = EV_S
                EV_IDX, EV_S, ev_cap = EI2, ES2, 2 * ev_cap
            EV_IDX[n_ev] = i_stop
            EV_S[n_ev] = s + h_stop
            n_ev += 1
            hs = h_stop
        for i in range(4):
            y_new[i] = horner(C[i], order, hs)
        err = 0.0
        for i in range(4):
            e = abs(C[i, order]) * abs(hs) ** order / scale[i]
            if e > err:
                err = e
        S[k] = s
        H[k] = hs
        ERR[k] = err
        RHO[k] = rho
        k += 1
        for i in range(4):
            y[i] = y_new[i]
        if impact:
            s = s + hs
            status = EVENT
            break
        if last:
            s = s_end
            break
        s = s + hs
    return status, k, S[:k].copy(), H[:k].copy(), ERR[:k].copy(), RHO[:k].copy(), \
        COEF[:k].copy(), y, s, n_ev, EV_IDX[:n_ev].copy(), EV_S[:n_ev].copy()
