"""The paper's printed formulas for methods I and III, by equation number, as printed and corrected.

Method I's low orders (21)-(22) and the order-tau balance (19a,b) they come from; method III's
cubic (7)-(10) and its lift-off forms (79)-(83); the paper's constants for Tables 2 and 3 and the
thrust and drag matrices (13a), (14a) every printed formula uses.
"""

from __future__ import annotations

import math

import numpy as np

from ..model import Case, cos_sin_deg

__all__ = ["method1_low_orders", "eq19_order1", "solve_eq19_order1", "method3_cubic",
           "cubic_from_rest_82_83", "matrices", "PAPER_U1", "PAPER_GAMMA0"]

#: The paper's target horizontal velocity at burn-out (Tables 2, 3), m/s.
PAPER_U1 = 5350.0
#: The launch angle used for Tables 2 and 3, eq (73a) (the Table 2 footnote's pi/2 is a typo).
PAPER_GAMMA0 = math.pi / 4


def matrices(case: Case) -> tuple[float, float, float, float, float, float, float, float]:
    """The thrust matrix (13a) and the drag matrix (14a) of ``case``, flat:
    ``b11, b12, b21, b22, f11, f12, f21, f22``."""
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
    b11, b12, b21, b22, f11, f12, f21, f22 = matrices(case)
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
    b11, b12, b21, b22, f11, f12, f21, f22 = matrices(case)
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
