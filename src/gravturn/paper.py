"""The paper's printed formulas, kept apart from the solvers, and the reproduction of its tables.

Nothing here is used by :func:`gravturn.simulate`; these are the paper's own expressions, as
printed and (where they are wrong) as corrected, so that a reader can check every number of
Tables 1-3 and see what each formula gets right and wrong.  Equation numbers are the paper's.

* Method I, the low orders (21)-(22), printed and corrected: :func:`method1_low_orders`; the
  order-tau balance (19a,b) they come from: :func:`eq19_order1`, :func:`solve_eq19_order1`.
* Method III, the cubic (7)-(10) and its lift-off forms (79)-(83): :func:`method3_cubic`,
  :func:`cubic_from_rest_82_83`.
* Method II exactly as printed: exponents (31a), P0, Q0 (33), P1, Q1 (74) and simplified (75),
  P2, P3, Q2, Q3 (38)-(39), the trajectory (40) and burn-out constants (55):
  :class:`PrintedMethodII`; its formal series from the printed (25): :func:`printed_25_series`.
* The residuals of (16) and (25), printed and corrected, for any state: :func:`residual_16`,
  :func:`residual_25`.
* The global single expansion of each method about launch with its radius of convergence and a
  warning beyond it: :func:`global_series` (from :mod:`gravturn.global_series`).
* Tables 1-3 and the errata: :func:`table1`, :func:`table2`, :func:`table3`, :func:`errata`,
  :func:`reproduce`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .global_series import BeyondRadiusWarning, GlobalSeries, global_series
from .model import Case, cos_sin_deg

__all__ = [
    "method1_low_orders", "eq19_order1", "solve_eq19_order1", "method3_cubic", "cubic_from_rest_82_83", "PrintedMethodII",
    "printed_25_series", "residual_16", "residual_25", "to_method_variables",
    "GlobalSeries", "global_series", "BeyondRadiusWarning", "table1", "table2", "table3",
    "errata", "reproduce", "PAPER_U1", "PAPER_GAMMA0",
]

#: The paper's target horizontal velocity at burn-out (Tables 2, 3), m/s.
PAPER_U1 = 5350.0
#: The launch angle used for Tables 2 and 3, eq (73a) (the Table 2 footnote's pi/2 is a typo).
PAPER_GAMMA0 = math.pi / 4


def _mats(case: Case):
    (b11, b12), (b21, b22) = case.b_ij
    (f11, f12), (f21, f22) = case.f_ij
    return b11, b12, b21, b22, f11, f12, f21, f22


# ------------------------------------------------------------------------------------------
# Method I, eqs (21)-(22)


def method1_low_orders(case: Case, u0: float | None = None, w0: float | None = None) -> dict[str, float]:
    """X2, Z2 by (21) and X3, Z3 by (22), as printed and corrected, for a start at (u0, w0).

    Returns a dict with ``X2``, ``Z2`` (eq 21, with its typo v_+ read as v*), ``X3_printed``,
    ``Z3_printed`` (eq 22 as printed) and ``X3``, ``Z3`` (corrected: (22a) gains
    ``-2 X2 w0/v* + (u0 w0/v*^2)(b11 v*/v0 - f11 v0/v*)``; the last line of (22b) uses b21, b22,
    f21, f22 and gains ``(u0 w0/v*^2)(b21 v*/v0 - f21 v0/v*)``).  The corrected values equal the
    tau^3 coefficients of the recurrence from the corrected (16).
    """
    la = case.launch
    U = la.u0 if u0 is None else u0
    W = la.w0 if w0 is None else w0
    V = math.hypot(U, W)
    if V == 0.0:
        raise ValueError("eqs (21)-(22) need a start with v0 > 0")
    vs, a = case.v_star, case.a
    b11, b12, b21, b22, f11, f12, f21, f22 = _mats(case)
    X2 = 0.5 * (b11 * U / V + b12 * W / V - (V / vs ** 2) * (f11 * U + f12 * W))
    Z2 = 0.5 * ((W / vs) ** 2 - a + b21 * U / V + b22 * W / V - (V / vs ** 2) * (f21 * U + f22 * W))
    br = (W / V) * (U / vs) ** 2 + 2 * (X2 * U + Z2 * W) / V
    x3_6 = (2 * X2 * (1 - 2 * W / vs) + 2 * (vs / V) * (b11 * X2 + b12 * Z2)
            - 2 * (V / vs) * (f11 * X2 + f12 * Z2) + 3 * (W / V) * (b11 * U + b12 * W) / vs
            - br * ((vs / V) ** 2 * (b11 * U + b12 * W) + (f11 * U + f12 * W)) / vs)
    z3_head = ((W / vs) ** 2 * (W / vs - 1) + a * (1 - 3 * W / vs) + 2 * Z2
               + 2 * (b21 * X2 + b22 * Z2) * vs / V - 2 * (f21 * X2 + f22 * Z2) * V / vs
               + 3 * (W / V) * (b21 * U + b22 * W) / vs)
    z3_6_printed = z3_head - br * ((vs / V) ** 2 * (b11 * U + b12 * W) + (f11 * U + f12 * W)) / vs
    x3_6_corr = x3_6 - 2 * X2 * W / vs + (U * W / vs ** 2) * (b11 * vs / V - f11 * V / vs)
    z3_6_corr = (z3_head - br * ((vs / V) ** 2 * (b21 * U + b22 * W) + (f21 * U + f22 * W)) / vs
                 + (U * W / vs ** 2) * (b21 * vs / V - f21 * V / vs))
    return {"X2": X2, "Z2": Z2, "X3_printed": x3_6 / 6, "Z3_printed": z3_6_printed / 6,
            "X3": x3_6_corr / 6, "Z3": z3_6_corr / 6}


def _lin_mul(p, q):
    """Product of two first-order polynomials [c0, c1] in tau, truncated at tau^1."""
    return np.array([p[0] * q[0], p[0] * q[1] + p[1] * q[0]])


def eq19_order1(case: Case, X2: float, Z2: float, X3: float, Z3: float, *,
                printed: bool = True, u0: float | None = None,
                w0: float | None = None) -> np.ndarray:
    """The tau^0 and tau^1 coefficients of (19a) and (19b), left minus right-hand side.

    (19a,b) are (16) with the series (17a,b) substituted to order tau.  As printed they inherit
    the error of (16): the left of (19a) has ``(1 + w0 tau/v*)^2`` where (12b) needs the cube,
    and both right-hand sides multiply ``[u0/v* + 2 X2 tau; w0/v* + 2 Z2 tau]`` where (12b)
    needs ``[eta chi'; eta']`` with ``eta = 1 + w0 tau/v*``.  ``printed=False`` evaluates the
    corrected forms.  G^(+-1/2) is expanded to first order as in (20), (22c), (22d).

    Returns
    -------
    ndarray, shape (2, 2)
        ``[[(19a) at tau^0, (19a) at tau^1], [(19b) at tau^0, (19b) at tau^1]]``; all zero when
        (X2, Z2, X3, Z3) are the coefficients of a solution and the form is right.
    """
    la = case.launch
    U = la.u0 if u0 is None else u0
    W = la.w0 if w0 is None else w0
    vs, a = case.v_star, case.a
    b11, b12, b21, b22, f11, f12, f21, f22 = _mats(case)
    one_m = np.array([1.0, -1.0])                              # 1 - tau
    eta = np.array([1.0, W / vs])                              # (17b) to order tau
    chi1 = np.array([U / vs, 2 * X2])                          # chi'
    eta1 = np.array([W / vs, 2 * Z2])                          # eta'
    G = _lin_mul(eta1, eta1) + _lin_mul(_lin_mul(eta, eta), _lin_mul(chi1, chi1))    # (20)
    sG = math.sqrt(G[0])
    Gp = np.array([sG, G[1] / (2 * sG)])                       # G^(1/2), (22c)
    Gm = np.array([1 / sG, -G[1] / (2 * sG ** 3)])             # G^(-1/2), (22d)
    eta2 = _lin_mul(eta, eta)
    eta3 = _lin_mul(eta2, eta)
    first = chi1 if printed else _lin_mul(eta, chi1)          # [chi'; eta'] or [eta chi'; eta']
    thrust = _lin_mul(Gm, eta3)
    rows = []
    for (bi1, bi2, fi1, fi2), lhs in (
            ((b11, b12, f11, f12),
             _lin_mul(one_m, _lin_mul(eta2 if printed else eta3, np.array([2 * X2, 6 * X3])))),
            ((b21, b22, f21, f22),
             _lin_mul(one_m, _lin_mul(eta2, np.array([2 * Z2, 6 * Z3]))
                      - _lin_mul(eta, _lin_mul(eta1, eta1)) + a * eta3))):
        rhs = (_lin_mul(thrust, bi1 * first + bi2 * eta1)
               - _lin_mul(Gp, fi1 * first + fi2 * eta1))
        rows.append(lhs - rhs)
    return np.array(rows)


def solve_eq19_order1(case: Case, *, printed: bool = True) -> dict[str, float]:
    """X3 and Z3 that make the tau^1 coefficients of (19a) and (19b) vanish, with the true
    X2, Z2 of (21) (each row is affine in its own X3 or Z3)."""
    m = method1_low_orders(case)
    X2, Z2 = m["X2"], m["Z2"]
    r0 = eq19_order1(case, X2, Z2, 0.0, 0.0, printed=printed)[:, 1]
    r1 = eq19_order1(case, X2, Z2, 1.0, 1.0, printed=printed)[:, 1]
    X3, Z3 = -r0 / (r1 - r0)
    return {"X3": float(X3), "Z3": float(Z3)}


# ------------------------------------------------------------------------------------------
# Method III, eqs (7)-(10), (79)-(83)


def _TF(case: Case):
    v = case.vehicle
    cae, sae = v.thrust_cos_sin
    ca, sa = cos_sin_deg(v.alpha_deg)
    Tij = v.thrust * np.array([[cae, -sae], [sae, cae]])
    Fij = np.array([[ca, sa], [sa, -ca]]) @ np.array([[v.cd, v.cl], [v.cl, -v.cd]])
    return Tij, Fij


def method3_cubic(case: Case) -> dict[str, float]:
    """R2, S2 by (7) and R3, S3 by (9) as printed and by (80), for a regular start (v0 > 0).

    (9) counts ``u0^2 z''0`` twice in its second row; (80) is right.
    """
    v, e, la = case.vehicle, case.environment, case.launch
    u0, w0, v0 = la.u0, la.w0, la.speed
    if v0 == 0.0:
        raise ValueError("eqs (7)-(9) need a start with v0 > 0")
    Tij, Fij = _TF(case)
    S, rho0, ell, c, m0, g = v.area, e.rho0, e.scale_height, v.mass_flow, v.m0, e.g
    acc = (Tij @ [u0, w0] - 0.5 * rho0 * S * v0 ** 2 * (Fij @ [u0, w0])) / (m0 * v0)
    R2, S2 = acc[0] / 2, (acc[1] - g) / 2
    out = {"R2": R2, "S2": S2}
    thrust = 2 / v0 ** 3 * (w0 * R2 - u0 * S2) * (Tij @ [w0, -u0])
    for name, dup in (("80", 0.0), ("9_printed", 1.0)):
        vec = np.array([2 * R2 * (2 * u0 ** 2 + w0 ** 2) + 2 * u0 * w0 * S2 - v0 ** 2 * u0 * w0 / ell,
                        2 * S2 * (u0 ** 2 + 2 * w0 ** 2) + dup * u0 ** 2 * 2 * S2 + 2 * u0 * w0 * R2
                        - v0 ** 2 * w0 ** 2 / ell])
        rhs = c * np.array([2 * R2, 2 * S2 + g]) + thrust - 0.5 * S * rho0 / v0 * (Fij @ vec)
        suffix = "" if name == "80" else "_printed"
        out["R3" + suffix], out["S3" + suffix] = rhs[0] / (6 * m0), rhs[1] / (6 * m0)
    return out


def cubic_from_rest_82_83(case: Case, gamma0: float = PAPER_GAMMA0) -> dict[str, float]:
    """R2, S2 by (82) and R3, S3 by (83) for a launch from rest at angle ``gamma0`` (rad).

    (82) is the limit v0 -> 0 of (79b); (83) drops the O(1/v0) term of (80), which does not
    vanish: it is the coefficient of no solution from rest (see :func:`gravturn.simulate` with a
    start from rest for the true series, which exists only at gamma*).
    """
    v, e = case.vehicle, case.environment
    cae, sae = v.thrust_cos_sin
    vec = np.array([cae * math.cos(gamma0) - sae * math.sin(gamma0),
                    sae * math.cos(gamma0) + cae * math.sin(gamma0)])   # (91)
    a = v.thrust / v.m0 * vec
    R2, S2 = a[0] / 2, (a[1] - e.g) / 2
    b = v.mass_flow * v.thrust / (3 * v.m0 ** 2) * vec
    return {"R2": R2, "S2": S2, "R3": b[0] / 2, "S3": b[1] / 2, "vector91": vec.tolist()}


# ------------------------------------------------------------------------------------------
# Method II as printed, eqs (26)-(40), (55)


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
        b11, b12, b21, b22, f11, f12, f21, f22 = _mats(case)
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
    from .series import arithmetic as ar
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
    from .series import radius as rad
    b11, b12, b21, b22, f11, f12, f21, f22 = _mats(case)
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


# ------------------------------------------------------------------------------------------
# Residuals of (16) and (25)


def to_method_variables(case: Case, state: np.ndarray, acc: np.ndarray) -> dict[str, float]:
    """chi, eta and their tau-derivatives, and beta, xi and their mu-derivatives, from a physical
    state (x, z, u, w) and acceleration (du/dt, dw/dt) (eqs 11, 15, 23, 24)."""
    la = case.launch
    ell, vs = case.environment.scale_height, case.v_star
    k = case.t_star  # dt/dtau = m0/c
    x, z, u, w = state
    ax, az = acc
    zeta = (z - la.z0) / ell
    zp, zpp = w / vs, k * k * az / ell
    chi, chip, chipp = (x - la.x0) / ell, u / vs, k * k * ax / ell
    eta = math.exp(zeta)
    xi = math.exp(-zeta)
    return {"chi": chi, "chi1": chip, "chi2": chipp, "eta": eta, "eta1": eta * zp,
            "eta2": eta * (zpp + zp * zp), "beta": chi, "beta1": -chip, "beta2": chipp,
            "xi": xi, "xi1": xi * zp, "xi2": xi * (zp * zp - zpp)}


def _res16(case, c, e, e1, c2, e2, G, printed, b11, b12, b21, b22, f11, f12, f21, f22, tau):
    a = case.a
    K = 1.0 - tau
    if printed:
        lhs = K * e * np.array([c2 * e, e2 * e - e1 ** 2 + a * e * e])
        vec = np.array([c, e1])
        rhs = G ** -0.5 * e ** 3 * (np.array([[b11, b12], [b21, b22]]) @ vec) \
            - G ** 0.5 * (np.array([[f11, f12], [f21, f22]]) @ vec)
    else:
        lhs = K * e * np.array([c2 * e * e, e2 * e - e1 ** 2 + a * e * e])
        vec = np.array([e * c, e1])
        rhs = e ** 3 * G ** -0.5 * (np.array([[b11, b12], [b21, b22]]) @ vec) \
            - G ** 0.5 * (np.array([[f11, f12], [f21, f22]]) @ vec)
    scale = np.maximum(np.abs(lhs), np.abs(rhs)).max()
    return (lhs - rhs) / scale


def _tau_of(case: Case, t: float) -> float:
    return case.vehicle.mass_flow * (t - case.launch.t0) / case.vehicle.m0


def residual_16(case: Case, t: float, state, acc, *, printed: bool = False) -> np.ndarray:
    """Residual of (16), printed or corrected, at time ``t`` for a physical state (x, z, u, w)
    and acceleration (du/dt, dw/dt); relative to the largest term (~1e-16 when satisfied)."""
    b = _mats(case)
    v = to_method_variables(case, state, acc)
    c, e, e1, c2, e2 = v["chi1"], v["eta"], v["eta1"], v["chi2"], v["eta2"]
    G = e1 ** 2 + e ** 2 * c ** 2
    return _res16(case, c, e, e1, c2, e2, G, printed, *b, _tau_of(case, t))


def residual_25(case: Case, t: float, state, acc, *, printed: bool = False) -> np.ndarray:
    """Residual of (25), printed or corrected, at time ``t`` (mu = 1 - c (t - t0)/m0); as
    :func:`residual_16`."""
    b11, b12, b21, b22, f11, f12, f21, f22 = _mats(case)
    v = to_method_variables(case, state, acc)
    mu = 1.0 - _tau_of(case, t)
    a = case.a
    bp, x, xp, bpp, xpp = v["beta1"], v["xi"], v["xi1"], v["beta2"], v["xi2"]
    H = xp ** 2 + x ** 2 * bp ** 2
    bm = np.array([[b11, b12], [b21, b22]])
    fm = np.array([[f11, f12], [f21, f22]])
    if printed:
        lhs = mu * np.array([-bpp * x, -xpp * x + xp ** 2 + a * x * x])
        vec = np.array([bp, xp])
    else:
        lhs = mu * np.array([x * x * bpp, -xpp * x + xp ** 2 + a * x * x])
        vec = np.array([-x * bp, xp])
    rhs = x * x * H ** -0.5 * (bm @ vec) - x * H ** 0.5 * (fm @ vec)
    scale = np.maximum(np.abs(lhs), np.abs(rhs)).max()
    return (lhs - rhs) / scale


# ------------------------------------------------------------------------------------------
# Tables 1-3


def _paper_case() -> Case:
    from .caseio import preset
    return preset("paper")


TABLE1_PRINTED = {
    "g": 9.81, "rho0": 1.225, "ell": 2.6e4, "T": 1.555e7, "c": 2.029e3, "m0_minus_m1": 2.841e5,
    "t1_minus_t0": 1.4e2, "m0": 7.77e5, "S": 3.76e1, "CD": 0.15, "CL": 0.10,
    "m_star": 1.198e6, "a": 5.533e1, "b": 1.129e2, "f": 7.706e-1, "t_star_minus_t0": 3.829e2,
    "v_star": 6.789e1, "b11": 1.128e2, "b12": -3.94, "b21": 3.94, "b22": 1.128e2,
    "f11": 0.118, "f12": 0.073, "f21": -0.073, "f22": 0.118,
}

TABLE2_PRINTED = {
    "X2": 3.85e1, "P0": 3.78, "Q0": -6.12, "P1": -1.80e2, "Q1": 2.17e2, "I3": 7.88e1,
    "u11": -1.88e4, "u12": -7.98e3, "R0": 0.0, "R1": 0.0, "S0": 0.0, "S1": 0.0,
    "R2": 6.82, "S2": 2.41, "R3": 5.94e-3, "S3": 6.37e-3, "u13": -1.88e4, "u14": -7.98e3,
}

TABLE3_PRINTED = {
    "u1": 5.35e3, "J3": 7.88e1, "one_minus_mu1": 0.366, "twoX2_tau1": 2.81e1, "u15": 5.35e3,
    "twoX2_vstar": 5.23e3, "twoR2_m0_over_c": 5.23e3, "u16": 5.35e3,
}


def table1(case: Case | None = None) -> dict[str, dict[str, float]]:
    """Table 1: inputs and calculated parameters, printed and computed."""
    case = case or _paper_case()
    v, e = case.vehicle, case.environment
    t = case.table1()
    computed = {
        "g": e.g, "rho0": e.rho0, "ell": e.scale_height, "T": v.thrust, "c": v.mass_flow,
        "m0_minus_m1": v.propellant_mass, "t1_minus_t0": case.burn_time, "m0": v.m0,
        "S": v.area, "CD": v.cd, "CL": v.cl, "m_star": t["m_star"], "a": t["a"], "b": t["b"],
        "f": t["f"], "t_star_minus_t0": t["t_star"], "v_star": t["v_star"],
        **{k: t[k] for k in ("b11", "b12", "b21", "b22", "f11", "f12", "f21", "f22")},
    }
    eqs = {"m_star": "(14b)", "a": "(12a)", "b": "(13b)", "f": "(14c)", "v_star": "(18a)",
           "t_star_minus_t0": "m0/c", "t1_minus_t0": "(m0 - m1)/c"}
    return {k: {"paper": TABLE1_PRINTED[k], "computed": computed[k],
                "equation": eqs.get(k, "(13a)" if k[0] == "b" and k[1:].isdigit()
                                    else "(14a)" if k[0] == "f" and k[1:].isdigit() else "input")}
            for k in TABLE1_PRINTED}


def _recipe_values(case: Case, *, simplified: bool, i3: float, j3: float,
                   gamma0: float = PAPER_GAMMA0) -> dict[str, float]:
    """Tables 2 and 3 by the paper's formulas, with the given choices of (75)/(74), I3, J3."""
    vs, mu1, tau1 = case.v_star, case.mu1, case.tau1
    m0c = case.t_star
    b11, b12, *_ = _mats(case)
    X2 = 0.5 * (b11 * math.cos(gamma0) + b12 * math.sin(gamma0))            # (72)-(73b)
    m2 = PrintedMethodII.from_case(case, simplified=simplified, u0=0.0, w0=0.0)
    P0, P1 = m2.P[0], m2.P[1]
    c3 = cubic_from_rest_82_83(case, gamma0)
    R2 = c3["R2"]
    u11 = vs * (P0 + 2 * P1 + i3)                                            # (66a)
    u12 = vs * (P0 + 2 * P1 + i3 - 2 * (P1 - X2) * tau1)                     # (66b)
    u13 = vs * (i3 + P0 + 2 * P1)                                            # (89a)
    u14 = u13 + tau1 * (2 * R2 * m0c - 2 * vs * P1)                          # (89b)
    u15 = 0.0 + vs * j3                                                      # (100a), R1 = 0
    u16 = u15 + tau1 * (2 * R2 * m0c - 2 * X2 * vs)                          # (100b)
    return {"X2": X2, "P0": P0, "Q0": m2.Q[0], "P1": P1, "Q1": m2.Q[1], "I3": i3, "u11": u11,
            "u12": u12, "R0": 0.0, "R1": 0.0, "S0": 0.0, "S1": 0.0, "R2": R2, "S2": c3["S2"],
            "R3": c3["R3"], "S3": c3["S3"], "u13": u13, "u14": u14, "J3": j3,
            "one_minus_mu1": 1 - mu1, "twoX2_tau1": 2 * X2 * tau1, "u15": u15,
            "twoX2_vstar": 2 * X2 * vs, "twoR2_m0_over_c": 2 * R2 * m0c, "u16": u16,
            "vector91": c3["vector91"]}


