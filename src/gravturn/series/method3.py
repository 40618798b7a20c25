"""Method III (paper section 2.1): Taylor series of x(t), z(t) about any regular point t_k.

The paper derives the first terms by hand, eqs (7)-(10) (the cubic); here the normalised Taylor
coefficients ``y^[n] = y^(n)(t_k)/n!`` of (x, z, u, w) are generated to any order by series
recurrences applied to eq (1):

    V2 = u^2 + w^2,  iv = V2^(-1/2),  v = V2 iv,  E = exp(-(z - z0)/ell)       (series ops)
    (m_k - c s) du/ds = T [cos(ae) u - sin(ae) w] iv - k E v (A u + B w)
    (m_k - c s) dw/ds = T [sin(ae) u + cos(ae) w] iv - k E v (A w - B u) - (m_k - c s) g

with ``s = t - t_k`` (times local to the arc, ``t - prm[I_T0]``).  The mass factor is linear in s and is handled exactly:
coefficient n of ``(m_k - c s) u'`` is ``m_k (n+1) u_{n+1} - c n u_n``, so no series of 1/m is
needed.  The point must be regular (v > 0); at v = 0 the coefficients are not finite.
"""

from __future__ import annotations

from .._jit import kernel
from ..dynamics import I_A, I_B, I_C, I_CAE, I_ELL, I_G, I_KA, I_M0, I_SAE, I_T, I_Z0
from .arithmetic import exp, mul, power, square

__all__ = ["coefficients", "NWORK"]

#: Rows of workspace the kernel needs.
NWORK = 10


@kernel
def coefficients(t_k, y, order, prm, C, W):
    """Normalised Taylor coefficients of (x, z, u, w) about ``t_k``, orders ``0..order``.

    Parameters
    ----------
    t_k : float
        Expansion time, s, counted from the arc start ``prm[I_T0]`` (local time keeps full
        precision whatever the absolute epoch).
    y : ndarray, shape (4,)
        State (x, z, u, w) at ``t_k`` in m and m/s; the speed must be positive.
    order : int
        Highest order computed (>= 1).
    prm : ndarray
        Packed parameters (:func:`gravturn.dynamics.pack`).
    C : ndarray, shape (4, >= order + 1)
        Output: ``C[i, n]`` is the coefficient of ``(t - t_k)^n`` of component i.
    W : ndarray, shape (>= NWORK, >= order + 1)
        Workspace.
    """
    x = C[0]
    z = C[1]
    u = C[2]
    w = C[3]
    V2 = W[0]
    iv = W[1]
    v = W[2]
    E = W[3]
    D = W[4]
    pu = W[5]
    pw = W[6]
    du = W[7]
    dw = W[8]
    ea = W[9]
    T = prm[I_T]
    c = prm[I_C]
    kA = prm[I_KA]
    A = prm[I_A]
    B = prm[I_B]
    ca = prm[I_CAE]
    sa = prm[I_SAE]
    g = prm[I_G]
    ell = prm[I_ELL]
    m_k = prm[I_M0] - c * t_k
    x[0] = y[0]
    z[0] = y[1]
    u[0] = y[2]
    w[0] = y[3]
    ea[0] = -(y[1] - prm[I_Z0]) / ell
    for n in range(order):
        if n > 0:
            ea[n] = -z[n] / ell
        V2[n] = square(u, n) + square(w, n)
        iv[n] = power(V2, iv, n, -0.5)
        v[n] = mul(V2, iv, n)
        E[n] = exp(ea, E, n)
        D[n] = mul(E, v, n)
        pu[n] = mul(iv, u, n)
        pw[n] = mul(iv, w, n)
        du[n] = mul(D, u, n)
        dw[n] = mul(D, w, n)
        fx = T * (ca * pu[n] - sa * pw[n]) - kA * (A * du[n] + B * dw[n])
        fz = T * (sa * pu[n] + ca * pw[n]) - kA * (A * dw[n] - B * du[n])
        if n == 0:
            fz -= m_k * g
        elif n == 1:
            fz += c * g
        inv = 1.0 / (m_k * (n + 1))
        u[n + 1] = (fx + c * n * u[n]) * inv
        w[n + 1] = (fz + c * n * w[n]) * inv
        x[n + 1] = u[n] / (n + 1)
        z[n + 1] = w[n] / (n + 1)
