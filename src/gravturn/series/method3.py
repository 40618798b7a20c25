"""Method III (paper section 2.1) on an arc of a linear schedule: the hand-written recurrence.

On an arc of constant parameters the coefficients come from the kernel the engine generates
from eq (1) (:mod:`gravturn.series.formulations`).  On an arc where thrust, flow and angles
vary linearly the known series below enter the recurrence; it is written by hand (the engine
has no sine and cosine yet).  The normalised Taylor coefficients ``y^[n] = y^(n)(t_k)/n!`` of
(x, z, u, w) follow from eq (1):

    V2 = u^2 + w^2,  iv = V2^(-1/2),  v = V2 iv,  E = exp(-(z - z0)/ell)       (series ops)
    m(s) du/ds = T(s) [cos(ae) u - sin(ae) w] iv - k E v (A(s) u + B(s) w)
    m(s) dw/ds = T(s) [sin(ae) u + cos(ae) w] iv - k E v (A(s) w - B(s) u) - m(s) g

with ``s = t - t_k`` (times local to the arc, ``t - prm[I_T0]``).  The point must be regular
(v > 0); at v = 0 the coefficients are not finite.

On an arc of a linear schedule (:class:`gravturn.Stage` ``interpolate = "linear"``, packed
``prm[I_VARY] = 1``) the thrust ``T(s) = T_k + T' s``, the flow ``c(s) = c_k + c' s``, the angle
of attack ``alpha(s)`` and ``ae(s) = alpha(s) + eps(s)`` vary linearly in ``s``.  Their series
are known in closed form -- ``cos(a + b s)`` has coefficients ``b^n cos(a + n pi/2)/n!`` -- so
``A(s)``, ``B(s)`` (eq 3b) and the thrust components ``T cos(ae)``, ``T sin(ae)`` enter as known
series, their products with ``pu``, ``pw``, ``du``, ``dw`` as Cauchy products, and the mass
``m(s) = m_k - c_k s - c' s^2/2`` by its three coefficients (its products with ``u'``,
``w'`` exactly, so that no series of 1/m is needed).
"""

from __future__ import annotations

import math

from .._jit import inline_kernel, kernel
from ..layout import (I_AE, I_AL, I_C, I_CD, I_CL, I_DAE, I_DAL, I_DC, I_DT, I_ELL, I_G, I_KA,
                        I_M0, I_T, I_Z0)
from .arithmetic import exp, mul, power, square

__all__ = ["coefficients", "NWORK"]

#: Rows of workspace the kernel needs.
NWORK = 14


@kernel
def _cos_sin_series(a, b, order, cs, sn):
    """Coefficients ``0..order`` of ``cos(a + b s)`` into ``cs`` and of ``sin(a + b s)`` into
    ``sn``: ``b^n/n!`` times ``cos``, ``-sin``, ``-cos``, ``sin`` of ``a`` (and ``sin``, ``cos``,
    ``-sin``, ``-cos``) as ``n mod 4`` is 0, 1, 2, 3."""
    ca = math.cos(a)
    sa = math.sin(a)
    f = 1.0
    for n in range(order + 1):
        if n > 0:
            f *= b / n
        q = n % 4
        if q == 0:
            cs[n] = f * ca
            sn[n] = f * sa
        elif q == 1:
            cs[n] = -f * sa
            sn[n] = f * ca
        elif q == 2:
            cs[n] = -f * ca
            sn[n] = -f * sa
        else:
            cs[n] = f * sa
            sn[n] = -f * ca


