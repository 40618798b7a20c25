"""The known errata of the paper, each with the numbers that prove it.

docs/errata.md lists the same entries with the same numbers.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..dynamics import pack, rhs
from ..global_series import global_series
from ..model import Case
from ..series import continuation as cont
from ..series import method1, method3
from ..simulate import simulate
from .formulas import (PAPER_GAMMA0, PAPER_U1, cubic_from_rest_82_83, eq19_order1, matrices,
                       method1_low_orders, method3_cubic, solve_eq19_order1)
from .method2 import PrintedMethodII, printed_25_series
from .residuals import residual_16, residual_25
from .tables import TABLE2_PRINTED, recipe_values, regular_case, true_from_rest
from .tables import paper_case as default_paper_case

__all__ = ["errata"]


def _state_and_acc(case: Case, t: float):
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
    b11, b12, *_ = matrices(case)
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
    reg = regular_case()
    paper_case = case or default_paper_case()
    m1 = method1_low_orders(reg)
    c3 = method3_cubic(reg)
    C = np.zeros((4, 5))
    W = np.zeros((cont.NWORK, 6))
    vs = reg.v_star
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
    rest = true_from_rest(paper_case)
    c83 = cubic_from_rest_82_83(paper_case, PAPER_GAMMA0)
    c83s = cubic_from_rest_82_83(paper_case, math.radians(rest["gamma_star_deg"]))
    b11, b12, *_ = matrices(paper_case)
    traj = simulate(reg, "III")
    b = traj.burnout
    xi1, dxi1 = _method2_at(simulate(reg, "II", tol=1e-13), reg.mu1)
    gs = global_series(reg, "III", 30)
    u1s = {}
    for u1 in (1000.0, PAPER_U1, 9000.0):
        p = recipe_values(paper_case, simplified=True, i3=u1 / paper_case.v_star,
                           j3=u1 / paper_case.v_star)
        u1s[str(u1)] = {"u15": float(p["u15"]), "u16": float(p["u16"])}
    t2v = recipe_values(paper_case, simplified=True, i3=PAPER_U1 / paper_case.v_star,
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
    C = np.zeros((4, 5))
    W = np.zeros((cont.NWORK, 6))
    la = case.launch
    method3.coefficients(0.0, np.array([la.x0, la.z0, la.u0, la.w0]), 4, pack(case), C, W)
    return float(C[1, 3])
