"""The known errata of the paper, as a table: each entry its equation, what is wrong and the
small function that computes the numbers proving it.

An entry is registered, in the order ``gravturn paper`` prints it, by :func:`erratum` (on its
evidence function) or :func:`typo` (a typographical entry that needs no numbers); the functions
draw what they share from :class:`gravturn.paper.evidence.ErrataInputs`.  docs/errata.md lists
the same entries with the same numbers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

from ..global_series import global_series
from ..model import Case
from ..simulation import simulate
from .evidence import RESIDUAL_TIME_S, ErrataInputs
from .formulas import PAPER_GAMMA0, PAPER_U1, cubic_from_rest_82_83
from .formulas import eq19_order1, solve_eq19_order1
from .method2 import PrintedMethodII
from .residuals import residual_16, residual_25
from .tables import TABLE2_PRINTED

__all__ = ["errata", "Erratum", "ERRATA"]

Evidence = Callable[[ErrataInputs], dict[str, Any]]


@dataclass(frozen=True)
class Erratum:
    """One erratum: the equation (or place), what is wrong and how to compute its numbers.

    Attributes
    ----------
    equation : str
        The equation number(s) or the place in the paper.
    what : str or callable
        The error and its correction; a callable of :class:`ErrataInputs` where the text quotes
        numbers of the case.
    evidence : callable, optional
        The numbers that prove the entry, from :class:`ErrataInputs`; none for a typo.
    """

    equation: str
    what: str | Callable[[ErrataInputs], str]
    evidence: Evidence | None = None

    def entry(self, q: ErrataInputs) -> dict[str, Any]:
        """``{"equation", "what", "evidence"}`` for the inputs ``q``."""
        what = self.what(q) if callable(self.what) else self.what
        return {"equation": self.equation, "what": what,
                "evidence": self.evidence(q) if self.evidence else {}}


#: Every erratum, in the paper's order (as ``gravturn paper`` prints them).
ERRATA: list[Erratum] = []


def erratum(equation: str, what: str | Callable[[ErrataInputs], str]):
    """Register the decorated evidence function as the erratum of ``equation``."""
    def register(fn: Evidence) -> Evidence:
        ERRATA.append(Erratum(equation, what, fn))
        return fn
    return register


def typo(equation: str, what: str) -> None:
    """Register a typographical erratum, which needs no numbers."""
    ERRATA.append(Erratum(equation, what))


def errata(case: Case | None = None) -> list[dict[str, Any]]:
    """The known errata of the paper, each with the numbers that show it.

    Each entry is ``{"equation", "what", "evidence"}``; ``evidence`` holds the numbers (by
    gravturn's formulas: the printed expression evaluated beside the corrected one, or the
    equations of motion solved by the series recurrences) that prove the entry, or is empty for a
    typographical entry that needs none.  ``case`` is the paper's vehicle (Table 1) unless given;
    the checks of a regular start use the ``paper-regular`` preset (50 m/s at 80 deg).
    docs/errata.md lists the same entries with the same numbers.
    """
    q = ErrataInputs(case)
    return [e.entry(q) for e in ERRATA]


def _residuals(q: ErrataInputs, residual: Callable[..., Any]) -> dict[str, Any]:
    """The printed and corrected residual of (16) or (25) on the regular flight."""
    y, acc = q.state_and_acc
    t = RESIDUAL_TIME_S
    return {"case": "paper-regular", "t_s": t,
            "residual_printed": residual(q.reg, t, y, acc, printed=True).tolist(),
            "residual_corrected": residual(q.reg, t, y, acc, printed=False).tolist()}


# ------------------------------------------------------------------------------------------
# Method III, (7)-(10); method I, (15)-(22)


@erratum("(8)-(10)", "the third derivatives are printed with two dots: the left of (8) and of "
         "(9) and the cubic term of (10) must read x''', z''' (d^3/dt^3); read as printed, the "
         "t^3 coefficient of (10) would be z''0/6 = S2/3 instead of S3")
def _third_derivatives(q: ErrataInputs) -> dict[str, Any]:
    c3 = q.c3
    return {"case": "paper-regular", "computed_by": "(7) and (80) evaluated",
            "R2_over_3": c3["R2"] / 3, "R3_eq80": c3["R3"],
            "S2_over_3": c3["S2"] / 3, "S3_eq80": c3["S3"]}


@erratum("(9)", "second row counts u0^2 z''0 twice; (80) is right")
def _eq9(q: ErrataInputs) -> dict[str, Any]:
    return {"case": "paper-regular", "S3_printed_9": q.c3["S3_printed"],
            "S3_eq80": q.c3["S3"], "S3_recurrence": q.s3_recurrence}


typo("(15b)", "zeta' = eta'/eta (printed eta'/eta')")


@erratum("(16)", "not equivalent to (12b): the first row needs chi'' eta^2 and both right-hand "
         "sides [eta chi'; eta'] instead of [chi'; eta']")
def _eq16(q: ErrataInputs) -> dict[str, Any]:
    return _residuals(q, residual_16)


@erratum("(18c)", "exp((z - z0)/ell) = 1 + (t - t0) w0/ell + ...: the printed form lacks the 1 "
         "(it gives 0 at t0)")
def _eq18c(q: ErrataInputs) -> dict[str, Any]:
    return {"at_t0_printed": 0.0, "at_t0_true": 1.0}


@erratum("(19a), (19b)", "inherit the error of (16): the left of (19a) needs (1 + w0 tau/v*)^3 "
         "(printed squared) and the first component of both vectors (1 + w0 tau/v*)(u0/v* + 2 "
         "X2 tau) (printed u0/v* + 2 X2 tau); with the true X2..Z3 the printed tau^1 balance is "
         "not zero, and solved for X3 it gives the printed (22a)")
def _eq19(q: ErrataInputs) -> dict[str, Any]:
    C = q.coef1
    r19p = eq19_order1(q.reg, C[0, 2], C[1, 2], C[0, 3], C[1, 3], printed=True)
    r19c = eq19_order1(q.reg, C[0, 2], C[1, 2], C[0, 3], C[1, 3], printed=False)
    s19 = solve_eq19_order1(q.reg, printed=True)
    return {"case": "paper-regular", "computed_by": "(19a,b) expanded to order tau with X2..Z3 "
            "of gravturn's method I recurrence",
            "tau1_residual_printed": [float(r19p[0, 1]), float(r19p[1, 1])],
            "tau1_residual_corrected": [float(r19c[0, 1]), float(r19c[1, 1])],
            "X3_from_printed_19a": s19["X3"], "Z3_from_printed_19b": s19["Z3"],
            "X3_true": float(C[0, 3]), "Z3_true": float(C[1, 3])}


@erratum("(21a)", "v_+ is v*")
def _eq21a(q: ErrataInputs) -> dict[str, Any]:
    return {"X2": q.m1["X2"]}


@erratum("(22a)", "6 X3 lacks -2 X2 w0/v* + (u0 w0/v*^2)(b11 v*/v0 - f11 v0/v*)")
def _eq22a(q: ErrataInputs) -> dict[str, Any]:
    return {"case": "paper-regular", "X3_printed": q.m1["X3_printed"],
            "X3_corrected": q.m1["X3"], "X3_recurrence": q.coef1[0, 3]}


@erratum("(22b)", "its last line must use b21, b22, f21, f22, plus "
         "(u0 w0/v*^2)(b21 v*/v0 - f21 v0/v*)")
def _eq22b(q: ErrataInputs) -> dict[str, Any]:
    return {"case": "paper-regular", "Z3_printed": q.m1["Z3_printed"],
            "Z3_corrected": q.m1["Z3"], "Z3_recurrence": q.coef1[1, 3]}


# ------------------------------------------------------------------------------------------
# Method II, (24)-(57)


typo("(24e)", "zeta' = xi'/xi (printed xi'/xi'), d/dmu")


@erratum("(25)", "not equivalent to (12b): first row xi^2 beta'', vector [-xi beta'; xi'] "
         "instead of [beta'; xi']")
def _eq25(q: ErrataInputs) -> dict[str, Any]:
    return _residuals(q, residual_25)


@erratum("(28a), (28b)", "in the text before (28a) beta' = -dchi/dtau (printed -dx/dtau, which "
         "is ell times larger and has the unit m), and xi' = -d(1/eta)/dtau (printed garbled as "
         "-d(1(eta)/dtau)")
def _eq28(q: ErrataInputs) -> dict[str, Any]:
    reg = q.reg
    vs, u0, w0 = reg.v_star, reg.launch.u0, reg.launch.w0
    return {"case": "paper-regular", "computed_by": "u0/v*, m0 u0/c, w0/v* at launch",
            "minus_dchi_dtau": -u0 / vs, "minus_dx_dtau_m": -u0 * reg.t_star,
            "xi_prime_w0_over_vstar": w0 / vs}


@erratum("(30)-(33)", "need H^(1/2) = Q0 < 0, an inconsistent root")
def _eq30_33(q: ErrataInputs) -> dict[str, Any]:
    return {"Q0": q.m2.Q[0]}


typo("(36)", "(Q0 P0 mu)^2, not (Q0 P1 mu)^2")


@erratum("(38)-(39)", "contradict the ODE: the printed (25) itself fixes P2, Q2 (its formal "
         "series has the P1, Q1 of the full (74), so (38)-(39) are compared on that basis; with "
         "the simplified (75) they give the *_with_75 values)")
def _eq38_39(q: ErrataInputs) -> dict[str, Any]:
    P, Q, rad25 = q.series25
    m2, m2f = q.m2, q.m2_full
    return {"computed_by": "(38)-(39) solved; the printed (25) expanded about mu = 0 to order 24",
            "P2_38_39_with_74": m2f.P[2], "Q2_38_39_with_74": m2f.Q[2],
            "P2_38_39_with_75": m2.P[2], "Q2_38_39_with_75": m2.Q[2],
            "P2_from_25": P[2], "Q2_from_25": Q[2], "radius_in_mu_printed_25": rad25,
            "mu_range_used": [q.paper.mu1, 1.0]}


@erratum("(40), (55b)", "the paper's 4-term method II (P0..Q3 by (33), (75), (38)-(39), from "
         "rest) puts burn-out under ground: I2 = exp(-z1/ell) > 1")
def _eq40_55b(q: ErrataInputs) -> dict[str, Any]:
    mu1, ell = q.paper.mu1, q.paper.environment.scale_height
    I2_75 = q.m2.burnout_constants_55(mu1)["I2"]
    I2_74 = q.m2_full.burnout_constants_55(mu1)["I2"]
    return {"computed_by": "(55b) summed; true z1 by method III from rest",
            "I2_with_75": I2_75, "z1_m_with_75": -ell * math.log(I2_75),
            "z1_m_with_74": -ell * math.log(I2_74),
            "z1_m_true_from_rest_at_gamma_star": simulate(q.paper, "III").burnout.z}


typo("(48)", "L_N prod_{n=1}^{N} (N roots)")


@erratum("(53b)", "the sign is +: w = +v* e^(z/ell) sum Q_n (n+1) mu^n; carries into (55d), "
         "(56d), (57d), (59)-(61), (85d), (86). Evaluated at burn-out on gravturn's method II "
         "series of xi(mu) (the corrected (25)), the printed (53b) -v* xi'/xi gives -w1")
def _eq53b(q: ErrataInputs) -> dict[str, Any]:
    vs = q.reg.v_star
    xi1, dxi1 = q.method2_at_burnout()
    return {"case": "paper-regular", "computed_by": "xi, dxi/dmu at mu1 from gravturn's method II "
            "series; true w1 by method III", "w1_true": simulate(q.reg, "III").burnout.w,
            "w1_by_printed_53b": -vs * dxi1 / xi1, "w1_by_53b_with_plus": vs * dxi1 / xi1}


typo("(57d)-(60)", "sum n Z_n tau^(n-1)")
typo("(62)", "tau2, not t2")


# ------------------------------------------------------------------------------------------
# The recipe, (62)-(75); the tables


@erratum("(65), (88)", "with Table 2's numbers (I3 = u1/v*, so u1 cancels) the recipe's "
         "matching time is outside the burn (58a,b), which the paper does not say")
def _eq65_88(q: ErrataInputs) -> dict[str, Any]:
    # the recipe's matching time (65) = (88) with Table 2's numbers (I3 = u1/v* cancels u1)
    m2 = q.m2
    tau2 = (m2.P[0] + 2 * m2.P[1]) / (2 * (m2.P[1] - q.table2_values["X2"]))
    return {"computed_by": "(65) with P0 (33a), P1 (75a), X2 (73b)", "tau2": tau2,
            "t2_s": tau2 * q.paper.t_star, "tau1": q.paper.tau1, "t1_s": q.paper.burn_time}


@erratum("(69b)-(70)", "positivity of the root needs A2 > 0; and A0 A2 < 0 does not put the root "
         "in the burn range (65) either: with Table 2's coefficients (X3 = R3 (m0/c)^3/ell from "
         "(83)) A2 > 0 and every A0 < 0 gives a root above -A1/A2 > 1")
def _eq69_70(q: ErrataInputs) -> dict[str, Any]:
    n2 = q.recipe_n2()
    return {"computed_by": "(68) with P1 (75a), P2 (38)-(39), X2 (73b)",
            "A1": n2["A1"], "A2": n2["A2"], "X3": n2["X3"],
            "tau2_lower_bound": -n2["A1"] / n2["A2"], "tau1": q.paper.tau1}


@erratum("(74)-(75)", "(75) is (74) with b12 = b21 = 0, which the paper calls negligible; they "
         "move P1 and Q1 by about 3 %, beyond Table 2's three digits")
def _eq74_75(q: ErrataInputs) -> dict[str, Any]:
    m2, m2f = q.m2, q.m2_full
    m2_no_cross = PrintedMethodII.from_case(q.paper, simplified=False, u0=0.0, w0=0.0,
                                           drop_b12_b21=True)
    return {"computed_by": "(75) evaluated; (74) solved as a 2x2 linear system",
            "P1_75": m2.P[1], "P1_74": m2f.P[1], "Q1_75": m2.Q[1], "Q1_74": m2f.Q[1],
            "P1_74_without_b12_b21": m2_no_cross.P[1], "Q1_74_without_b12_b21": m2_no_cross.Q[1],
            "P1_change_percent": 100 * (m2.P[1] / m2f.P[1] - 1),
            "Q1_change_percent": 100 * (m2.Q[1] / m2f.Q[1] - 1)}


def _table1_what(q: ErrataInputs) -> str:
    ve = q.paper.vehicle.exhaust_velocity
    return (f"the unit of g is m/s^2 (printed m/s); T/c = {ve:.0f} m/s (Isp ~ {ve / 9.80665:.0f} "
            "s) is not physical for a chemical stage")


@erratum("Table 1", _table1_what)
def _table1(q: ErrataInputs) -> dict[str, Any]:
    return {"ideal_delta_v": q.paper.ideal_delta_v}


@erratum("Table 1 (matrix heading)", "the column of b11..b22 is headed 'trust': thrust (b_ij is "
         "the thrust matrix (13a), b11 = b cos(alpha + eps))")
def _table1_heading(q: ErrataInputs) -> dict[str, Any]:
    v = q.paper.vehicle
    return {"b11": q.b11_b12[0],
            "b_cos_alpha": q.paper.b * math.cos(math.radians(v.alpha_deg + v.eps_deg))}


@erratum("Table 2 footnote", "gamma0 = pi/4 (eq 73a), not pi/2")
def _table2_footnote(q: ErrataInputs) -> dict[str, Any]:
    b11, b12 = q.b11_b12
    return {"X2_pi_over_4": 0.5 * (b11 * math.cos(math.pi / 4) + b12 * math.sin(math.pi / 4)),
            "X2_pi_over_2": 0.5 * b12, "X2_printed": TABLE2_PRINTED["X2"]}


@erratum("(83)", "valid only at gamma*, and even there not the coefficient of a solution from "
         "rest (drops the O(1/v0) term of (80))")
def _eq83(q: ErrataInputs) -> dict[str, Any]:
    rest = q.rest
    c83 = cubic_from_rest_82_83(q.paper, PAPER_GAMMA0)
    c83s = cubic_from_rest_82_83(q.paper, math.radians(rest["gamma_star_deg"]))
    return {"R3_83_pi_over_4": c83["R3"], "S3_83_pi_over_4": c83["S3"],
            "R3_83_gamma_star": c83s["R3"], "S3_83_gamma_star": c83s["S3"],
            "R3_true_gamma_star": rest["R3"], "S3_true_gamma_star": rest["S3"],
            "gamma_star_deg": rest["gamma_star_deg"]}


typo("Section 5.1", "after (83): 'at time t = 0 m/s' is t = t0 = 0 s")


@erratum("Section 5.3 (u12 = u13)", "u11 (66a) and u13 (89a) coincide: u11 = u13 (printed "
         "u12 = u13, false)")
def _u12_u13(q: ErrataInputs) -> dict[str, Any]:
    t2v = q.table2_values
    return {"u11": t2v["u11"], "u12": t2v["u12"], "u13": t2v["u13"]}


@erratum("Section 5.3 (u14 != u11 (66b))", "(66b) is u12, not u11; and u14 is not distinct from "
         "it: u14 = u12 exactly, since 2 R2 m0/c = 2 X2 v* (102a)")
def _u14_u11(q: ErrataInputs) -> dict[str, Any]:
    t2v = q.table2_values
    return {"u12": t2v["u12"], "u14": t2v["u14"], "twoX2_vstar": t2v["twoX2_vstar"],
            "twoR2_m0_over_c": t2v["twoR2_m0_over_c"]}


typo("Section 5.3 ((66a) uses different parameters)", "(66b): (89b) and (66b) give the same "
     "u12 = u14 from different parameters (R2 m0/c against X2 v*); (66a) and (89a) are the same "
     "formula v*(P0 + 2 P1 + I3)")
typo("(97)", "w1 (vertical velocity), printed u1")


@erratum("(101b), Section 4.3", "circular: I3 = J3 = u1/v*, so (103) holds for any u1 and "
         "u11..u16 are not achievable extremes")
def _eq101b(q: ErrataInputs) -> dict[str, Any]:
    u1s = {}
    for u1 in (1000.0, PAPER_U1, 9000.0):
        p = q.recipe_for(u1)
        u1s[str(u1)] = {"u15": float(p["u15"]), "u16": float(p["u16"])}
    return {"u15_u16_for_u1": u1s}


@erratum("(106)-(109)", "(106) needs the exponent n+1 of (26a), (31a), (40a); then (108) gives "
         "C0 = sum_{n>=0} P_n, C1 = -sum (n+1) P_n, i.e. (27a), (28a). (109a) sums from n = 1 and "
         "drops P0, contradicting (27a) (sum_{n>=1} P_n = -P0 by it); (109b) equals (28a) only "
         "through (27a), so with (109a) in its place it misses (28a) by P0")
def _eq106_109(q: ErrataInputs) -> dict[str, Any]:
    P = q.m2.P
    return {"computed_by": "Table 2's P0..P3 ((33), (75), (38)-(39)) summed",
            "P0": P[0], "sum_n_ge_1_P_n": float(sum(P[1:])), "sum_n_ge_0_P_n": float(sum(P))}


# ------------------------------------------------------------------------------------------
# The text


typo("Section 7 (I and III)", "swaps I and III: 'the two trajectories I in (10) and III in "
     "(18b), (18c)' ((10) is method III, (18b,c) method I), 'converge more rapidly for short (10) "
     "and long (18b), (18c) time respectively' after 'I and III', and 'Since the trajectories I "
     "and II are matched ...' is I and III")
typo("Section 7 (I+II in Section 5)", "'would then lead to the same result as the TPBVP in the "
     "case I+II in Section 5': I+III in Section 6 (Section 5 is III+II; the single value (102b) "
     "is I+III's)")
typo("Introduction", "swaps the descriptions of methods I and II")


@erratum("Sections 2.1-2.3 ('both series converge')", "a single series about launch diverges "
         "after a few seconds: it must be continued step by step")
def _single_series(q: ErrataInputs) -> dict[str, Any]:
    gs = global_series(q.reg, "III", 30)
    return {"case": "paper-regular", "radius_about_t0_s": gs.radius_s,
            "burn_time_s": q.reg.burn_time}
