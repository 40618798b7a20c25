"""The paper's method II exactly as printed: eqs (25)-(40), (55), (74)-(75).

:class:`PrintedMethodII` holds the coefficients P0..P3, Q0..Q3 of the four-term series (40) by
(33), (74) or (75) and the launch conditions (38)-(39), its trajectory (40) and burn-out
constants (55); :func:`printed_25_series` expands the printed (25) itself about mu = 0.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..model import Case
from ..series import arithmetic as ar
from ..series import radius as rad
from .formulas import matrices

__all__ = ["PrintedMethodII", "printed_25_series"]


@dataclass(frozen=True)
class PrintedMethodII:
    """The paper's method II: ``beta = sum P_n mu^(n+1)``, ``xi = sum Q_n mu^(n+1)`` (p = q = 1).

    Attributes
    ----------
    P, Q : tuple of float
        P0..P3 and Q0..Q3: P0, Q0 by (33), P1, Q1 by (74) (``simplified=False``) or (75a,b),
        P2, P3, Q2, Q3 by the launch conditions (38)-(39).
    """

    P: tuple[float, float, float, float]
    Q: tuple[float, float, float, float]
    simplified: bool

    @classmethod
    def from_case(cls, case: Case, *, simplified: bool = True, u0: float | None = None,
                  w0: float | None = None, drop_b12_b21: bool = False) -> "PrintedMethodII":
        """The coefficients for ``case`` (launch state ``u0``, ``w0`` if given).

        ``drop_b12_b21`` sets the thrust matrix's cross terms to zero, the assumption under which
        the paper reduces (74) to (75a,b): ``simplified=False, drop_b12_b21=True`` reproduces
        (75) from the full (74).
        """
        b11, b12, b21, b22, f11, f12, f21, f22 = matrices(case)
        if drop_b12_b21:
            b12 = b21 = 0.0
        det = f11 * f22 - f12 * f21
        P0, Q0 = f12 / det, -f11 / det                                            # (33)
        if simplified:                                                            # (75a,b)
            den = 3 * f11 ** 2 - f12 * f21 + 3 * f11 * f22
            P1 = f12 * (b11 * (f12 * f21 - 3 * f11 * f22) - 2 * b22 * f11 ** 2) / (2 * det * den)
            Q1 = f11 * (b11 * f12 * f21 + b22 * (f11 ** 2 - f12 * f21 + f11 * f22)) / (det * den)
        else:                                                                     # (74)
            M = np.array([[-2 + 2 * Q0 * f11, 2 * Q0 * f12],
                          [2 * Q0 * f21, 2 + 2 * Q0 * f22]])
            # the right-hand side of (74) is linear in Q1: b [P0; Q0] - 3 Q1 f [P0; Q0]
            fp = np.array([f11 * P0 + f12 * Q0, f21 * P0 + f22 * Q0])
            M2 = M + np.array([[0.0, 3 * fp[0]], [0.0, 3 * fp[1]]])
            P1, Q1 = np.linalg.solve(M2, [b11 * P0 + b12 * Q0, b21 * P0 + b22 * Q0])
        la = case.launch
        U = la.u0 if u0 is None else u0
        W = la.w0 if w0 is None else w0
        vs = case.v_star
        # (38a,b) and (39a,b): sum P_n = 0, sum Q_n = 1, sum (n+1) P_n = -u0/v*, ... = w0/v*
        P3 = -U / vs + 2 * P0 + P1
        P2 = -(P0 + P1) - P3
        Q3 = W / vs + 2 * Q0 + Q1 - 3.0
        Q2 = 1.0 - Q0 - Q1 - Q3
        return cls((float(P0), float(P1), float(P2), float(P3)),
                   (float(Q0), float(Q1), float(Q2), float(Q3)), simplified)

    def trajectory_40(self, mu: Any) -> tuple[Any, Any]:
        """(x - x0)/ell and exp(-(z - z0)/ell) by (40a,b) at residual mass fraction ``mu``."""
        mu = np.asarray(mu, dtype=float)
        beta = sum(p * mu ** (n + 1) for n, p in enumerate(self.P))
        xi = sum(q * mu ** (n + 1) for n, q in enumerate(self.Q))
        return beta, xi

    def burnout_constants_55(self, mu1: float, *, sign_53b: float = -1.0) -> dict[str, float]:
        """I1..I4 of (55) at ``mu1 = m1/m0``.  ``sign_53b = -1`` is the printed (55d); the
        equations of motion give +1 (erratum of (53b): w = +v* e^(z/ell) xi')."""
        I1 = sum(p * mu1 ** (n + 1) for n, p in enumerate(self.P))
        I2 = sum(q * mu1 ** (n + 1) for n, q in enumerate(self.Q))
        I3 = -sum(p * (n + 1) * mu1 ** n for n, p in enumerate(self.P))
        I4 = sign_53b * sum(q * (n + 1) * mu1 ** n for n, q in enumerate(self.Q))
        return {"I1": I1, "I2": I2, "I3": I3, "I4": I4}


def _d(c: np.ndarray) -> np.ndarray:
    return np.arange(1, len(c)) * c[1:]


def _mul(a: np.ndarray, b: np.ndarray, n: int) -> np.ndarray:
    return np.convolve(a[:n], b[:n])[:n]


def _series_pow(a: np.ndarray, alpha: float, n: int) -> np.ndarray:
    y = np.zeros(n)
    aa = np.zeros(n)
    aa[: min(n, len(a))] = a[:n]
    for k in range(n):
        y[k] = ar.power(aa, y, k, alpha)
    return y


def printed_25_series(case: Case, order: int = 30, sqrt_sign: float | None = None):
    """Formal series of the PRINTED (25) about mu = 0 with p = q = 1, to ``order``.

    ``beta = mu sum P_n mu^n``, ``xi = mu sum Q_n mu^n``; P0, Q0 by (33); each further pair from
    the next order of the printed (25) (a 2x2 linear system per order; the first is (37) =
    (74)).  ``H^(1/2)`` is taken as the root ``Q0 (H/Q0^2)^(1/2)`` of (29d), which is negative for
    Q0 < 0 (erratum (30)-(33)).

    Returns
    -------
    P, Q : ndarray
        Coefficients P_0..P_order, Q_0..Q_order.
    radius : float
        Root-test / Domb-Sykes estimate of the radius of convergence in mu.
    """
    b11, b12, b21, b22, f11, f12, f21, f22 = matrices(case)
    a = case.a
    det = f11 * f22 - f12 * f21
    order = max(int(order), 2)
    P = np.zeros(order + 1)
    Q = np.zeros(order + 1)
    P[0], Q[0] = f12 / det, -f11 / det
    sgn = np.sign(Q[0]) if sqrt_sign is None else sqrt_sign
    bm = np.array([[b11, b12], [b21, b22]])
    fm = np.array([[f11, f12], [f21, f22]])

    def residual(k: int) -> np.ndarray:
        n = k + 2
        beta = np.concatenate([[0.0], P])[:n + 2]
        xi = np.concatenate([[0.0], Q])[:n + 2]
        bp, xp = _d(beta), _d(xi)
        bpp, xpp = _d(bp), _d(xp)
        H = _mul(xp, xp, n) + _mul(_mul(xi, xi, n), _mul(bp, bp, n), n)
        Hn = H / Q[0] ** 2
        sH = sgn * abs(Q[0]) * _series_pow(Hn, 0.5, n)
        isH = _series_pow(Hn, -0.5, n) / (sgn * abs(Q[0]))
        xi2 = _mul(xi, xi, n)
        lhs1 = -np.concatenate([[0.0], _mul(bpp, xi, n)])[:n]
        lhs2 = np.concatenate([[0.0], -_mul(xpp, xi, n) + _mul(xp, xp, n) + a * xi2])[:n]
        t1 = _mul(xi2, isH, n)
        t2 = _mul(xi, sH, n)
        r1 = lhs1 - (bm[0, 0] * _mul(t1, bp, n) + bm[0, 1] * _mul(t1, xp, n)) \
            + (fm[0, 0] * _mul(t2, bp, n) + fm[0, 1] * _mul(t2, xp, n))
        r2 = lhs2 - (bm[1, 0] * _mul(t1, bp, n) + bm[1, 1] * _mul(t1, xp, n)) \
            + (fm[1, 0] * _mul(t2, bp, n) + fm[1, 1] * _mul(t2, xp, n))
        return np.array([r1[k], r2[k]])

    for j in range(1, order + 1):
        k = j + 1  # the residual at mu^(j+1) is affine in (P_j, Q_j) and fixes them
        P[j] = Q[j] = 0.0
        r0 = residual(k)
        # probe the affine map with steps of the size of the answer (the coefficients grow
        # like 1/radius^j, so unit probes would drown in rounding); refine once
        guess = max(abs(P[j - 1]), abs(Q[j - 1]), 1.0) * 100.0
        dp = dq = guess
        for _ in range(2):
            P[j] = dp
            rp = (residual(k) - r0) / dp
            P[j] = 0.0
            Q[j] = dq
            rq = (residual(k) - r0) / dq
            Q[j] = 0.0
            sol = np.linalg.solve(np.column_stack([rp, rq]), -r0)
            dp = abs(sol[0]) or guess
            dq = abs(sol[1]) or guess
        P[j], Q[j] = sol
    radius = rad.estimate(np.vstack([P, Q]))
    return P, Q, float(radius)
