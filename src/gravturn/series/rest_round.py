"""The analytic start from rest beyond the paper's model: on a round (rotating) earth, with the
thrust against ambient pressure (an exit area) and in the standard atmosphere (docs/theory.md,
"Lift-off from rest", "Round and rotating earth").

The paper's start from rest (flat earth, eq (4b), constant thrust) is the recurrence of
:mod:`.liftoff`; this one generalises it and leaves it untouched.  Writing ``(u, w) = s W(s)``,
``s = t - t0``, multiplying eq (1) by ``m = m0 - c s`` gives, order by order,

    m0 (n+1) W_n - c n W_{n-1} = [Ta e]_n - [drag of order s^2]_n + [m E]_n,   e = W / |W|,

with the thrust acting ``Ta(s) = T - Ae p(z(s))`` (a series: ``z_n`` is known from
``W_{n-2}``) and the frame's terms ``E = (Eu, Ew)`` of the round earth (``r = R + z``,
``G = Om^2 r - mu/r^2``)::

    Eu = -s^2 Wu Ww / r - 2 Om s Ww,    Ew = s^2 Wu^2 / r + 2 Om s Wu + G(z),

whose order ``n`` needs ``W`` up to ``n - 1`` only (Coriolis is linear in the velocity, the
curvature terms quadratic, gravity a function of ``z``).  The unknown ``W_n`` enters through
``Ta_0 e_n`` alone: the 2x2 solve ``[m0 (n+1) I - (Ta_0/|W_0|) R(ae) P_perp] W_n = known`` of
the flat recurrence, with the thrust acting at launch.  Order 0 is the balance of the thrust
acting and the effective gravity ``g_eff = mu/r0^2 - Om^2 r0`` at the launch point (flat:
``g``): ``cos(gamma*) = Ta_0 sin(alpha+eps) / (m0 g_eff)``, ``|W_0| = (Ta_0/m0) cos(alpha+eps)
- g_eff sin(gamma*)``.  On a round earth ``x' = u R / r``.

The air: eq (4b) (``rho/rho0 = exp(-(z - z0)/ell)``, the loss ``pa rho/rho0``), or the launch
layer's law of the standard atmosphere, ``rb exp(-k1 dH - k2 (z - zb) + e log(1 + a dH))``,
``dH = R0 z/(R0 + z) - Hb``, the loss ``Ae p_b exp(...) (1 + a dH)``
(:mod:`gravturn.model.atmosphere`), each a series in ``s`` by the series arithmetic
(:mod:`.arithmetic`).
"""

from __future__ import annotations

import numpy as np

from .._jit import inline_kernel, kernel
from .._jit import kmath as math
from ..layout import (I_A, I_ATM, I_B, I_C, I_CAE, I_ELL, I_ER, I_G, I_GCOS, I_GSIN, I_HB,
                      I_K1, I_K2, I_KA, I_LA, I_M0, I_MU, I_OM, I_PA, I_PB, I_RAD, I_RB,
                      I_SAE, I_T, I_XA, I_Z0, I_ZB, US76_R0)
from .arithmetic import exp, mul, power, recip, square
from .liftoff import resonant_solution

__all__ = ["round_rest_coefficients", "round_rest_series", "rest_gravity", "NROWS"]

# rows of the kernel's own workspace: W = (u, w)/s, |W|, (W.W)^(-1/2), the unit vector, W.W
WU, WW, SP, IV, EU, EW, Q = range(7)
# the density ratio, D = ratio |W|, D W; 1/r, 1/r^2, Wu Ww, Wu^2, those over r; the frame's
# terms Eu, Ew; the thrust acting; u/r
RATIO, D, DWU, DWW, RHO, RHO2, PUW, PUU, PUWR, PUUR, ENU, ENW, TA, UR = range(7, 21)
# the air: the density's exponent, its exponential, 1/(R0 + z), 1 + a dH, its log, e (1 + a dH)
XP, EX, QH, LIN, LOG, EL = range(21, 27)
#: Rows of the recurrence's own workspace.
NROWS = 27