@kernel
def coefficients(t_k, y, order, prm, C, W):
    """Normalised Taylor coefficients of (x, z, u, w) about ``t_k``, orders ``0..order``, on an
    arc of a linear schedule (module docstring; constant values are the case of zero rates).

    Parameters
    ----------
    t_k : float
        Expansion time, s, counted from the arc start ``prm[I_T0]``.
    y : ndarray, shape (4,)
        State (x, z, u, w) at ``t_k`` in m and m/s; the speed must be positive.
    order : int
        Highest order computed (>= 1).
    prm : ndarray
        Packed parameters (:func:`gravturn.dynamics.pack`).
    C : ndarray, shape (4, >= order + 1)
        Output: ``C[i, n]`` is the coefficient of ``(t - t_k)^n`` of component i.
    W : ndarray, shape (>= NWORK, >= order + 1)
        Workspace: rows 0..9 the series of :func:`_state_rows` (``W[2]`` is the speed), rows
        10..13 the known series ``T cos(ae)``, ``T sin(ae)``, ``A``, ``B``.
    """
    x = C[0]
    z = C[1]
    u = C[2]
    w = C[3]
    pu = W[5]
    pw = W[6]
    du = W[7]
    dw = W[8]
    ea = W[9]
    Fc = W[10]
    Fs = W[11]
    Ac = W[12]
    Bc = W[13]
    kA = prm[I_KA]
    g = prm[I_G]
    ell = prm[I_ELL]
    cd = prm[I_CD]
    cl = prm[I_CL]
    T_k = prm[I_T] + prm[I_DT] * t_k
    dT = prm[I_DT]
    # m(s) = m0 + m1 s + m2 s^2 about t_k
    m0 = prm[I_M0] - (prm[I_C] + 0.5 * prm[I_DC] * t_k) * t_k
    m1 = -(prm[I_C] + prm[I_DC] * t_k)
    m2 = -0.5 * prm[I_DC]
    # cos, sin of alpha into rows 12, 13, then A, B (eq 3b) in place
    _cos_sin_series(prm[I_AL] + prm[I_DAL] * t_k, prm[I_DAL], order, Ac, Bc)
    for n in range(order + 1):
        cn = Ac[n]
        sn = Bc[n]
        Ac[n] = cd * cn + cl * sn
        Bc[n] = cl * cn - cd * sn
    # cos, sin of ae into rows 10, 11, then times T(s) = T_k + dT s (from the top down)
    _cos_sin_series(prm[I_AE] + prm[I_DAE] * t_k, prm[I_DAE], order, Fc, Fs)
    for n in range(order, -1, -1):
        fc = T_k * Fc[n]
        fs = T_k * Fs[n]
        if n > 0:
            fc += dT * Fc[n - 1]
            fs += dT * Fs[n - 1]
        Fc[n] = fc
        Fs[n] = fs
    x[0] = y[0]
    z[0] = y[1]
    u[0] = y[2]
    w[0] = y[3]
    ea[0] = -(y[1] - prm[I_Z0]) / ell
    for n in range(order):
        _state_rows(n, C, W, ell)
        fx = 0.0
        fz = 0.0
        for j in range(n + 1):
            fx += (Fc[j] * pu[n - j] - Fs[j] * pw[n - j]
                   - kA * (Ac[j] * du[n - j] + Bc[j] * dw[n - j]))
            fz += (Fs[j] * pu[n - j] + Fc[j] * pw[n - j]
                   - kA * (Ac[j] * dw[n - j] - Bc[j] * du[n - j]))
        if n == 0:
            fz -= m0 * g
        elif n == 1:
            fz -= m1 * g
        elif n == 2:
            fz -= m2 * g
        fx -= m1 * n * u[n]
        fz -= m1 * n * w[n]
        if n > 0:
            fx -= m2 * (n - 1) * u[n - 1]
            fz -= m2 * (n - 1) * w[n - 1]
        inv = 1.0 / (m0 * (n + 1))
        u[n + 1] = fx * inv
        w[n + 1] = fz * inv
        x[n + 1] = u[n] / (n + 1)
        z[n + 1] = w[n] / (n + 1)


@inline_kernel
def _state_rows(n, C, W, ell):
    """Order ``n`` of the series built from the state alone: ``V2 = u^2 + w^2``,
    ``iv = V2^(-1/2)``, ``v``, ``E = exp(-(z - z0)/ell)``, ``D = E v``, ``pu = u iv``,
    ``pw = w iv``, ``du = D u``, ``dw = D w`` into rows 0..8 of ``W`` (row 9: the exponent;
    its order 0 is set by the caller)."""
    u = C[2]
    w = C[3]
    if n > 0:
        W[9, n] = -C[1, n] / ell
    W[0, n] = square(u, n) + square(w, n)
    W[1, n] = power(W[0], W[1], n, -0.5)
    W[2, n] = mul(W[0], W[1], n)
    W[3, n] = exp(W[9], W[3], n)
    W[4, n] = mul(W[3], W[2], n)
    W[5, n] = mul(W[1], u, n)
    W[6, n] = mul(W[1], w, n)
    W[7, n] = mul(W[4], u, n)
    W[8, n] = mul(W[4], w, n)
