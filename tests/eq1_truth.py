"""Eq (1) written by hand in the tests, for the packed parameters of an arc
(:func:`gravturn.dynamics.pack_arc`): the free flight's right-hand side on the flat and the
round, rotating earth (the rotating local frame's terms written out), in every air the kernels
fly, and the launch rail's constrained motion.  The package's kernels and its numeric
reference are generated from the formulations (:mod:`gravturn.series.formulations`); the
tests hold those against this independent writing of the same equations.  It reads the
model's pointwise helpers (mass, engine at t, air ratios) from :mod:`gravturn.dynamics`,
which are not the formulations.
"""

from __future__ import annotations

import math

import numpy as np

from gravturn.dynamics import (I_MU, I_OM, I_RAD, I_RCOS, I_RSIN, I_T0, I_KA, I_M0, I_C,
                               I_DC, I_G, I_ATM, air_ratios, engine_at)

__all__ = ["rhs", "frame_terms", "make_rail_rhs"]


def rhs(t, y, prm, out):
    """Time derivative of ``y = (x, z, u, w)`` by eq (1), written into ``out``."""
    u = y[2]
    w = y[3]
    v = math.sqrt(u * u + w * w)
    s = t - prm[I_T0]
    m = prm[I_M0] - (prm[I_C] + 0.5 * prm[I_DC] * s) * s
    ratio, loss = air_ratios(y[1], prm)
    k = prm[I_KA] * ratio * v
    T, A, B, ca, sa = engine_at(prm, t)
    T = T - loss
    if prm[I_MU] != 0.0:  # the round earth, in its rotating local frame
        _rhs_round(y, prm, (T * (ca * u - sa * w) / v - k * (A * u + B * w)) / m,
                   (T * (sa * u + ca * w) / v - k * (-B * u + A * w)) / m, out)
        return
    out[0] = u
    out[1] = w
    out[2] = (T * (ca * u - sa * w) / v - k * (A * u + B * w)) / m
    out[3] = (T * (sa * u + ca * w) / v - k * (-B * u + A * w)) / m - prm[I_G]


def frame_terms(y, prm):
    """The accelerations of ``y = (x, z, u, w)`` that are not thrust and air, along the local
    horizontal and vertical: ``(0, -g)`` on the flat earth; on a round one (``r = R + z``)
    gravity and the terms of the rotating local frame, ``(-u w/r - 2 Om w,
    u^2/r + 2 Om u + Om^2 r - mu/r^2)`` (docs/theory.md, "Round and rotating earth")."""
    if prm[I_MU] == 0.0:
        return 0.0, -prm[I_G]
    u = y[2]
    w = y[3]
    om = prm[I_OM]
    r = prm[I_RAD] + y[1]
    return (-(u * w / r) - 2.0 * om * w,
            u * u / r + 2.0 * om * u + om * om * r - prm[I_MU] / (r * r))


def _rhs_round(y, prm, fu, fw, out):
    """The round earth's time derivative of ``y = (x, z, u, w)`` for the specific force
    ``(fu, fw)`` of thrust and air along the local horizontal and vertical: ``x' = u R/r``,
    ``(u', w') = (fu, fw) + frame_terms``."""
    au, aw = frame_terms(y, prm)
    out[0] = y[2] * (prm[I_RAD] / (prm[I_RAD] + y[1]))
    out[1] = y[3]
    out[2] = fu + au
    out[3] = fw + aw


def make_rail_rhs(prm: np.ndarray):
    """Constrained motion along e(gamma0) = (prm[RCOS], prm[RSIN]): the rate of the speed is the
    component along the rail of eq (1) with vhat = e(gamma0)."""
    T, c, m0, t0, kA, A, B, ca, sa, g, ell, z0 = (float(prm[i]) for i in range(12))
    cr, sr = float(prm[I_RCOS]), float(prm[I_RSIN])
    air = _air(prm)
    if prm[I_MU] != 0.0:
        return _round_rail_rhs(prm)

    def f(t: float, y: np.ndarray) -> np.ndarray:
        v = y[2] * cr + y[3] * sr
        m = m0 - c * (t - t0)
        ratio, loss = air(y[1])
        a = ((T - loss) * ca - kA * ratio * A * v * v) / m - g * sr
        return np.array([v * cr, v * sr, a * cr, a * sr])
    return f


def _air(prm: np.ndarray):
    """``z -> (density ratio, thrust lost to ambient pressure)`` of an arc: eq (4b) and none,
    or the layered atmosphere's (gravturn.dynamics.air_ratios)."""
    z0, ell = float(prm[11]), float(prm[10])
    if prm[I_ATM] == 0.0:
        return lambda z: (math.exp(-(z - z0) / ell), 0.0)
    p = np.ascontiguousarray(prm, dtype=np.float64)
    return lambda z: air_ratios(float(z), p)


def _round_rail_rhs(prm: np.ndarray):
    """The rail on a round earth (:func:`gravturn.series.formulations.rail`): the along-rail
    rate takes gravity and the centrifugal term, ``x' = u R/r``."""
    T, c, m0, t0, kA, A, B, ca, sa, g, ell, z0 = (float(prm[i]) for i in range(12))
    cr, sr = float(prm[I_RCOS]), float(prm[I_RSIN])
    mu, R, om = float(prm[I_MU]), float(prm[I_RAD]), float(prm[I_OM])
    air = _air(prm)

    def f(t: float, y: np.ndarray) -> np.ndarray:
        v = y[2] * cr + y[3] * sr
        r = R + y[1]
        m = m0 - c * (t - t0)
        ratio, loss = air(y[1])
        a = ((T - loss) * ca - kA * ratio * A * v * v) / m \
            + sr * (om * om * r - mu / (r * r))
        return np.array([v * cr * (R / r), v * sr, a * cr, a * sr])
    return f