def rest_gravity(mu: float, radius: float, om: float, z0: float) -> float:
    """The effective gravity at the launch point of a round earth, ``mu/r0^2 - Om^2 r0``:
    gravity less the centrifugal acceleration of the rotating frame, what the order 0 of the
    start from rest balances (the Coriolis term vanishes at rest; module docstring).

    Parameters
    ----------
    mu : float
        The earth's gravitational parameter, m^3/s^2.
    radius : float
        Its radius, m.
    om : float
        Its rotation rate, rad/s.
    z0 : float
        The launch altitude, m (``r0 = radius + z0``).

    Returns
    -------
    float
        ``g_eff``, m/s^2.
    """
    r = radius + z0
    return mu / (r * r) - om * om * r


@kernel
def round_rest_coefficients(t_k, y, order, prm, C, W):
    """Taylor coefficients of (x, z, u, w) about a start from rest at ``t_k`` on a round earth
    or in the air beyond the paper's (the kernel of :data:`~.formulations.REST_ROUND`).

    Parameters
    ----------
    t_k : float
        Expansion time, s, counted from the arc start (local).
    y : ndarray, shape (4,)
        ``(x0, z0, 0, 0)``; the direction is gamma* from ``prm[I_GCOS], prm[I_GSIN]`` (the
        balance of the thrust acting and the effective gravity at ``z0``, module docstring).
    order : int
        Highest order computed (>= 1).
    prm : ndarray
        Packed parameters (:func:`gravturn.dynamics.pack`); ``prm[I_MU]`` 0 on a flat earth.
    C : ndarray, shape (4, >= order + 1)
        Output: ``C[i, n]`` is the coefficient of ``(t - t_k)^n`` of component i; a resonant
        order (singular 2x2 system) leaves non-finite coefficients.
    W : ndarray, shape (>= 3, >= order)
        Output: row 2 the series of ``|W|`` (speed / s, what the event functions read).
    """
    X = np.zeros((NROWS, order + 2))
    m0 = prm[I_M0] - prm[I_C] * t_k
    C[0, 0] = y[0]
    C[1, 0] = y[1]
    C[2, 0] = 0.0
    C[3, 0] = 0.0
    _z_rows(0, C, X, prm)
    a0 = X[TA, 0] / m0 * prm[I_CAE] + X[ENW, 0] * prm[I_GSIN]
    X[WU, 0] = a0 * prm[I_GCOS]
    X[WW, 0] = a0 * prm[I_GSIN]
    R = _projection(prm, X[TA, 0] / a0)
    for n in range(order):
        if n >= 1:
            _z_rows(n, C, X, prm)
            _solve(n, prm, m0, R, X)
        _rows(n, C, X, prm)
        W[2, n] = X[SP, n]


@kernel
def _z_rows(n, C, X, prm):
    """Order ``n`` of the series that follow from the altitude (``z_n = C[1, n]``, known from
    the orders of ``W`` below ``n - 1``): ``1/r``, ``1/r^2``, the air (density ratio, thrust
    acting) and the frame's terms ``Eu``, ``Ew`` (module docstring)."""
    round_earth = prm[I_MU] != 0.0
    om = prm[I_OM] if round_earth else 0.0
    if round_earth:
        if n == 0:
            X[RHO, 0] = 1.0 / (prm[I_RAD] + C[1, 0])
        else:
            X[RHO, n] = recip(C[1], X[RHO], n)
        X[RHO2, n] = square(X[RHO], n)
    _air_rows(n, C, X, prm)
    if n == 0:
        X[ENU, 0] = 0.0
        X[ENW, 0] = (om * om * (prm[I_RAD] + C[1, 0]) - prm[I_MU] * X[RHO2, 0]
                     if round_earth else -prm[I_G])
        return
    eu = -2.0 * om * X[WW, n - 1]
    ew = 2.0 * om * X[WU, n - 1]
    if round_earth:
        ew += om * om * C[1, n] - prm[I_MU] * X[RHO2, n]
        if n >= 2:
            eu -= X[PUWR, n - 2]
            ew += X[PUUR, n - 2]
    X[ENU, n] = eu
    X[ENW, n] = ew