_MEANING2 = {
    "X2": ("(72)-(73b)", "tau^2 coefficient of method I's downrange for a start from rest along "
           "gamma0 = pi/4; from rest only gamma* = 85.917 deg has a solution (lift-off analysis)"),
    "P0": ("(33a)", "leading coefficient of the printed method II; the corrected (25) has no "
           "p = q = 1 solution (order-1 residual nonzero unless f12 = 0)"),
    "Q0": ("(33b)", "negative, so the paper's root H^(1/2) = Q0 < 0 is inconsistent (30)-(33)"),
    "P1": ("(75a)", "simplified (75a) drops b12, b21; the full (74) gives the corrected value"),
    "Q1": ("(75b)", "simplified (75b); the full (74) gives the corrected value"),
    "I3": ("(55c)", "the paper sets I3 = u1/v* (circular); corrected = (55c) evaluated with the "
           "printed method II coefficients (P1 by (74), P2, P3 by (38)-(39))"),
    "u11": ("(66a)", "recipe's lower envelope for I+II; not an achievable extreme"),
    "u12": ("(66b)", "recipe's other extreme for I+II"),
    "R0": ("(79a)", "launch from rest at the origin"), "R1": ("(79a)", "launch from rest"),
    "S0": ("(79a)", "launch from rest at the origin"), "S1": ("(79a)", "launch from rest"),
    "R2": ("(82),(92)", "half the initial horizontal acceleration for thrust along gamma0 = pi/4"),
    "S2": ("(82),(92)", "half the initial vertical acceleration for thrust along gamma0 = pi/4"),
    "R3": ("(83),(92)", "(83) drops the O(1/v0) term of (80); corrected = the true from-rest "
           "coefficient, which exists only at gamma* (85.917 deg)"),
    "S3": ("(83),(92)", "as R3; corrected = the true from-rest coefficient at gamma*"),
    "u13": ("(89a)", "recipe's extreme for III+II (equals u11)"),
    "u14": ("(89b)", "recipe's other extreme for III+II (equals u12 by (102a))"),
}
_MEANING3 = {
    "u1": ("Table 3", "the target horizontal burn-out velocity"),
    "J3": ("(101b)", "the paper sets J3 = u1/v* (circular); corrected = (101a), the lowest-order "
           "value of the series (93c)"),
    "one_minus_mu1": ("(54)", "burned mass fraction at burn-out tau1"),
    "twoX2_tau1": ("(101a)", "lowest-order J3 from the method I series"),
    "u15": ("(100a)", "with the circular J3 it returns the target itself for any u1 (so (103) "
            "proves nothing); corrected = v* times (101a): what the recipe predicts"),
    "twoX2_vstar": ("(102a)", "equal to 2 R2 m0/c identically (initial acceleration)"),
    "twoR2_m0_over_c": ("(102a)", "equal to 2 X2 v* identically"),
    "u16": ("(100b)", "equals u15 by (102a); corrected with the corrected u15"),
}


