"""Series for the lift-off phases: the analytic start from rest, and motion on a launch rail.

From rest (docs/theory.md, "Lift-off from rest")
-------------------------------
With the thrust tied to the velocity direction, eq (1) is singular at v = 0.  Near t0 the speed
and flight path angle obey

    dv/dt = (T/m0) cos(alpha+eps) - g sin(gamma),    v dgamma/dt = (T/m0) sin(alpha+eps) - g cos(gamma),

so a solution that is a power series in t exists only for the self-consistent direction
``cos(gamma*) = T sin(alpha+eps) / (m0 g)``; neighbouring solutions depart from it as
``C t^lambda`` with ``lambda = g sin(gamma*) / [(T/m0) cos(alpha+eps) - g sin(gamma*)]``.
Writing ``(u, w) = s W(s)``, ``s = t - t0``, eq (1) becomes, order by order,

    m0 (n+1) W_n - c n W_{n-1} = T R(ae) e_n - [drag of order s^2]_n - m g,   e = W / |W|,

where ``e_n = P_perp W_n / |W_0| + (lower orders)``: a 2x2 linear solve per order,
``[m0 (n+1) I - (T/|W_0|) R(ae) P_perp] W_n = known``.  The matrix is singular when n equals the
resonant order ``lambda``; then no power series exists and the start is refused.

On a rail
---------
On a rail (or tower) at angle gamma0 the velocity stays along ``e(gamma0)``; its rate is the
component along the rail of eq (1) with ``vhat = e(gamma0)`` (lift is taken by the rail):

    m dv/dt = T cos(alpha+eps) - k exp(-(z - z0)/ell) A v^2 - m g sin(gamma0),   ds/dt = v,

with ``z = z_start + s sin(gamma0)``.  This is regular at v = 0, so its Taylor series starts from
rest without difficulty.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import kernel
from ..layout import (I_A, I_B, I_C, I_CAE, I_ELL, I_G, I_GCOS, I_GSIN, I_KA, I_M0, I_RCOS,
                        I_RSIN, I_SAE, I_T, I_Z0)
from .arithmetic import exp, mul, power, square

__all__ = ["gamma_star", "rest_coefficients", "rail_coefficients", "rest_series", "NWORK_REST",
           "NWORK_RAIL"]

NWORK_REST = 12
NWORK_RAIL = 6


def gamma_star(thrust: float, m0: float, g: float, cos_ae: float, sin_ae: float):
    """Self-consistent launch direction from rest and the departure exponent.

    Returns
    -------
    (gamma_star, lambda, a0) or None
        ``gamma*`` in rad (in [0, pi]), ``lambda`` (dimensionless) and the initial acceleration
        ``a0 = (T/m0) cos(ae) - g sin(gamma*)`` (m/s^2); None if no consistent direction exists
        (``|T sin(ae)| > m0 g``, or ``a0 <= 0``).
    """
    if g == 0.0:
        # no gravity: any direction along the thrust line; the series start is along R(ae)
        return None
    cg = thrust * sin_ae / (m0 * g)
    if abs(cg) > 1.0:
        return None
    gs = math.acos(cg)
    a0 = thrust / m0 * cos_ae - g * math.sin(gs)
    if a0 <= 0.0:
        return None
    lam = g * math.sin(gs) / a0
    return gs, lam, a0


@kernel
def rest_coefficients(t_k, y, order, prm, C, W):
    """Taylor coefficients of (x, z, u, w) about a start from rest at ``t_k`` (method code 5).

    ``y = (x0, z0, 0, 0)``; the direction is gamma* from ``prm[I_GCOS], prm[I_GSIN]``.  Same contract as
    :func:`gravturn.series.method3.coefficients`; ``W[2]`` holds ``|W|`` (speed / s > 0).  A
    resonant order (singular 2x2 system) leaves non-finite coefficients.
    """
    Wu = W[0]
    Ww = W[1]
    nrm = W[2]   # |W|
    iv = W[3]    # (W . W)^(-1/2)
    eu = W[4]    # unit vector
    ew = W[5]
    ea = W[6]    # exponent of the density ratio
    E = W[7]
    Q = W[8]     # W . W
    D = W[9]     # E |W|
    du = W[10]   # D Wu
    dw = W[11]   # D Ww
    T = prm[I_T]
    c = prm[I_C]
    m0 = prm[I_M0] - c * t_k  # t_k: time since the arc start (local)
    kA = prm[I_KA]
    A = prm[I_A]
    B = prm[I_B]
    ca = prm[I_CAE]
    sa = prm[I_SAE]
    g = prm[I_G]
    ell = prm[I_ELL]
    e0u = prm[I_GCOS]
    e0w = prm[I_GSIN]
    a0 = T / m0 * ca - g * e0w
    Wu[0] = a0 * e0u
    Ww[0] = a0 * e0w
    C[0, 0] = y[0]
    C[1, 0] = y[1]
    C[2, 0] = 0.0
    C[3, 0] = 0.0
    ea[0] = -(y[1] - prm[I_Z0]) / ell
    # R(ae) P_perp / |W0| with P_perp = I - e0 e0^T
    p11 = 1.0 - e0u * e0u
    p12 = -e0u * e0w
    p22 = 1.0 - e0w * e0w
    r11 = (ca * p11 - sa * p12) / a0
    r12 = (ca * p12 - sa * p22) / a0
    r21 = (sa * p11 + ca * p12) / a0
    r22 = (sa * p12 + ca * p22) / a0
    for n in range(order):
        if n >= 1:
            # the part of e_n known from lower orders (W_n = 0), then the 2x2 solve for W_n
            Wu[n] = 0.0
            Ww[n] = 0.0
            Q[n] = square(Wu, n) + square(Ww, n)
            iv[n] = power(Q, iv, n, -0.5)
            ku = mul(Wu, iv, n)
            kw = mul(Ww, iv, n)
            # drag k E s^2 |W| (A W + B W_perp): coefficient n needs D up to n - 2
            ru = T * (ca * ku - sa * kw) + c * n * Wu[n - 1]
            rw = T * (sa * ku + ca * kw) + c * n * Ww[n - 1]
            if n >= 2:
                ru -= kA * (A * du[n - 2] + B * dw[n - 2])
                rw -= kA * (A * dw[n - 2] - B * du[n - 2])
            if n == 1:
                rw += c * g
            m11 = m0 * (n + 1) - T * r11
            m12 = -T * r12
            m21 = -T * r21
            m22 = m0 * (n + 1) - T * r22
            det = m11 * m22 - m12 * m21
            if abs(det) <= 1e-12 * (m0 * (n + 1)) ** 2:
                # resonant order (lambda = n): a power series exists only if the system is
                # consistent (e.g. the vertical start, whose horizontal equation is 0 = 0); take
                # its minimum-norm solution (the t^lambda branch set to zero), else give up
                fro = m11 * m11 + m12 * m12 + m21 * m21 + m22 * m22
                xu = (m11 * ru + m21 * rw) / fro
                xw = (m12 * ru + m22 * rw) / fro
                miss = abs(m11 * xu + m12 * xw - ru) + abs(m21 * xu + m22 * xw - rw)
                if miss > 1e-9 * (abs(ru) + abs(rw)) + 1e-300:
                    xu = math.nan
                    xw = math.nan
                Wu[n] = xu
                Ww[n] = xw
            else:
                Wu[n] = (ru * m22 - m12 * rw) / det
                Ww[n] = (m11 * rw - m21 * ru) / det
        Q[n] = square(Wu, n) + square(Ww, n)
        iv[n] = power(Q, iv, n, -0.5)
        eu[n] = mul(Wu, iv, n)
        ew[n] = mul(Ww, iv, n)
        nrm[n] = mul(Q, iv, n)
        if n > 0:
            ea[n] = -C[1, n] / ell
        E[n] = exp(ea, E, n)
        D[n] = mul(E, nrm, n)
        du[n] = mul(D, Wu, n)
        dw[n] = mul(D, Ww, n)
        C[2, n + 1] = Wu[n]
        C[3, n + 1] = Ww[n]
        C[0, n + 1] = C[2, n] / (n + 1)
        C[1, n + 1] = C[3, n] / (n + 1)


@kernel
def rail_coefficients(t_k, y, order, prm, C, W):
    """Taylor coefficients of (x, z, u, w) on a rail about ``t_k`` (method code 4).

    The motion is along ``e(gamma0) = (prm[I_RCOS], prm[I_RSIN])``; ``y = (x, z, u, w)`` with
    the velocity along the rail.  Distance ``s`` and speed ``v`` along the rail are series in
    ``W[4]`` and ``W[2]``; the rows of ``C`` are their images ``x_k + s cos``, ``z_k + s sin``,
    ``v cos``, ``v sin``.
    """
    ea = W[0]
    E = W[1]
    v = W[2]
    V2 = W[3]
    sd = W[4]
    EV = W[5]
    T = prm[I_T]
    c = prm[I_C]
    kA = prm[I_KA]
    A = prm[I_A]
    ca = prm[I_CAE]
    g = prm[I_G]
    ell = prm[I_ELL]
    cr = prm[I_RCOS]
    sr = prm[I_RSIN]
    m_k = prm[I_M0] - c * t_k  # t_k: time since the arc start (local)
    sd[0] = 0.0
    v[0] = y[2] * cr + y[3] * sr
    ea[0] = -(y[1] - prm[I_Z0]) / ell
    for n in range(order):
        if n > 0:
            ea[n] = -sd[n] * sr / ell
        E[n] = exp(ea, E, n)
        V2[n] = square(v, n)
        EV[n] = mul(E, V2, n)
        f = -kA * A * EV[n]
        if n == 0:
            f += T * ca - m_k * g * sr
        elif n == 1:
            f += c * g * sr
        v[n + 1] = (f + c * n * v[n]) / (m_k * (n + 1))
        sd[n + 1] = v[n] / (n + 1)
    for n in range(order + 1):
        C[0, n] = cr * sd[n]
        C[1, n] = sr * sd[n]
        C[2, n] = cr * v[n]
        C[3, n] = sr * v[n]
    C[0, 0] = y[0]
    C[1, 0] = y[1]


def rest_series(prm: np.ndarray, x0: float, z0: float, order: int) -> np.ndarray:
    """Coefficient block (4, order + 1) of the start from rest (gamma* in ``prm``)."""
    C = np.zeros((4, order + 1))
    W = np.zeros((NWORK_REST, order + 2))
    rest_coefficients(0.0, np.array([x0, z0, 0.0, 0.0]), order, prm, C, W)
    return C
