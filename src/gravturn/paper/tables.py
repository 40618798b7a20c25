"""Tables 1-3 of the paper recomputed from its own formulas, beside the printed values.

Table 1 (inputs and derived parameters), Table 2 (the recipe for I+II and III+II from rest at
gamma0 = pi/4) and Table 3 (I+III), each entry with the printed value, the value the paper's
formulas give, the corrected value where a formula is wrong, its equation number and meaning.
"""

from __future__ import annotations

import math
from typing import Any

from ..caseio import preset
from ..dynamics import I_GSTAR
from ..flight import rest_prm
from ..model import Case
from ..series import liftoff
from .formulas import PAPER_GAMMA0, PAPER_U1, cubic_from_rest_82_83, matrices
from .method2 import PrintedMethodII

__all__ = ["table1", "table2", "table3", "recipe_values", "true_from_rest", "paper_case",
           "regular_case", "TABLE1_PRINTED", "TABLE2_PRINTED", "TABLE3_PRINTED"]


def paper_case() -> Case:
    """The paper's vehicle of Table 1, launched from rest (the ``paper`` preset)."""
    return preset("paper")


def regular_case() -> Case:
    """The paper's vehicle started at 50 m/s and 80 deg (the ``paper-regular`` preset)."""
    return preset("paper-regular")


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
    case = case or paper_case()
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


def recipe_values(case: Case, *, simplified: bool, i3: float, j3: float,
                   gamma0: float = PAPER_GAMMA0) -> dict[str, float]:
    """Tables 2 and 3 by the paper's formulas, with the given choices of (75)/(74), I3, J3."""
    vs, mu1, tau1 = case.v_star, case.mu1, case.tau1
    m0c = case.t_star
    b11, b12, *_ = matrices(case)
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


def true_from_rest(case: Case) -> dict[str, float]:
    """The true coefficients R2, S2, R3, S3 of a start from rest (which exists only along
    gamma*, the lift-off analysis) and gamma* in degrees, for the corrected Table 2."""
    prm = rest_prm(case)
    C = liftoff.rest_series(prm, case.launch.x0, case.launch.z0, 4)
    return {"R2": C[0, 2], "S2": C[1, 2], "R3": C[0, 3], "S3": C[1, 3],
            "gamma_star_deg": math.degrees(prm[I_GSTAR])}


def _tables23(case: Case | None = None, u1: float = PAPER_U1):
    case = case or paper_case()
    vs = case.v_star
    paper = recipe_values(case, simplified=True, i3=u1 / vs, j3=u1 / vs)
    m2_full = PrintedMethodII.from_case(case, simplified=False, u0=0.0, w0=0.0)
    i3_series = m2_full.burnout_constants_55(case.mu1)["I3"]
    j3_lowest = paper["twoX2_tau1"]
    corr = recipe_values(case, simplified=False, i3=i3_series, j3=j3_lowest)
    rest = true_from_rest(case)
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
