"""Method I (paper section 2.2): chi and eta as power series in the burned-mass fraction tau.

Variables (eqs 11, 15a): ``tau = c (t - t0)/m0``, ``chi = (x - x0)/ell``,
``eta = exp((z - z0)/ell)``; primes are d/dtau.  The equation of motion is the CORRECTED eq (16)
(the printed (16) is not equivalent to (12b); derived in docs/theory.md, "Method I"; see the
errata page)::

    (1 - tau) eta [chi'' eta^2 ; eta'' eta - eta'^2 + a eta^2]
        = eta^3 G^(-1/2) b [eta chi' ; eta'] - G^(1/2) f [eta chi' ; eta'],
    G = eta'^2 + eta^2 chi'^2,

solved for the second derivatives::

    (1 - tau) eta^3 chi''  = R1
    (1 - tau) eta^2 eta''  = R2 + (1 - tau) (eta eta'^2 - a eta^3)

with ``[R1; R2] = th b [E1; Q] - sG f [E1; Q]``, ``E1 = eta chi'``, ``Q = eta'``,
``th = eta^3 G^(-1/2)``, ``sG = G^(1/2)``.  The factor ``1 - tau = (1 - tau_k) - s`` is linear in
``s = tau - tau_k`` and handled exactly.  Velocities follow from eq (17c):
``u = v* chi'``, ``w = v* eta'/eta``.

Stored rows of a coefficient block: ``[chi, eta, chi', eta']``.
"""

from __future__ import annotations

from .._jit import kernel
from ..dynamics import (I_AW, I_B11, I_B12, I_B21, I_B22, I_F11, I_F12, I_F21, I_F22)
from .arithmetic import mul, recip, sqrt, square

__all__ = ["coefficients", "NWORK"]

NWORK = 17


@kernel
def coefficients(tau_k, y, order, prm, C, W):
    """Coefficients of (chi, eta, chi', eta') in powers of ``tau - tau_k``, orders 0..order.

    Parameters
    ----------
    tau_k : float
        Expansion point (burned-mass fraction), ``0 <= tau_k < 1``.
    y : ndarray, shape (4,)
        (chi, eta, chi', eta') at ``tau_k``; ``G(tau_k) > 0`` (positive speed).
    order, prm, C, W
        As in :func:`gravturn.series.method3.coefficients`.
    """
    chi = C[0]
    eta = C[1]
    P = C[2]
    Q = C[3]
    E1 = W[0]
    G = W[1]
    sG = W[2]
    isG = W[3]
    e2 = W[4]
    e3 = W[5]
    th = W[6]
    thE = W[7]
    thQ = W[8]
    sE = W[9]
    sQ = W[10]
    Q2 = W[11]
    eQ2 = W[12]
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
    K0 = 1.0 - tau_k
    chi[0] = y[0]
    eta[0] = y[1]
    P[0] = y[2]
    Q[0] = y[3]
    for n in range(order):
        E1[n] = mul(eta, P, n)
        Q2[n] = square(Q, n)
        G[n] = Q2[n] + square(E1, n)
        sG[n] = sqrt(G, sG, n)
        isG[n] = recip(sG, isG, n)
        e2[n] = square(eta, n)
        e3[n] = mul(e2, eta, n)
        th[n] = mul(e3, isG, n)
        thE[n] = mul(th, E1, n)
        thQ[n] = mul(th, Q, n)
        sE[n] = mul(sG, E1, n)
        sQ[n] = mul(sG, Q, n)
        eQ2[n] = mul(eta, Q2, n)
        R1 = b11 * thE[n] + b12 * thQ[n] - f11 * sE[n] - f12 * sQ[n]
        R2 = b21 * thE[n] + b22 * thQ[n] - f21 * sE[n] - f22 * sQ[n]
        # (1 - tau) X has coefficient K0 X_n - X_{n-1}
        r2 = R2 + K0 * (eQ2[n] - a * e3[n])
        den1[n] = K0 * e3[n]
        den2[n] = K0 * e2[n]
        if n > 0:
            r2 -= eQ2[n - 1] - a * e3[n - 1]
            den1[n] -= e3[n - 1]
            den2[n] -= e2[n - 1]
        acc1 = R1
        acc2 = r2
        for j in range(1, n + 1):
            acc1 -= den1[j] * d1[n - j]
            acc2 -= den2[j] * d2[n - j]
        d1[n] = acc1 / den1[0]
        d2[n] = acc2 / den2[0]
        P[n + 1] = d1[n] / (n + 1)
        Q[n + 1] = d2[n] / (n + 1)
        chi[n + 1] = P[n] / (n + 1)
        eta[n + 1] = Q[n] / (n + 1)