@kernel
def _air_rows(n, C, X, prm):
    """Order ``n`` of the density ratio (row ``RATIO``) and the thrust acting (row ``TA``):
    eq (4b) and the loss ``pa rho/rho0``, or the standard atmosphere's launch layer and the
    loss ``Ae p_b e (1 + a dH)`` (module docstring)."""
    z = C[1]
    if prm[I_ATM] != 2.0:
        X[XP, n] = -(z[0] - prm[I_Z0]) / prm[I_ELL] if n == 0 else -z[n] / prm[I_ELL]
        X[EX, n] = exp(X[XP], X[EX], n)
        X[RATIO, n] = X[EX, n]
        loss = prm[I_PA] * X[EX, n] if prm[I_ATM] == 1.0 else 0.0
    else:
        la = prm[I_LA]
        if n == 0:
            X[QH, 0] = 1.0 / (US76_R0 + z[0])
            dh = US76_R0 * z[0] / (US76_R0 + z[0]) - prm[I_HB]
            X[LIN, 0] = 1.0 + la * dh
            X[LOG, 0] = math.log(X[LIN, 0])
            X[XP, 0] = -(prm[I_K1] * dh) - prm[I_K2] * (z[0] - prm[I_ZB]) \
                + prm[I_ER] * X[LOG, 0]
        else:
            X[QH, n] = recip(z, X[QH], n)
            dh = -US76_R0 * US76_R0 * X[QH, n]
            X[LIN, n] = la * dh
            acc = n * X[LIN, n]
            for k in range(1, n):
                acc -= k * X[LOG, k] * X[LIN, n - k]
            X[LOG, n] = acc / (n * X[LIN, 0])
            X[XP, n] = -(prm[I_K1] * dh) - prm[I_K2] * z[n] + prm[I_ER] * X[LOG, n]
        X[EX, n] = exp(X[XP], X[EX], n)
        X[RATIO, n] = prm[I_RB] * X[EX, n]
        X[EL, n] = mul(X[EX], X[LIN], n)
        loss = prm[I_XA] * prm[I_PB] * X[EL, n]
    X[TA, n] = (prm[I_T] if n == 0 else 0.0) - loss


@inline_kernel
def _projection(prm, scale):
    """``scale R(ae) P_perp`` with ``P_perp = I - e0 e0^T`` (``e0`` the direction gamma*), as
    ``(r11, r12, r21, r22)``; ``scale = Ta_0 / |W_0|``."""
    e0u = prm[I_GCOS]
    e0w = prm[I_GSIN]
    ca = prm[I_CAE]
    sa = prm[I_SAE]
    p11 = 1.0 - e0u * e0u
    p12 = -e0u * e0w
    p22 = 1.0 - e0w * e0w
    return ((ca * p11 - sa * p12) * scale, (ca * p12 - sa * p22) * scale,
            (sa * p11 + ca * p12) * scale, (sa * p12 + ca * p22) * scale)


