"""Method II (paper section 2.3): beta and xi as power series in the residual-mass fraction mu.

Variables (eqs 23, 24): ``mu = m/m0 = 1 - tau``, ``beta(mu) = chi = (x - x0)/ell``,
``xi = exp(-(z - z0)/ell) = rho/rho0``; primes are d/dmu.  The equation of motion is the
CORRECTED eq (25) (derived in docs/theory.md, "Method II"; see the errata page)::

    mu [xi^2 beta'' ; -xi'' xi + xi'^2 + a xi^2]
        = xi^2 H^(-1/2) b [-xi beta' ; xi'] - xi H^(1/2) f [-xi beta' ; xi'],
    H = xi'^2 + xi^2 beta'^2,

solved for the second derivatives::

    mu xi^2 beta'' = R1
    mu xi   xi''   = mu (xi'^2 + a xi^2) - R2

with ``[R1; R2] = th b [-E1; Q] - xs f [-E1; Q]``, ``E1 = xi beta'``, ``Q = xi'``,
``th = xi^2 H^(-1/2)``, ``xs = xi H^(1/2)``.  The factor ``mu = mu_k + s`` is linear in
``s = mu - mu_k`` and handled exactly.  Time runs backwards in mu (mu decreases from 1 at launch
to mu1 = m1/m0 at burn-out).  Velocities: ``u = -v* beta'``, ``w = v* xi'/xi``.

Stored rows of a coefficient block: ``[beta, xi, beta', xi']``.
"""

from __future__ import annotations

from .._jit import kernel
from ..dynamics import (I_AW, I_B11, I_B12, I_B21, I_B22, I_F11, I_F12, I_F21, I_F22)
from .arithmetic import mul, recip, sqrt, square

__all__ = ["coefficients", "NWORK"]

NWORK = 17


@kernel
def coefficients(mu_k, y, order, prm, C, W):
    """Coefficients of (beta, xi, beta', xi') in powers of ``mu - mu_k``, orders 0..order.

    Parameters
    ----------
    mu_k : float
        Expansion point (residual-mass fraction), ``0 < mu_k <= 1``.
    y : ndarray, shape (4,)
        (beta, xi, beta', xi') at ``mu_k``; ``H(mu_k) > 0`` (positive speed).
    order, prm, C, W
        As in :func:`gravturn.series.method3.coefficients`.
    """
    beta = C[0]
    xi = C[1]
    P = C[2]
    Q = C[3]
    E1 = W[0]
    H = W[1]
    sH = W[2]
    isH = W[3]
    x2 = W[4]
    xs = W[5]
    th = W[6]
    thE = W[7]
    thQ = W[8]
    xsE = W[9]
    xsQ = W[10]
    Q2 = W[11]
    d1 = W[13]
    d2 = W[14]
    den1 = W[15]
    den2 = W[16]
    a = prm[I_AW]
    b11 = prm[I_B11]
    b12 = prm[I_B12]
    b21 = prm[I_B21]
    b22 = prm[I_B22]
    f11 = prm[I_F11]
    f12 = prm[I_F12]
    f21 = prm[I_F21]
    f22 = prm[I_F22]
    M0 = mu_k
    beta[0] = y[0]
    xi[0] = y[1]
    P[0] = y[2]
    Q[0] = y[3]
    for n in range(order):
        E1[n] = mul(xi, P, n)
        Q2[n] = square(Q, n)
        H[n] = Q2[n] + square(E1, n)
        sH[n] = sqrt(H, sH, n)
        isH[n] = recip(sH, isH, n)
        x2[n] = square(xi, n)
        th[n] = mul(x2, isH, n)
        xs[n] = mul(xi, sH, n)
        thE[n] = mul(th, E1, n)
        thQ[n] = mul(th, Q, n)
        xsE[n] = mul(xs, E1, n)
        xsQ[n] = mul(xs, Q, n)
        R1 = -b11 * thE[n] + b12 * thQ[n] + f11 * xsE[n] - f12 * xsQ[n]
        R2 = -b21 * thE[n] + b22 * thQ[n] + f21 * xsE[n] - f22 * xsQ[n]
        # mu X has coefficient M0 X_n + X_{n-1}
        r2 = M0 * (Q2[n] + a * x2[n]) - R2
        den1[n] = M0 * x2[n]
        den2[n] = M0 * xi[n]
        if n > 0:
            r2 += Q2[n - 1] + a * x2[n - 1]
            den1[n] += x2[n - 1]
            den2[n] += xi[n - 1]
        acc1 = R1
        acc2 = r2
        for j in range(1, n + 1):
            acc1 -= den1[j] * d1[n - j]
            acc2 -= den2[j] * d2[n - j]
        d1[n] = acc1 / den1[0]
        d2[n] = acc2 / den2[0]
        P[n + 1] = d1[n] / (n + 1)
        Q[n + 1] = d2[n] / (n + 1)
        beta[n + 1] = P[n] / (n + 1)
        xi[n + 1] = Q[n] / (n + 1)
