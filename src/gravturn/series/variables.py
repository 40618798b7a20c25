"""Changes of variables between the physical state and each method's series variables.

=========  ====================  ==========================================================
method     independent variable  dependent variables ``y = (y0, y1, y0', y1')``
=========  ====================  ==========================================================
III        t - t_arc             (x, z, u, w)
I          tau = c (t - t0)/m0   (chi, eta, chi', eta'); chi = (x-x0)/ell, eta = exp((z-z0)/ell)
II         mu = 1 - tau          (beta, xi, beta', xi'); beta = chi, xi = exp(-(z-z0)/ell)
=========  ====================  ==========================================================

Codes 4 (rail) and 5 (start from rest) use the physical variables of method III.  Velocities (eqs 17c, 52, 53): method I ``u = v* chi'``, ``w = v* eta'/eta``; method II
``u = -v* beta'``, ``w = v* xi'/xi``.  Also the dense-output evaluation of stored segments.
"""

from __future__ import annotations


import numpy as np

from .._jit import kernel
from .._jit import kmath as math
from ..layout import I_C, I_ELL, I_M0, I_T0, I_VSTAR, I_X0, I_Z0
from .arithmetic import horner

__all__ = ["to_series", "to_physical", "time_of", "s_of", "evaluate", "floors"]


@kernel
def s_of(method, t, prm):
    """Independent variable of ``method`` at time ``t``."""
    if method >= 3:
        return t - prm[I_T0]  # local time of the arc (full precision at any epoch)
    tau = prm[I_C] * (t - prm[I_T0]) / prm[I_M0]
    if method == 1:
        return tau
    return 1.0 - tau


@kernel
def time_of(method, s, prm):
    """Time at the independent variable ``s`` of ``method``."""
    if method >= 3:
        return prm[I_T0] + s
    if method == 1:
        return prm[I_T0] + s * prm[I_M0] / prm[I_C]
    return prm[I_T0] + (1.0 - s) * prm[I_M0] / prm[I_C]


@kernel
def to_series(method, phys, prm, out):
    """Physical (x, z, u, w) to the method's (y0, y1, y0', y1'), written into ``out``."""
    if method >= 3:
        for i in range(4):
            out[i] = phys[i]
        return
    ell = prm[I_ELL]
    vs = prm[I_VSTAR]
    chi = (phys[0] - prm[I_X0]) / ell
    zeta = (phys[1] - prm[I_Z0]) / ell
    if method == 1:
        eta = math.exp(zeta)
        out[0] = chi
        out[1] = eta
        out[2] = phys[2] / vs
        out[3] = eta * phys[3] / vs
    else:
        xi = math.exp(-zeta)
        out[0] = chi
        out[1] = xi
        out[2] = -phys[2] / vs
        out[3] = xi * phys[3] / vs


@kernel
def to_physical(method, y, prm, out):
    """The method's (y0, y1, y0', y1') to physical (x, z, u, w), written into ``out``."""
    if method >= 3:
        for i in range(4):
            out[i] = y[i]
        return
    ell = prm[I_ELL]
    vs = prm[I_VSTAR]
    out[0] = prm[I_X0] + ell * y[0]
    if method == 1:
        out[1] = prm[I_Z0] + ell * math.log(y[1])
        out[2] = vs * y[2]
    else:
        out[1] = prm[I_Z0] - ell * math.log(y[1])
        out[2] = -vs * y[2]
    out[3] = vs * y[3] / y[1]


def floors(method: int, prm: np.ndarray) -> np.ndarray:
    """Absolute floors of the error scales (1 m, 1 m, 1 m/s, 1 m/s) in the method's variables:
    shape (4,) for one arc's packed parameters ``prm``, (k, 4) for k rows of them."""
    prm = np.asarray(prm)
    out = np.ones(prm.shape[:-1] + (4,))
    if method < 3:
        ell, vs = prm[..., I_ELL], prm[..., I_VSTAR]
        out[..., 0], out[..., 1], out[..., 2], out[..., 3] = 1.0 / ell, 0.0, 1.0 / vs, 1.0 / vs
    return out


@kernel
def evaluate(method, BLOCK, order, prm, t_query, out):
    """Dense output: physical state at times ``t_query`` from stored segments.

    ``BLOCK[k]`` is a segment as returned by :func:`gravturn.series.stepping.propagate`
    (rows 0..3 coefficients, row 4 start and step).  ``out`` has shape (len(t_query), 4).  Each
    time is evaluated on the segment that contains it (segments are ordered along the direction
    of integration); times outside the covered span are clamped by the caller.
    """
    n_seg = BLOCK.shape[0]
    y = np.empty(4)
    ph = np.empty(4)
    for q in range(t_query.shape[0]):
        s = s_of(method, t_query[q], prm)
        # binary search for the last segment whose start precedes s (along the direction)
        lo = 0
        hi = n_seg - 1
        direction = 1.0 if BLOCK[0, 4, 1] >= 0.0 else -1.0
        while lo < hi:
            mid = (lo + hi + 1) // 2
            if direction * (s - BLOCK[mid, 4, 0]) >= 0.0:
                lo = mid
            else:
                hi = mid - 1
        h = s - BLOCK[lo, 4, 0]
        for i in range(4):
            y[i] = horner(BLOCK[lo, i], order, h)
        to_physical(method, y, prm, ph)
        for i in range(4):
            out[q, i] = ph[i]