def _true_from_rest(case: Case) -> dict[str, float]:
    from .dynamics import I_GSTAR, pack, with_gamma_star
    from .flight import rest_direction
    from .series import liftoff
    prm = pack(case).copy()
    v = case.vehicle
    prm = with_gamma_star(prm, rest_direction(case, v.thrust, v.alpha_deg, v.eps_deg))
    C = liftoff.rest_series(prm, case.launch.x0, case.launch.z0, 4)
    return {"R2": C[0, 2], "S2": C[1, 2], "R3": C[0, 3], "S3": C[1, 3],
            "gamma_star_deg": math.degrees(prm[I_GSTAR])}


def _tables23(case: Case | None = None, u1: float = PAPER_U1):
    case = case or _paper_case()
    vs = case.v_star
    paper = _recipe_values(case, simplified=True, i3=u1 / vs, j3=u1 / vs)
    m2_full = PrintedMethodII.from_case(case, simplified=False, u0=0.0, w0=0.0)
    i3_series = m2_full.burnout_constants_55(case.mu1)["I3"]
    j3_lowest = paper["twoX2_tau1"]
    corr = _recipe_values(case, simplified=False, i3=i3_series, j3=j3_lowest)
    rest = _true_from_rest(case)
    return case, paper, corr, rest


def table2(case: Case | None = None, u1: float = PAPER_U1) -> dict[str, dict[str, Any]]:
    """Table 2 by the paper's formulas (gamma0 = pi/4, simplified (75), I3 = u1/v*), with the
    corrected values where a formula differs, the equation numbers and the meaning."""
    case, paper, corr, rest = _tables23(case, u1)
    corrected: dict[str, float | None] = {k: None for k in TABLE2_PRINTED}
    corrected.update(P1=corr["P1"], Q1=corr["Q1"], I3=corr["I3"], u11=corr["u11"],
                     u12=corr["u12"], u13=corr["u13"], u14=corr["u14"], R3=rest["R3"],
                     S3=rest["S3"])
    return {k: {"paper": TABLE2_PRINTED[k], "computed": paper[k], "corrected": corrected[k],
                "equation": _MEANING2[k][0], "meaning": _MEANING2[k][1]} for k in TABLE2_PRINTED}