@kernel
def _solve(n, prm, m0, R, X):
    """``W_n`` (order ``n >= 1``): the right-hand side known from the lower orders (``W_n =
    0`` in ``e_n``), then the 2x2 solve ``[m0 (n+1) I - R] W_n = known`` (``R`` from
    :func:`_projection`)."""
    Wu = X[WU]
    Ww = X[WW]
    c = prm[I_C]
    kA = prm[I_KA]
    A = prm[I_A]
    B = prm[I_B]
    ca = prm[I_CAE]
    sa = prm[I_SAE]
    Wu[n] = 0.0
    Ww[n] = 0.0
    X[Q, n] = square(Wu, n) + square(Ww, n)
    X[IV, n] = power(X[Q], X[IV], n, -0.5)
    X[EU, n] = mul(Wu, X[IV], n)
    X[EW, n] = mul(Ww, X[IV], n)
    teu = mul(X[TA], X[EU], n)  # [Ta e]_n with W_n = 0
    tew = mul(X[TA], X[EW], n)
    ru = ca * teu - sa * tew + c * n * Wu[n - 1] + m0 * X[ENU, n] - c * X[ENU, n - 1]
    rw = sa * teu + ca * tew + c * n * Ww[n - 1] + m0 * X[ENW, n] - c * X[ENW, n - 1]
    if n >= 2:  # drag kA ratio s^2 |W| (A W + B W_perp): coefficient n needs D up to n - 2
        ru -= kA * (A * X[DWU, n - 2] + B * X[DWW, n - 2])
        rw -= kA * (A * X[DWW, n - 2] - B * X[DWU, n - 2])
    r11, r12, r21, r22 = R
    m11 = m0 * (n + 1) - r11
    m12 = -r12
    m21 = -r21
    m22 = m0 * (n + 1) - r22
    det = m11 * m22 - m12 * m21
    if abs(det) <= 1e-12 * (m0 * (n + 1)) ** 2:
        Wu[n], Ww[n] = resonant_solution(m11, m12, m21, m22, ru, rw)  # (the flat one's)
    else:
        Wu[n] = (ru * m22 - m12 * rw) / det
        Ww[n] = (m11 * rw - m21 * ru) / det


@kernel
def _rows(n, C, X, prm):
    """Order ``n`` of the series built from ``W_n`` (the unit vector, ``|W|``, the drag's
    ``D W``, the curvature's products over ``r``), then order ``n + 1`` of the state."""
    Wu = X[WU]
    Ww = X[WW]
    X[Q, n] = square(Wu, n) + square(Ww, n)
    X[IV, n] = power(X[Q], X[IV], n, -0.5)
    X[EU, n] = mul(Wu, X[IV], n)
    X[EW, n] = mul(Ww, X[IV], n)
    X[SP, n] = mul(X[Q], X[IV], n)
    X[D, n] = mul(X[RATIO], X[SP], n)
    X[DWU, n] = mul(X[D], Wu, n)
    X[DWW, n] = mul(X[D], Ww, n)
    C[2, n + 1] = Wu[n]
    C[3, n + 1] = Ww[n]
    C[1, n + 1] = C[3, n] / (n + 1)
    if prm[I_MU] != 0.0:
        X[PUW, n] = mul(Wu, Ww, n)
        X[PUU, n] = square(Wu, n)
        X[PUWR, n] = mul(X[PUW], X[RHO], n)
        X[PUUR, n] = mul(X[PUU], X[RHO], n)
        X[UR, n] = mul(C[2], X[RHO], n)
        C[0, n + 1] = prm[I_RAD] * X[UR, n] / (n + 1)
    else:
        C[0, n + 1] = C[2, n] / (n + 1)


def round_rest_series(prm: np.ndarray, x0: float, z0: float, order: int) -> np.ndarray:
    """The coefficients of the start from rest about the arc's start by
    :func:`round_rest_coefficients`.

    Parameters
    ----------
    prm : ndarray, shape (N_PARAMS,)
        Packed parameters with the direction gamma* (:func:`gravturn.dynamics.with_gamma_star`).
    x0, z0 : float
        The launch point, m.
    order : int
        Highest order (>= 1).

    Returns
    -------
    ndarray, shape (4, order + 1)
        ``C[i, n]`` the coefficient of ``s^n`` of ``(x, z, u, w)[i]`` (SI); non-finite from a
        resonant order without a power series on (:func:`round_rest_coefficients`).
    """
    C = np.zeros((4, order + 1))
    W = np.zeros((3, order + 2))
    round_rest_coefficients(0.0, np.array([x0, z0, 0.0, 0.0]), order, prm, C, W)
    return C