def table3(case: Case | None = None, u1: float = PAPER_U1) -> dict[str, dict[str, Any]]:
    """Table 3 (I + III) by the paper's formulas, with the corrected values where they differ."""
    case, paper, corr, _ = _tables23(case, u1)
    paper = dict(paper, u1=u1)
    corrected: dict[str, float | None] = {k: None for k in TABLE3_PRINTED}
    corrected.update(J3=corr["J3"], u15=corr["u15"], u16=corr["u16"])
    return {k: {"paper": TABLE3_PRINTED[k], "computed": paper[k], "corrected": corrected[k],
                "equation": _MEANING3[k][0], "meaning": _MEANING3[k][1]} for k in TABLE3_PRINTED}


# ------------------------------------------------------------------------------------------
# Errata with the numbers that prove them


def _regular_case() -> Case:
    from .caseio import preset
    return preset("paper-regular")


def _state_and_acc(case: Case, t: float):
    from .dynamics import pack, rhs
    from .simulate import simulate
    traj = simulate(case, "III", tol=1e-13)
    s = traj(t)
    y = np.array([s.x, s.z, s.u, s.w])
    out = np.empty(4)
    rhs(t, y, pack(case), out)
    return y, out[2:]


def _method2_at(traj, mu: float) -> tuple[float, float]:
    """xi and dxi/dmu at ``mu`` from the stored series of a method II trajectory (its last
    segment containing ``mu``): the corrected (25) solved by gravturn, not the paper's (40)."""
    for piece in reversed(traj.pieces):
        if piece.kind != "series" or piece.code != 2:
            continue
        for (s0, h, _), C in zip(piece.SEG[::-1], piece.COEF[::-1]):
            if min(s0, s0 + h) - 1e-12 <= mu <= max(s0, s0 + h) + 1e-12:
                d = mu - s0
                poly = np.polynomial.polynomial
                return (float(poly.polyval(d, C[1])),
                        float(poly.polyval(d, poly.polyder(C[1]))))
    raise ValueError(f"no method II segment contains mu = {mu}")


def _recipe_n2(case: Case, m2: PrintedMethodII, gamma0: float = PAPER_GAMMA0) -> dict[str, float]:
    """A1, A2 of (68) with Table 2's coefficients: X2 by (73b), P1 as in ``m2``, P2 by
    (38)-(39), and X3 = R3 (m0/c)^3/ell with R3 by (83) (method I's coefficients are method
    III's rescaled, X_n = R_n (m0/c)^n/ell, the relation the paper uses for n = 2 in (102a)-(102d);
    (22a) itself is singular at v0 = 0)."""
    b11, b12, *_ = _mats(case)
    X2 = 0.5 * (b11 * math.cos(gamma0) + b12 * math.sin(gamma0))
    X3 = cubic_from_rest_82_83(case, gamma0)["R3"] * case.t_star ** 3 / case.environment.scale_height
    P1, P2 = m2.P[1], m2.P[2]
    A1 = 2 * X2 - 6 * P2 - 2 * P1
    A2 = 3 * (P2 + X3)
    return {"X2": X2, "X3": X3, "A1": A1, "A2": A2}


def errata(case: Case | None = None) -> list[dict[str, Any]]:
    """The known errata of the paper, each with the numbers that show it.

    Each entry is ``{"equation", "what", "evidence"}``; ``evidence`` holds the numbers (by
    gravturn's formulas: the printed expression evaluated beside the corrected one, or the
    equations of motion solved by the series recurrences) that prove the entry, or is empty for a
    typographical entry that needs none.  ``case`` is the paper's vehicle (Table 1) unless given;
    the checks of a regular start use the ``paper-regular`` preset (50 m/s at 80 deg).
    docs/errata.md lists the same entries with the same numbers.
    """
    reg = _regular_case()
    paper_case = case or _paper_case()
    m1 = method1_low_orders(reg)
    c3 = method3_cubic(reg)
    from .simulate import simulate
    from .series import continuation as cont
    from .dynamics import pack
    from .series import method1
    C = np.zeros((4, 5))
    W = np.zeros((cont.NWORK, 6))
    vs = reg.v_star
    ell_r = reg.environment.scale_height
    method1.coefficients(0.0, np.array([0.0, 1.0, reg.launch.u0 / vs, reg.launch.w0 / vs]), 4,
                         pack(reg), C, W)
    r19p = eq19_order1(reg, C[0, 2], C[1, 2], C[0, 3], C[1, 3], printed=True)
    r19c = eq19_order1(reg, C[0, 2], C[1, 2], C[0, 3], C[1, 3], printed=False)
    s19 = solve_eq19_order1(reg, printed=True)
    y60, a60 = _state_and_acc(reg, 60.0)
    r16p = residual_16(reg, 60.0, y60, a60, printed=True)
    r16c = residual_16(reg, 60.0, y60, a60, printed=False)
    r25p = residual_25(reg, 60.0, y60, a60, printed=True)
    r25c = residual_25(reg, 60.0, y60, a60, printed=False)
    P, Q, rad25 = printed_25_series(paper_case, order=24)
    m2 = PrintedMethodII.from_case(paper_case, simplified=True, u0=0.0, w0=0.0)
    m2f = PrintedMethodII.from_case(paper_case, simplified=False, u0=0.0, w0=0.0)
    rest = _true_from_rest(paper_case)
    c83 = cubic_from_rest_82_83(paper_case, PAPER_GAMMA0)
    c83s = cubic_from_rest_82_83(paper_case, math.radians(rest["gamma_star_deg"]))
    b11, b12, *_ = _mats(paper_case)
    traj = simulate(reg, "III")
    b = traj.burnout
    xi1, dxi1 = _method2_at(simulate(reg, "II", tol=1e-13), reg.mu1)
    gs = global_series(reg, "III", 30)
    u1s = {}
    for u1 in (1000.0, PAPER_U1, 9000.0):
        p = _recipe_values(paper_case, simplified=True, i3=u1 / paper_case.v_star,
                           j3=u1 / paper_case.v_star)
        u1s[str(u1)] = {"u15": float(p["u15"]), "u16": float(p["u16"])}
    t2v = _recipe_values(paper_case, simplified=True, i3=PAPER_U1 / paper_case.v_star,
                         j3=PAPER_U1 / paper_case.v_star)
    # the recipe's matching time (65) = (88) with Table 2's numbers (I3 = u1/v* cancels u1)
    tau2_65 = (m2.P[0] + 2 * m2.P[1]) / (2 * (m2.P[1] - t2v["X2"]))
    n2 = _recipe_n2(paper_case, m2)
    mu1 = paper_case.mu1
    ell = paper_case.environment.scale_height
    I2_75 = m2.burnout_constants_55(mu1)["I2"]
    I2_74 = m2f.burnout_constants_55(mu1)["I2"]
    z1_true = simulate(paper_case, "III").burnout.z
    m2_no_cross = PrintedMethodII.from_case(paper_case, simplified=False, u0=0.0, w0=0.0,
                                           drop_b12_b21=True)
    u0r, w0r = reg.launch.u0, reg.launch.w0
    return [
        {"equation": "(8)-(10)", "what": "the third derivatives are printed with two dots: the "
         "left of (8) and of (9) and the cubic term of (10) must read x''', z''' (d^3/dt^3); read "
         "as printed, the t^3 coefficient of (10) would be z''0/6 = S2/3 instead of S3",
         "evidence": {"case": "paper-regular", "computed_by": "(7) and (80) evaluated",
                      "R2_over_3": c3["R2"] / 3, "R3_eq80": c3["R3"],
                      "S2_over_3": c3["S2"] / 3, "S3_eq80": c3["S3"]}},
        {"equation": "(9)", "what": "second row counts u0^2 z''0 twice; (80) is right",
         "evidence": {"case": "paper-regular", "S3_printed_9": c3["S3_printed"],
                      "S3_eq80": c3["S3"], "S3_recurrence": _s3_recurrence(reg)}},
        {"equation": "(15b)", "what": "zeta' = eta'/eta (printed eta'/eta')", "evidence": {}},
        {"equation": "(16)", "what": "not equivalent to (12b): the first row needs chi'' eta^2 "
         "and both right-hand sides [eta chi'; eta'] instead of [chi'; eta']",
         "evidence": {"case": "paper-regular", "t_s": 60.0, "residual_printed": r16p.tolist(),
                      "residual_corrected": r16c.tolist()}},
        {"equation": "(18c)", "what": "exp((z - z0)/ell) = 1 + (t - t0) w0/ell + ...: the "
         "printed form lacks the 1 (it gives 0 at t0)", "evidence": {"at_t0_printed": 0.0,
                                                                     "at_t0_true": 1.0}},
        {"equation": "(19a), (19b)", "what": "inherit the error of (16): the left of (19a) needs "
         "(1 + w0 tau/v*)^3 (printed squared) and the first component of both vectors "
         "(1 + w0 tau/v*)(u0/v* + 2 X2 tau) (printed u0/v* + 2 X2 tau); with the true X2..Z3 "
         "the printed tau^1 balance is not zero, and solved for X3 it gives the printed (22a)",
         "evidence": {"case": "paper-regular", "computed_by": "(19a,b) expanded to order tau "
                      "with X2..Z3 of gravturn's method I recurrence",
                      "tau1_residual_printed": [float(r19p[0, 1]), float(r19p[1, 1])],
                      "tau1_residual_corrected": [float(r19c[0, 1]), float(r19c[1, 1])],
                      "X3_from_printed_19a": s19["X3"], "Z3_from_printed_19b": s19["Z3"],
                      "X3_true": float(C[0, 3]), "Z3_true": float(C[1, 3])}},
        {"equation": "(21a)", "what": "v_+ is v*", "evidence": {"X2": m1["X2"]}},
        {"equation": "(22a)", "what": "6 X3 lacks -2 X2 w0/v* + (u0 w0/v*^2)(b11 v*/v0 - f11 v0/v*)",
         "evidence": {"case": "paper-regular", "X3_printed": m1["X3_printed"],
                      "X3_corrected": m1["X3"], "X3_recurrence": C[0, 3]}},
        {"equation": "(22b)", "what": "its last line must use b21, b22, f21, f22, plus "
         "(u0 w0/v*^2)(b21 v*/v0 - f21 v0/v*)",
         "evidence": {"case": "paper-regular", "Z3_printed": m1["Z3_printed"],
                      "Z3_corrected": m1["Z3"], "Z3_recurrence": C[1, 3]}},
        {"equation": "(24e)", "what": "zeta' = xi'/xi (printed xi'/xi'), d/dmu", "evidence": {}},
        {"equation": "(25)", "what": "not equivalent to (12b): first row xi^2 beta'', vector "
         "[-xi beta'; xi'] instead of [beta'; xi']",
         "evidence": {"case": "paper-regular", "t_s": 60.0, "residual_printed": r25p.tolist(),
                      "residual_corrected": r25c.tolist()}},
        {"equation": "(28a), (28b)", "what": "in the text before (28a) beta' = -dchi/dtau "
         "(printed -dx/dtau, which is ell times larger and has the unit m), and xi' = "
         "-d(1/eta)/dtau (printed garbled as -d(1(eta)/dtau)",
         "evidence": {"case": "paper-regular", "computed_by": "u0/v*, m0 u0/c, w0/v* at launch",
                      "minus_dchi_dtau": -u0r / vs,
                      "minus_dx_dtau_m": -u0r * reg.t_star, "xi_prime_w0_over_vstar": w0r / vs}},
        {"equation": "(30)-(33)", "what": "need H^(1/2) = Q0 < 0, an inconsistent root",
         "evidence": {"Q0": m2.Q[0]}},
        {"equation": "(36)", "what": "(Q0 P0 mu)^2, not (Q0 P1 mu)^2", "evidence": {}},
        {"equation": "(38)-(39)", "what": "contradict the ODE: the printed (25) itself fixes P2, "
         "Q2 (its formal series has the P1, Q1 of the full (74), so (38)-(39) are compared on that "
         "basis; with the simplified (75) they give the *_with_75 values)",
         "evidence": {"computed_by": "(38)-(39) solved; the printed (25) expanded about mu = 0 "
                      "to order 24", "P2_38_39_with_74": m2f.P[2], "Q2_38_39_with_74": m2f.Q[2],
                      "P2_38_39_with_75": m2.P[2], "Q2_38_39_with_75": m2.Q[2],
                      "P2_from_25": P[2], "Q2_from_25": Q[2], "radius_in_mu_printed_25": rad25,
                      "mu_range_used": [paper_case.mu1, 1.0]}},
        {"equation": "(40), (55b)", "what": "the paper's 4-term method II (P0..Q3 by (33), (75), "
         "(38)-(39), from rest) puts burn-out under ground: I2 = exp(-z1/ell) > 1",
         "evidence": {"computed_by": "(55b) summed; true z1 by method III from rest",
                      "I2_with_75": I2_75, "z1_m_with_75": -ell * math.log(I2_75),
                      "z1_m_with_74": -ell * math.log(I2_74),
                      "z1_m_true_from_rest_at_gamma_star": z1_true}},
        {"equation": "(48)", "what": "L_N prod_{n=1}^{N} (N roots)", "evidence": {}},
        {"equation": "(53b)", "what": "the sign is +: w = +v* e^(z/ell) sum Q_n (n+1) mu^n; carries "
         "into (55d), (56d), (57d), (59)-(61), (85d), (86). Evaluated at burn-out on gravturn's "
         "method II series of xi(mu) (the corrected (25)), the printed (53b) -v* xi'/xi gives -w1",
         "evidence": {"case": "paper-regular", "computed_by": "xi, dxi/dmu at mu1 from "
                      "gravturn's method II series; true w1 by method III", "w1_true": b.w,
                      "w1_by_printed_53b": -vs * dxi1 / xi1,
                      "w1_by_53b_with_plus": vs * dxi1 / xi1}},
        {"equation": "(57d)-(60)", "what": "sum n Z_n tau^(n-1)", "evidence": {}},
        {"equation": "(62)", "what": "tau2, not t2", "evidence": {}},
        {"equation": "(65), (88)", "what": "with Table 2's numbers (I3 = u1/v*, so u1 cancels) the "
         "recipe's matching time is outside the burn (58a,b), which the paper does not say",
         "evidence": {"computed_by": "(65) with P0 (33a), P1 (75a), X2 (73b)", "tau2": tau2_65, "t2_s": tau2_65 * paper_case.t_star,
                      "tau1": paper_case.tau1, "t1_s": paper_case.burn_time}},
        {"equation": "(69b)-(70)", "what": "positivity of the root needs A2 > 0; and A0 A2 < 0 "
         "does not put the root in the burn range (65) either: with Table 2's coefficients "
         "(X3 = R3 (m0/c)^3/ell from (83)) A2 > 0 and every A0 < 0 gives a root above -A1/A2 > 1",
         "evidence": {"computed_by": "(68) with P1 (75a), P2 (38)-(39), X2 (73b)",
                      "A1": n2["A1"], "A2": n2["A2"], "X3": n2["X3"],
                      "tau2_lower_bound": -n2["A1"] / n2["A2"], "tau1": paper_case.tau1}},
        {"equation": "(74)-(75)", "what": "(75) is (74) with b12 = b21 = 0, which the paper calls "
         "negligible; they move P1 and Q1 by about 3 %, beyond Table 2's three digits",
         "evidence": {"computed_by": "(75) evaluated; (74) solved as a 2x2 linear system",
                      "P1_75": m2.P[1], "P1_74": m2f.P[1], "Q1_75": m2.Q[1], "Q1_74": m2f.Q[1],
                      "P1_74_without_b12_b21": m2_no_cross.P[1],
                      "Q1_74_without_b12_b21": m2_no_cross.Q[1],
                      "P1_change_percent": 100 * (m2.P[1] / m2f.P[1] - 1),
                      "Q1_change_percent": 100 * (m2.Q[1] / m2f.Q[1] - 1)}},
        {"equation": "Table 1", "what": "the unit of g is m/s^2 (printed m/s); T/c = "
         f"{paper_case.vehicle.exhaust_velocity:.0f} m/s (Isp ~ "
         f"{paper_case.vehicle.exhaust_velocity / 9.80665:.0f} s) is not physical for a chemical "
         "stage", "evidence": {"ideal_delta_v": paper_case.ideal_delta_v}},
        {"equation": "Table 1 (matrix heading)", "what": "the column of b11..b22 is headed "
         "'trust': thrust (b_ij is the thrust matrix (13a), b11 = b cos(alpha + eps))",
         "evidence": {"b11": b11, "b_cos_alpha": paper_case.b
                      * math.cos(math.radians(paper_case.vehicle.alpha_deg
                                              + paper_case.vehicle.eps_deg))}},
        {"equation": "Table 2 footnote", "what": "gamma0 = pi/4 (eq 73a), not pi/2",
         "evidence": {"X2_pi_over_4": 0.5 * (b11 * math.cos(math.pi / 4) + b12 * math.sin(math.pi / 4)),
                      "X2_pi_over_2": 0.5 * b12, "X2_printed": TABLE2_PRINTED["X2"]}},
        {"equation": "(83)", "what": "valid only at gamma*, and even there not the coefficient of "
         "a solution from rest (drops the O(1/v0) term of (80))",
         "evidence": {"R3_83_pi_over_4": c83["R3"], "S3_83_pi_over_4": c83["S3"],
                      "R3_83_gamma_star": c83s["R3"], "S3_83_gamma_star": c83s["S3"],
                      "R3_true_gamma_star": rest["R3"], "S3_true_gamma_star": rest["S3"],
                      "gamma_star_deg": rest["gamma_star_deg"]}},
        {"equation": "Section 5.1", "what": "after (83): 'at time t = 0 m/s' is t = t0 = 0 s",
         "evidence": {}},
        {"equation": "Section 5.3 (u12 = u13)", "what": "u11 (66a) and u13 (89a) coincide: "
         "u11 = u13 (printed u12 = u13, false)",
         "evidence": {"u11": t2v["u11"], "u12": t2v["u12"], "u13": t2v["u13"]}},
        {"equation": "Section 5.3 (u14 != u11 (66b))", "what": "(66b) is u12, not u11; and u14 "
         "is not distinct from it: u14 = u12 exactly, since 2 R2 m0/c = 2 X2 v* (102a)",
         "evidence": {"u12": t2v["u12"], "u14": t2v["u14"], "twoX2_vstar": t2v["twoX2_vstar"],
                      "twoR2_m0_over_c": t2v["twoR2_m0_over_c"]}},
        {"equation": "Section 5.3 ((66a) uses different parameters)", "what": "(66b): (89b) "
         "and (66b) give the same u12 = u14 from different parameters (R2 m0/c against X2 v*); "
         "(66a) and (89a) are the same formula v*(P0 + 2 P1 + I3)", "evidence": {}},
        {"equation": "(97)", "what": "w1 (vertical velocity), printed u1", "evidence": {}},
        {"equation": "(101b), Section 4.3", "what": "circular: I3 = J3 = u1/v*, so (103) holds "
         "for any u1 and u11..u16 are not achievable extremes",
         "evidence": {"u15_u16_for_u1": u1s}},
        {"equation": "(106)-(109)", "what": "(106) needs the exponent n+1 of (26a), (31a), (40a); "
         "then (108) gives C0 = sum_{n>=0} P_n, C1 = -sum (n+1) P_n, i.e. (27a), (28a). (109a) "
         "sums from n = 1 and drops P0, contradicting (27a) (sum_{n>=1} P_n = -P0 by it); (109b) "
         "equals (28a) only through (27a), so with (109a) in its place it misses (28a) by P0",
         "evidence": {"computed_by": "Table 2's P0..P3 ((33), (75), (38)-(39)) summed",
                      "P0": m2.P[0], "sum_n_ge_1_P_n": float(sum(m2.P[1:])),
                      "sum_n_ge_0_P_n": float(sum(m2.P))}},
        {"equation": "Section 7 (I and III)", "what": "swaps I and III: 'the two trajectories I in "
         "(10) and III in (18b), (18c)' ((10) is method III, (18b,c) method I), 'converge more "
         "rapidly for short (10) and long (18b), (18c) time respectively' after 'I and III', and "
         "'Since the trajectories I and II are matched ...' is I and III", "evidence": {}},
        {"equation": "Section 7 (I+II in Section 5)", "what": "'would then lead to the same result "
         "as the TPBVP in the case I+II in Section 5': I+III in Section 6 (Section 5 is III+II; "
         "the single value (102b) is I+III's)", "evidence": {}},
        {"equation": "Introduction", "what": "swaps the descriptions of methods I and II",
         "evidence": {}},
        {"equation": "Sections 2.1-2.3 ('both series converge')", "what": "a single series about "
         "launch diverges after a few seconds: it must be continued step by step",
         "evidence": {"case": "paper-regular", "radius_about_t0_s": gs.radius_s,
                      "burn_time_s": reg.burn_time}},
    ]


def _s3_recurrence(case: Case) -> float:
    from .dynamics import pack
    from .series import continuation as cont
    from .series import method3
    C = np.zeros((4, 5))
    W = np.zeros((cont.NWORK, 6))
    la = case.launch
    method3.coefficients(0.0, np.array([la.x0, la.z0, la.u0, la.w0]), 4, pack(case), C, W)
    return float(C[1, 3])


def reproduce(case: Case | None = None) -> dict[str, Any]:
    """Everything ``gravturn paper --json`` prints: Tables 1-3 and the errata."""
    return {"table1": table1(case), "table2": table2(case), "table3": table3(case),
            "errata": errata(case)}
