"""The paper's printed formulas (gravturn.paper): Tables 1-3, the errata, the global series."""

import functools
import json
import re
import math
import warnings

import numpy as np
import pytest
import sympy as sp

import gravturn as gt
from gravturn import global_series as gt_global
from gravturn import paper
from gravturn.cli import main
from gravturn.dynamics import pack
from gravturn.global_series import BeyondRadiusWarning, global_series
from gravturn.series import continuation as cont

import truth

# Tables 2 and 3 as printed in the paper (3 significant figures).
TABLE2 = {"X2": 3.85e1, "P0": 3.78, "Q0": -6.12, "P1": -1.80e2, "Q1": 2.17e2, "I3": 7.88e1,
          "u11": -1.88e4, "u12": -7.98e3, "R2": 6.82, "S2": 2.41, "R3": 5.94e-3, "S3": 6.37e-3,
          "u13": -1.88e4, "u14": -7.98e3}
TABLE3 = {"u1": 5.35e3, "J3": 7.88e1, "one_minus_mu1": 0.366, "twoX2_tau1": 2.81e1,
          "u15": 5.35e3, "twoX2_vstar": 5.23e3, "twoR2_m0_over_c": 5.23e3, "u16": 5.35e3}
# shared/reference/vectors.json "paper_tables_2_3_gamma0_pi4" (sympy re-derivation)
REF2 = {"X2": 38.491718835748884, "P0": 3.781285070345972, "Q0": -6.12479692209338,
        "P1": -179.86012576355589, "Q1": 216.55693334755762, "I3": 78.7987640747621,
        "u11": -18816.286018610324, "u12": -7975.233410706284, "R2": 6.824372264460652,
        "S2": 2.4132432819678886, "R3": 0.005940219358468753, "S3": 0.006370105370704781,
        "u13": -18816.286018610324, "u14": -7975.233410706285}
REF3 = {"J3": 78.7987640747621, "one_minus_mu1": 0.36563706563706566,
        "twoX2_tau1": 28.147998252860383, "u15": 5350.0, "twoX2_vstar": 5226.749383426246,
        "twoR2_m0_over_c": 5226.749383426246, "u16": 5350.0}
P1_FULL_74, Q1_FULL_74 = -184.8112816362059, 208.66400766752253   # vectors.json
LOWEST_ORDER_U15 = 1911.093307376315                                # vectors.json J3a_times_vstar


def _three_sig(x):
    return float(f"{x:.2e}")


def test_table2_matches_paper_to_3_significant_figures():
    t = paper.table2()
    for k, printed in TABLE2.items():
        assert _three_sig(t[k]["computed"]) == pytest.approx(printed, rel=1e-12), k
        assert t[k]["computed"] == pytest.approx(REF2[k], rel=1e-10), k


def test_table3_matches_paper_to_3_significant_figures():
    t = paper.table3()
    for k, printed in TABLE3.items():
        assert _three_sig(t[k]["computed"]) == pytest.approx(printed, rel=1e-12), k
        if k in REF3:
            assert t[k]["computed"] == pytest.approx(REF3[k], rel=1e-10), k


def test_corrected_values():
    t2, t3 = paper.table2(), paper.table3()
    assert t2["P1"]["corrected"] == pytest.approx(P1_FULL_74, rel=1e-10)
    assert t2["Q1"]["corrected"] == pytest.approx(Q1_FULL_74, rel=1e-10)
    assert t2["R3"]["corrected"] == pytest.approx(-1.3806e-2, rel=1e-4)
    assert t2["S3"]["corrected"] == pytest.approx(9.2179e-3, rel=1e-4)
    assert t3["u15"]["corrected"] == pytest.approx(LOWEST_ORDER_U15, rel=1e-12)
    for k in ("X2", "P0", "Q0", "R2", "S2"):
        assert t2[k]["corrected"] is None


def test_identity_102a():
    """X2 v* = R2 m0/c (both the initial horizontal acceleration), to rounding."""
    case = gt.preset("paper")
    for g0 in (math.pi / 4, 0.3, 1.2):
        X2 = 0.5 * (case.b_ij[0][0] * math.cos(g0) + case.b_ij[0][1] * math.sin(g0))
        R2 = paper.cubic_from_rest_82_83(case, g0)["R2"]
        assert X2 * case.v_star == pytest.approx(R2 * case.t_star, rel=1e-14)


@pytest.mark.parametrize("name", ["paper-regular", "alt"])
def test_method1_coefficients_are_method3_rescaled_at_every_order(name):
    """X_n = R_n (m0/c)^n / ell: chi(tau) is x(t)/ell with tau = c t/m0."""
    case = gt.preset("paper-regular") if name == "paper-regular" else \
        gt.case_from_dict(truth.case_dict(alpha_deg=-3.0, eps_deg=1.0, cl=0.3, speed=700.0,
                                          gamma_deg=55.0))
    N = 25
    la = case.launch
    C3 = np.zeros((4, N + 1))
    C1 = np.zeros((4, N + 1))
    W = np.zeros((cont.NWORK, N + 2))
    cont.method_coefficients(cont.METHOD_III, 0.0, np.array([la.x0, la.z0, la.u0, la.w0]), N,
                             pack(case), C3, W)
    vs = case.v_star
    cont.method_coefficients(cont.METHOD_I, 0.0, np.array([0.0, 1.0, la.u0 / vs, la.w0 / vs]), N,
                             pack(case), C1, W)
    ell, k = case.environment.scale_height, case.t_star
    R = C3[0] * k ** np.arange(N + 1) / ell
    for n in range(1, N):
        # rounding grows with the order; an accidentally small coefficient is judged against
        # the size of its neighbours
        size = max(abs(R[n]), math.sqrt(abs(R[n - 1] * R[n + 1])))
        assert abs(C1[0, n] - R[n]) <= 1e-8 * size, n
        if n <= 8:
            assert C1[0, n] == pytest.approx(R[n], rel=1e-12), n


def _taylor_coefficient(expr, tau, k):
    """The tau^k coefficient of ``expr`` at tau = 0: its k-th derivative there over k! (sympy;
    the same number as ``sp.series(expr, tau, 0, k + 1).removeO().coeff(tau, k)``, twenty times
    faster: test_taylor_coefficient_is_the_series_coefficient, in the slow set, checks it)."""
    return sp.expand(sp.diff(expr, tau, k).subs(tau, 0) / math.factorial(k))


def _series_coefficient(expr, tau, k):
    """The tau^k coefficient of ``expr`` by sympy's series expansion."""
    return sp.expand(sp.series(expr, tau, 0, k + 1).removeO()).coeff(tau, k)


@functools.lru_cache(maxsize=None)
def _sympy_low_orders(case, coefficient=_taylor_coefficient):
    """X2, Z2, X3, Z3 from the corrected (16) by sympy, with the case's numbers substituted
    (an independent derivation: sympy expands, gravturn's recurrences are not used)."""
    la = case.launch
    F = lambda v: sp.Float(v, 30)  # noqa: E731
    tau = sp.symbols("tau")
    X2, X3, Z2, Z3 = sp.symbols("X2 X3 Z2 Z3")
    vs, a = F(case.v_star), F(case.a)
    b = sp.Matrix(2, 2, [F(v) for v in sum(case.b_ij, ())])
    f = sp.Matrix(2, 2, [F(v) for v in sum(case.f_ij, ())])
    chi = F(la.u0) / vs * tau + X2 * tau ** 2 + X3 * tau ** 3
    eta = 1 + F(la.w0) / vs * tau + Z2 * tau ** 2 + Z3 * tau ** 3
    cp, ep = sp.diff(chi, tau), sp.diff(eta, tau)
    G = ep ** 2 + eta ** 2 * cp ** 2
    vec = sp.Matrix([eta * cp, ep])
    lhs = (1 - tau) * eta * sp.Matrix([sp.diff(chi, tau, 2) * eta ** 2,
                                       sp.diff(eta, tau, 2) * eta - ep ** 2 + a * eta ** 2])
    res = lhs - (eta ** 3 * G ** sp.Rational(-1, 2) * b * vec - G ** sp.Rational(1, 2) * f * vec)
    c0, c1 = ([coefficient(res[i], tau, k) for i in range(2)] for k in (0, 1))
    s0 = sp.solve(c0, [X2, Z2], dict=True)[0]
    s1 = sp.solve([c.subs(s0) for c in c1], [X3, Z3], dict=True)[0]
    return float(s0[X2]), float(s0[Z2]), float(s1[X3]), float(s1[Z3])


@pytest.mark.parametrize("kw", [
    dict(alpha_deg=2.0, speed=50.0, gamma_deg=80.0),
    dict(alpha_deg=-4.0, eps_deg=2.0, cl=0.3, speed=400.0, gamma_deg=60.0),
    dict(alpha_deg=7.0, cl=0.2, speed=30.0, gamma_deg=88.0),
])
def test_eq22_printed_is_wrong_corrected_matches_sympy_and_recurrence(kw):
    case = gt.case_from_dict(truth.case_dict(**kw))
    la = case.launch
    X2, Z2, X3, Z3 = _sympy_low_orders(case)
    m = paper.method1_low_orders(case)
    assert m["X2"] == pytest.approx(X2, rel=1e-12)
    assert m["Z2"] == pytest.approx(Z2, rel=1e-12)
    assert m["X3"] == pytest.approx(X3, rel=1e-10)
    assert m["Z3"] == pytest.approx(Z3, rel=1e-10)
    C = np.zeros((4, 5))
    W = np.zeros((cont.NWORK, 6))
    vs = case.v_star
    cont.method_coefficients(cont.METHOD_I, 0.0, np.array([0.0, 1.0, la.u0 / vs, la.w0 / vs]), 4,
                             pack(case), C, W)
    assert C[0, 3] == pytest.approx(m["X3"], rel=1e-10) and C[1, 3] == pytest.approx(m["Z3"], rel=1e-10)
    assert abs(m["X3_printed"] - m["X3"]) > 1e-4 * abs(m["X3"])
    assert abs(m["Z3_printed"] - m["Z3"]) > 1e-4 * abs(m["Z3"])


@pytest.mark.slow  # sp.series, 20x slower than the derivatives the tests above take
def test_taylor_coefficient_is_the_series_coefficient():
    """The derivatives at tau = 0 of the tests above give sympy's series coefficients."""
    case = gt.preset("paper-regular")
    by_series = _sympy_low_orders(case, _series_coefficient)
    assert _sympy_low_orders(case) == pytest.approx(by_series, rel=1e-15)


def test_eq22_reference_numbers():
    m = paper.method1_low_orders(gt.preset("paper-regular"))
    # shared/reference/vectors.json case_A
    assert m["X3"] == pytest.approx(143.629, abs=5e-4) and m["X3_printed"] == pytest.approx(143.156, abs=5e-4)
    assert m["Z3"] == pytest.approx(17.7069, abs=5e-5) and m["Z3_printed"] == pytest.approx(1295.9, abs=0.05)


@pytest.mark.parametrize("t", [0.5, 20.0, 60.0, 139.0])
def test_corrected_16_and_25_hold_on_an_independent_trajectory(t):
    d = truth.case_dict(alpha_deg=-3.0, eps_deg=1.5, cl=0.25, gamma_deg=84.0)
    case = gt.case_from_dict(d)
    _, _, _, sol = truth.integrate(d)
    y = sol(t)
    acc = truth.rhs_matrix_form(d)(t, y)[2:]
    assert np.max(np.abs(paper.residual_16(case, t, y, acc))) < 1e-12
    assert np.max(np.abs(paper.residual_25(case, t, y, acc))) < 1e-12
    # the printed forms agree with (12b) only where eta = xi = 1 (at the launch altitude)
    wrong = 1e-3 if t >= 60.0 else 1e-7
    assert np.max(np.abs(paper.residual_16(case, t, y, acc, printed=True))) > wrong
    assert np.max(np.abs(paper.residual_25(case, t, y, acc, printed=True))) > wrong


def test_printed_method2():
    case = gt.preset("paper")
    simp = paper.PrintedMethodII.from_case(case, simplified=True, u0=0.0, w0=0.0)
    full = paper.PrintedMethodII.from_case(case, simplified=False, u0=0.0, w0=0.0)
    assert simp.P[:2] == pytest.approx((REF2["P0"], REF2["P1"]), rel=1e-12)
    assert simp.Q[:2] == pytest.approx((REF2["Q0"], REF2["Q1"]), rel=1e-12)
    assert full.P[1] == pytest.approx(P1_FULL_74, rel=1e-12)
    assert full.Q[1] == pytest.approx(Q1_FULL_74, rel=1e-12)
    # (38)-(39) reproduce the launch conditions by construction
    beta, xi = full.trajectory_40(1.0)
    assert beta == pytest.approx(0.0, abs=1e-9) and xi == pytest.approx(1.0, rel=1e-12)


def test_printed_25_series_contradicts_38_39_and_has_a_tiny_radius():
    case = gt.preset("paper")
    P, Q, radius = paper.printed_25_series(case, order=30)
    assert P[1] == pytest.approx(P1_FULL_74, rel=1e-10) and Q[1] == pytest.approx(Q1_FULL_74, rel=1e-10)
    assert P[2] == pytest.approx(2606.5, abs=0.1) and Q[2] == pytest.approx(866.3, abs=0.1)  # docs/errata.md (38)-(39)
    full = paper.PrintedMethodII.from_case(case, simplified=False, u0=0.0, w0=0.0)
    assert abs(full.P[2] - P[2]) > 100.0 and abs(full.Q[2] - Q[2]) > 100.0
    assert radius < 0.02 and 1 - case.mu1 > 10 * radius


def test_corrected_25_has_no_p_equals_1_expansion():
    """With the corrected (25) the order-1 balance of beta = P0 mu, xi = Q0 mu fails (f12 != 0)."""
    case = gt.preset("paper")
    (b11, b12), (b21, b22) = case.b_ij
    (f11, f12), (f21, f22) = case.f_ij
    det = f11 * f22 - f12 * f21
    Q0 = -f11 / det
    # lowest order of the corrected (25) with beta ~ P0 mu, xi ~ Q0 mu (H^(1/2) ~ |Q0|):
    # row 1: 0 = Q0^2 mu^2 [ (b11 (-Q0 P0 mu) + ...)/|Q0| ] - Q0 mu |Q0| (f11 (-Q0 P0 mu) + f12 Q0)
    lead1 = -Q0 * abs(Q0) * (f12 * Q0)          # the mu^1 term of the right-hand side, row 1
    assert abs(lead1) > 1.0


def test_eq83_is_not_the_from_rest_coefficient():
    case = gt.preset("paper")
    c = paper.cubic_from_rest_82_83(case, math.radians(85.91727854491666))
    assert c["R3"] == pytest.approx(0.00031654252649569226, rel=1e-9)   # vectors.json R3_eq83
    assert c["S3"] == pytest.approx(0.008704266154566308, rel=1e-9)
    tr = gt.simulate(case)
    first = tr.pieces[0].COEF[0]
    assert first[0, 3] == pytest.approx(-0.013806212156259563, rel=1e-9)  # the true one
    assert abs(first[0, 3] - c["R3"]) > 0.01


def test_global_series_radius_and_warning():
    case = gt.preset("paper-regular")
    for m in ("III", "I", "II"):
        gs = global_series(case, m, 30)
        assert gs.radius_s == pytest.approx(truth.RADIUS_CASE_A, rel=2e-3)
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            gs(2.0)                                   # inside: no warning
        with pytest.warns(BeyondRadiusWarning, match="beyond its estimated radius"):
            gs(10.0)
        assert gs.warnings


def test_global_series_converge_inside_diverge_outside():
    case = gt.preset("paper-regular")
    d = truth.case_dict(alpha_deg=2.0)
    _, _, _, sol = truth.integrate(d)
    gs = global_series(case, "III", 40)
    inside = [truth.rel_err(gs.truncated(N)(3.0).as_array(), sol(3.0)) for N in (10, 20, 40)]
    assert inside[0] > inside[1] > inside[2] and inside[2] < 1e-11
    with pytest.warns(BeyondRadiusWarning):
        outside = [truth.rel_err(gs.truncated(N)(30.0).as_array(), sol(30.0)) for N in (10, 20, 40)]
    assert outside[0] < outside[1] < outside[2] and outside[0] > 1.0


def test_paper_re_exports_the_global_series():
    """``gravturn.paper`` keeps the global series' names, now at home in gravturn.global_series."""
    assert (paper.global_series, paper.GlobalSeries, paper.BeyondRadiusWarning) == \
        (global_series, gt_global.GlobalSeries, BeyondRadiusWarning)


def test_errata_list_has_the_numbers():
    errs = {e["equation"]: e for e in paper.errata()}
    for eq in ("(9)", "(16)", "(22a)", "(22b)", "(25)", "(38)-(39)", "(53b)", "(83)",
               "Table 2 footnote", "(101b), Section 4.3"):
        assert eq in errs
    assert errs["(22b)"]["evidence"]["Z3_printed"] == pytest.approx(1295.92, abs=0.01)
    assert max(abs(v) for v in errs["(16)"]["evidence"]["residual_corrected"]) < 1e-12
    u = errs["(101b), Section 4.3"]["evidence"]["u15_u16_for_u1"]
    assert all(v["u15"] == pytest.approx(float(k)) for k, v in u.items())


def test_cli_paper_json(capsys):
    assert main(["paper", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert set(d) == {"table1", "table2", "table3", "errata"}
    for k in ("X2", "P0", "Q0", "P1", "Q1", "I3", "u11", "u12", "R2", "S2", "R3", "S3", "u13", "u14"):
        assert set(d["table2"][k]) >= {"paper", "computed", "corrected"}
    for k in ("J3", "u15", "u16"):
        assert set(d["table3"][k]) >= {"paper", "computed", "corrected"}
    assert set(d["table1"]["m_star"]) >= {"paper", "computed"}


def test_cli_paper_text(capsys):
    assert main(["paper"]) == 0
    out = capsys.readouterr().out
    assert "Table 2" in out and "-184.811" in out and "1911.09" in out and "(22b)" in out


# ------------------------------------------------------------------------------------------
# The errata of issue 16: each number recomputed here without gravturn.paper's code (sympy,
# mpmath, or the printed formula evaluated directly from Table 1's inputs), then compared with
# what paper.errata() (and so `gravturn paper`) prints.

def _errata():
    return {e["equation"]: e["evidence"] for e in paper.errata()}


@pytest.fixture(scope="module")
def errs():
    return _errata()


def _table1_derived(d=None):
    """Table 1's derived parameters from the inputs, written out again ((12a), (13), (14), (18a))."""
    d = d or truth.case_dict(**{k: v for k, v in truth.CASE_A.items() if k != "burnout"})
    e, v = d["environment"], d["vehicle"]
    m0, c, ell, T = v["m0"], v["mass_flow"], e["scale_height"], v["thrust"]
    out = {"m0": m0, "c": c, "ell": ell, "T": T, "g": e["g"], "vs": c * ell / m0,
           "t_star": m0 / c, "a": m0 ** 2 * e["g"] / (c ** 2 * ell), "b": m0 * T / (c ** 2 * ell),
           "f": e["rho0"] * v["area"] * ell / (2 * m0), "mu1": 1 - v["propellant_mass"] / m0,
           "burn_time": v["propellant_mass"] / c}
    return d, out


def _launch_uw(d):
    la = d["launch"]
    g0 = math.radians(la["gamma_deg"])
    return la["speed"] * math.cos(g0), la["speed"] * math.sin(g0)


def test_erratum_8_10_third_derivatives_by_sympy(errs):
    """(10) read as printed has the t^3 coefficient z''0/6; the true one is z'''0/6 (sympy's chain
    rule on eq (1), independent of (80) and of the recurrences)."""
    d, p = _table1_derived()
    v, e = d["vehicle"], d["environment"]
    t, z, u, w = sp.symbols("t z u w")
    al, ae = sp.rad(sp.Float(v["alpha_deg"], 30)), sp.rad(sp.Float(v["alpha_deg"] + v["eps_deg"], 30))
    Tm = sp.Float(v["thrust"], 30) * sp.Matrix([[sp.cos(ae), -sp.sin(ae)], [sp.sin(ae), sp.cos(ae)]])
    Fm = sp.Matrix([[sp.cos(al), sp.sin(al)], [sp.sin(al), -sp.cos(al)]]) * \
        sp.Matrix([[v["cd"], v["cl"]], [v["cl"], -v["cd"]]])
    m = v["m0"] - v["mass_flow"] * t
    sv = sp.sqrt(u ** 2 + w ** 2)
    rho = e["rho0"] * sp.exp(-z / e["scale_height"])
    acc = (Tm * sp.Matrix([u, w]) / sv - rho * v["area"] * sv / 2 * Fm * sp.Matrix([u, w])) / m
    ax, az = acc[0], acc[1] - e["g"]
    u0, w0 = _launch_uw(d)
    at0 = {t: 0, z: 0, u: u0, w: w0}
    jerk = [sp.diff(q, t) + sp.diff(q, z) * w + sp.diff(q, u) * ax + sp.diff(q, w) * az
            for q in (ax, az)]
    R2, S2 = float(ax.subs(at0)) / 2, float(az.subs(at0)) / 2
    R3, S3 = float(jerk[0].subs(at0)) / 6, float(jerk[1].subs(at0)) / 6
    ev = errs["(8)-(10)"]
    assert ev["R2_over_3"] == pytest.approx(R2 / 3, rel=1e-12)
    assert ev["S2_over_3"] == pytest.approx(S2 / 3, rel=1e-12)
    assert ev["R3_eq80"] == pytest.approx(R3, rel=1e-10)
    assert ev["S3_eq80"] == pytest.approx(S3, rel=1e-10)
    assert abs(S2 / 3 - S3) > 1.0          # the double-dot reading is not a misprint of S3


def test_erratum_19_printed_balance_by_sympy(errs):
    """(19a,b) as printed, expanded by sympy with the true X2..Z3 (from the corrected (16), also
    by sympy): the tau^1 coefficients are not zero, and (19a) solved for X3 is the printed (22a)."""
    case = gt.preset("paper-regular")
    X2, Z2, X3, Z3 = _sympy_low_orders(case)
    la = case.launch
    F = lambda q: sp.Float(q, 30)  # noqa: E731
    tau, x3 = sp.symbols("tau x3")
    vs, a = F(case.v_star), F(case.a)
    (b11, b12), (b21, b22) = case.b_ij
    (f11, f12), (f21, f22) = case.f_ij
    u0, w0 = F(la.u0), F(la.w0)
    eta = 1 + w0 * tau / vs
    cp, ep = u0 / vs + 2 * X2 * tau, w0 / vs + 2 * Z2 * tau
    G = ep ** 2 + eta ** 2 * cp ** 2                                  # (20), not truncated
    lhs_a = (1 - tau) * eta ** 2 * (2 * X2 + 6 * x3 * tau)          # (19a) as printed
    rhs_a = (G ** sp.Rational(-1, 2) * eta ** 3 * (b11 * cp + b12 * ep)
             - G ** sp.Rational(1, 2) * (f11 * cp + f12 * ep))
    lhs_b = (1 - tau) * (eta ** 2 * (2 * Z2 + 6 * Z3 * tau) - eta * ep ** 2 + a * eta ** 3)
    rhs_b = (G ** sp.Rational(-1, 2) * eta ** 3 * (b21 * cp + b22 * ep)
             - G ** sp.Rational(1, 2) * (f21 * cp + f22 * ep))
    c1 = [float(_taylor_coefficient(ex, tau, 1))
          for ex in ((lhs_a - rhs_a).subs(x3, X3), lhs_b - rhs_b)]
    ev = errs["(19a), (19b)"]
    assert ev["tau1_residual_printed"] == pytest.approx(c1, rel=1e-9)
    assert min(abs(r) for r in c1) > 0.1
    assert max(abs(r) for r in ev["tau1_residual_corrected"]) < 1e-10
    x3_printed = sp.solve(_taylor_coefficient(lhs_a - rhs_a, tau, 1), x3)[0]
    assert ev["X3_from_printed_19a"] == pytest.approx(float(x3_printed), rel=1e-10)
    assert float(x3_printed) == pytest.approx(paper.method1_low_orders(case)["X3_printed"], rel=1e-10)
    assert ev["X3_true"] == pytest.approx(X3, rel=1e-10) and ev["Z3_true"] == pytest.approx(Z3, rel=1e-10)


def test_erratum_28_dchi_not_dx(errs):
    d, p = _table1_derived()
    u0, w0 = _launch_uw(d)
    ev = errs["(28a), (28b)"]
    assert ev["minus_dchi_dtau"] == pytest.approx(-u0 / p["vs"], rel=1e-13)
    assert ev["minus_dx_dtau_m"] == pytest.approx(-p["m0"] * u0 / p["c"], rel=1e-13)
    assert ev["minus_dx_dtau_m"] / ev["minus_dchi_dtau"] == pytest.approx(p["ell"], rel=1e-13)
    assert ev["xi_prime_w0_over_vstar"] == pytest.approx(w0 / p["vs"], rel=1e-13)


def _method2_4_terms(P0, P1, Q0, Q1, u0=0.0, w0=0.0, vs=None):
    """P2, P3, Q2, Q3 from (38a,b), (39a,b) solved as two 2x2 linear systems (numpy)."""
    M = np.array([[1.0, 1.0], [3.0, 4.0]])
    P2, P3 = np.linalg.solve(M, [-P0 - P1, -u0 / vs - P0 - 2 * P1] if vs else [-P0 - P1, -P0 - 2 * P1])
    Q2, Q3 = np.linalg.solve(M, [1 - Q0 - Q1, (w0 / vs if vs else 0.0) - Q0 - 2 * Q1])
    return [P0, P1, P2, P3], [Q0, Q1, Q2, Q3]


def test_erratum_38_39_basis(errs):
    """P2, Q2 by (38)-(39) on either basis, from the sympy reference P0..Q1 (vectors.json)."""
    ev = errs["(38)-(39)"]
    P75, Q75 = _method2_4_terms(REF2["P0"], REF2["P1"], REF2["Q0"], REF2["Q1"])
    P74, Q74 = _method2_4_terms(REF2["P0"], P1_FULL_74, REF2["Q0"], Q1_FULL_74)
    assert ev["P2_38_39_with_75"] == pytest.approx(P75[2], rel=1e-11)
    assert ev["Q2_38_39_with_75"] == pytest.approx(Q75[2], rel=1e-11)
    assert ev["P2_38_39_with_74"] == pytest.approx(P74[2], rel=1e-11)
    assert ev["Q2_38_39_with_74"] == pytest.approx(Q74[2], rel=1e-11)
    # the formal series of the printed (25) has the (74) P1, Q1: that is the basis compared
    P, Q, _ = paper.printed_25_series(gt.preset("paper"), order=6)
    assert P[1] == pytest.approx(P1_FULL_74, rel=1e-10) and Q[1] == pytest.approx(Q1_FULL_74, rel=1e-10)


def test_erratum_40_55b_burnout_under_ground(errs):
    """I2 = sum Q_n mu1^(n+1) of the 4-term method II, in mpmath: > 1, so z1 < 0 (-62 km)."""
    import mpmath as mp
    mp.mp.dps = 30
    _, p = _table1_derived()
    ev = errs["(40), (55b)"]
    for P1, Q1, key in ((REF2["P1"], REF2["Q1"], "z1_m_with_75"), (P1_FULL_74, Q1_FULL_74, "z1_m_with_74")):
        _, Q = _method2_4_terms(REF2["P0"], P1, REF2["Q0"], Q1)
        I2 = mp.fsum(mp.mpf(q) * mp.mpf(p["mu1"]) ** (n + 1) for n, q in enumerate(Q))
        z1 = float(-p["ell"] * mp.log(I2))
        assert ev[key] == pytest.approx(z1, rel=1e-10)
        if key == "z1_m_with_75":
            assert ev["I2_with_75"] == pytest.approx(float(I2), rel=1e-10)
    assert ev["z1_m_with_75"] == pytest.approx(-62.36e3, abs=10.0)
    assert ev["z1_m_true_from_rest_at_gamma_star"] > 0


def test_erratum_53b_evaluated_on_the_true_trajectory(errs):
    """(53b) as printed, -v* e^(z/ell) dxi/dmu, on the scipy trajectory of tests/truth.py at
    burn-out (dxi/dmu by a central difference in mu): -w1, not w1."""
    d, p = _table1_derived()
    _, _, _, sol = truth.integrate(d)
    t1, ell, vs = p["burn_time"], p["ell"], p["vs"]
    xi = lambda mu: math.exp(-sol(p["t_star"] * (1 - mu))[1] / ell)  # noqa: E731
    h = 1e-5
    dxi = (xi(p["mu1"] + h) - xi(p["mu1"] - h)) / (2 * h)
    w53b = -vs * math.exp(sol(t1)[1] / ell) * dxi
    w1 = float(truth.CASE_A["burnout"][3])
    assert w53b == pytest.approx(-w1, rel=1e-7)
    ev = errs["(53b)"]
    assert ev["w1_by_printed_53b"] == pytest.approx(w53b, rel=1e-7)
    assert ev["w1_by_53b_with_plus"] == pytest.approx(w1, rel=1e-10)
    assert ev["w1_true"] == pytest.approx(w1, rel=1e-10)


def test_erratum_65_matching_time_outside_the_burn(errs):
    """(65) with Table 2's sympy reference P0, P1 (75), X2 (73b) and I3 = u1/v*."""
    _, p = _table1_derived()
    tau2 = (REF2["P0"] + 2 * REF2["P1"]) / (2 * (REF2["P1"] - REF2["X2"]))
    ev = errs["(65), (88)"]
    assert ev["tau2"] == pytest.approx(tau2, rel=1e-12)
    assert ev["t2_s"] == pytest.approx(tau2 * p["t_star"], rel=1e-12)
    assert tau2 == pytest.approx(0.815, abs=5e-4) and tau2 * p["t_star"] == pytest.approx(312.1, abs=0.05)
    assert ev["tau1"] == pytest.approx(1 - p["mu1"], rel=1e-13) and tau2 > 1 - p["mu1"]


def test_erratum_69b_70_root_not_in_the_burn_range(errs):
    """A1, A2 of (68) from the reference P1, X2, R3 and (38)-(39); numpy's roots for A0 < 0:
    positive, but all beyond -A1/A2 > 1 > tau1."""
    _, p = _table1_derived()
    P, _ = _method2_4_terms(REF2["P0"], REF2["P1"], REF2["Q0"], REF2["Q1"])
    X3 = REF2["R3"] * p["t_star"] ** 3 / p["ell"]
    A1 = 2 * REF2["X2"] - 6 * P[2] - 2 * P[1]
    A2 = 3 * (P[2] + X3)
    ev = errs["(69b)-(70)"]
    assert ev["A1"] == pytest.approx(A1, rel=1e-10) and ev["A2"] == pytest.approx(A2, rel=1e-10)
    assert ev["tau2_lower_bound"] == pytest.approx(-A1 / A2, rel=1e-10)
    tau1 = 1 - p["mu1"]
    for A0 in (-1e-6, -1.0, -100.0, -1e4):
        roots = np.roots([A2, A1, A0])
        pos = [r.real for r in roots if abs(r.imag) < 1e-12 and r.real > 0]
        assert len(pos) == 1 and pos[0] > -A1 / A2 - 1e-6 > 1.0 > tau1


def test_erratum_74_75_cross_terms_by_sympy(errs):
    """(74) solved by sympy: with b12 = b21 = 0 it is (75) identically; with them (mpmath, 30
    digits) P1 and Q1 move by about 3 %."""
    import mpmath as mp
    b11, b12, b21, b22, f11, f12, f21, f22, P1, Q1 = sp.symbols("b11 b12 b21 b22 f11 f12 f21 f22 P1 Q1")
    det = f11 * f22 - f12 * f21
    P0, Q0 = f12 / det, -f11 / det
    b = sp.Matrix([[b11, b12], [b21, b22]])
    f = sp.Matrix([[f11, f12], [f21, f22]])
    lhs = sp.Matrix([[-2 + 2 * Q0 * f11, 2 * Q0 * f12], [2 * Q0 * f21, 2 + 2 * Q0 * f22]]) * sp.Matrix([P1, Q1])
    rhs = (b - 3 * Q1 * f) * sp.Matrix([P0, Q0])
    sol = sp.solve(list(lhs - rhs), [P1, Q1], dict=True)[0]
    den = 3 * f11 ** 2 - f12 * f21 + 3 * f11 * f22
    P1_75 = f12 * (b11 * (f12 * f21 - 3 * f11 * f22) - 2 * b22 * f11 ** 2) / (2 * det * den)
    Q1_75 = f11 * (b11 * f12 * f21 + b22 * (f11 ** 2 - f12 * f21 + f11 * f22)) / (det * den)
    assert sp.simplify(sol[P1].subs({b12: 0, b21: 0}) - P1_75) == 0
    assert sp.simplify(sol[Q1].subs({b12: 0, b21: 0}) - Q1_75) == 0
    case = gt.preset("paper")
    mp.mp.dps = 30
    vals = dict(zip((b11, b12, b21, b22), map(mp.mpf, sum(case.b_ij, ()))))
    vals.update(zip((f11, f12, f21, f22), map(mp.mpf, sum(case.f_ij, ()))))
    full = {k: float(sp.N(sol[k].subs(vals), 30)) for k in (P1, Q1)}
    ev = errs["(74)-(75)"]
    assert ev["P1_74"] == pytest.approx(full[P1], rel=1e-12)
    assert ev["Q1_74"] == pytest.approx(full[Q1], rel=1e-12)
    assert ev["P1_75"] == pytest.approx(REF2["P1"], rel=1e-12)
    assert ev["Q1_75"] == pytest.approx(REF2["Q1"], rel=1e-12)
    assert ev["P1_74_without_b12_b21"] == pytest.approx(REF2["P1"], rel=1e-12)
    assert ev["P1_change_percent"] == pytest.approx(100 * (REF2["P1"] / full[P1] - 1), rel=1e-9)
    assert ev["Q1_change_percent"] == pytest.approx(100 * (REF2["Q1"] / full[Q1] - 1), rel=1e-9)
    assert 2 < abs(ev["P1_change_percent"]) < 4 and 2 < abs(ev["Q1_change_percent"]) < 4


def test_erratum_table1_heading_is_the_thrust_matrix(errs):
    _, p = _table1_derived()
    ev = errs["Table 1 (matrix heading)"]
    assert ev["b11"] == pytest.approx(p["b"] * math.cos(math.radians(2.0)), rel=1e-13)
    assert float(f"{ev['b11']:.3e}") == paper.TABLE1_PRINTED["b11"] == 112.8   # Table 1's b11


def test_errata_section_5_3_labels(errs):
    """u11 = u13 and u12 = u14 (the sympy reference of Table 2), and u12 != u13."""
    ev = errs["Section 5.3 (u12 = u13)"]
    assert ev["u11"] == pytest.approx(REF2["u11"], rel=1e-12) == ev["u13"]
    assert ev["u13"] == pytest.approx(REF2["u13"], rel=1e-12)
    assert abs(ev["u12"] - ev["u13"]) > 1e4
    ev = errs["Section 5.3 (u14 != u11 (66b))"]
    assert ev["u14"] == pytest.approx(REF2["u12"], rel=1e-12)
    assert ev["u14"] == pytest.approx(ev["u12"], rel=1e-14)
    assert ev["twoX2_vstar"] == pytest.approx(REF3["twoX2_vstar"], rel=1e-12)


def test_erratum_106_109(errs):
    """Table 2's P0..P3 summed in mpmath: sum_{n>=0} = 0 (27a), so sum_{n>=1} = -P0 != 0 (109a)."""
    import mpmath as mp
    mp.mp.dps = 30
    P, _ = _method2_4_terms(REF2["P0"], REF2["P1"], REF2["Q0"], REF2["Q1"])
    s0 = mp.fsum(map(mp.mpf, P))
    s1 = mp.fsum(map(mp.mpf, P[1:]))
    ev = errs["(106)-(109)"]
    assert abs(float(s0)) < 1e-12 and abs(ev["sum_n_ge_0_P_n"]) < 1e-12
    assert ev["sum_n_ge_1_P_n"] == pytest.approx(float(s1), rel=1e-12)
    assert ev["P0"] == pytest.approx(REF2["P0"], rel=1e-13) == -ev["sum_n_ge_1_P_n"]


# --- docs/errata.md and `gravturn paper` agree, entry by entry ----------------------------

_NUM = re.compile(r"(?<![\w./^*+-])[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?(?![\w.(^*])")
_EQREF = re.compile(r"\(\d+[a-z]?(?:,\s*[a-z\d]+)*\)")
_ROUNDING = 1e-11  # below this a number is rounding-level: only its smallness is compared


def _page_rows():
    from pathlib import Path
    text = (Path(__file__).resolve().parent.parent / "docs" / "errata.md").read_text(encoding="utf-8")
    table = text.split("| equation |", 1)[1].split("\n\n", 1)[0]
    rows = {}
    for line in table.splitlines()[2:]:
        cells = [c.strip() for c in line.strip().strip("|").split(" | ")]
        assert len(cells) == 3, line
        rows[cells[0].replace("\\*", "*")] = cells[2]
    return rows


def _numbers(text: str) -> list[str]:
    text = re.sub(r"\\\(.*?\\\)", "", text)            # inline math is formulas, not numbers
    text = _EQREF.sub("", text)                           # and (74), (19a,b) are equations
    text = re.sub(r"\b(?:Tables?|Sections?) [\d.-]+", "", text)  # and Table 2 a name
    return _NUM.findall(text)


def _flat(v):
    if isinstance(v, dict):
        for x in v.values():
            yield from _flat(x)
    elif isinstance(v, (list, tuple)):
        for x in v:
            yield from _flat(x)
    elif isinstance(v, (int, float)) and not isinstance(v, bool):
        yield float(v)


def _same(page: str, printed: float) -> bool:
    """``printed`` rounds to the page's number (within half a unit of its last place: 358.279
    and 358.28 both stand for 358.2787, 358.27 does not)."""
    x = float(page)
    if abs(x) < _ROUNDING:
        return abs(printed) < _ROUNDING
    mant, _, exp = page.lower().lstrip("+-").partition("e")
    decimals = len(mant.partition(".")[2])
    half_ulp = 0.5 * 10.0 ** (int(exp or 0) - decimals)
    return abs(x - printed) <= half_ulp * (1 + 1e-9)


def _text_blocks(out: str) -> dict[str, str]:
    errata_text = out.split("\nErrata (", 1)[1]
    blocks: dict[str, str] = {}
    key = None
    for line in errata_text.splitlines()[1:]:
        if line.startswith("  ") and not line.startswith("      "):
            key, _, rest = line[2:].partition(": ")
            blocks[key] = rest
        elif key is not None:
            blocks[key] += "\n" + line
    return blocks


def test_errata_page_and_gravturn_paper_agree(capsys):
    """Every erratum of docs/errata.md is printed by `gravturn paper` (text and --json) under the
    same name, and every number of its last column is one `gravturn paper` prints for it (to the
    page's 6 significant digits; rounding-level residuals only as such); and every erratum
    `gravturn paper` prints is on the page."""
    rows = _page_rows()
    assert main(["paper", "--json"]) == 0
    js = {e["equation"]: e for e in json.loads(capsys.readouterr().out)["errata"]}
    assert main(["paper"]) == 0
    blocks = _text_blocks(capsys.readouterr().out)
    assert list(rows) == list(js), "the page's table and `gravturn paper --json` list different errata"
    assert list(blocks) == list(js), "`gravturn paper` text and --json list different errata"
    for name, cell in rows.items():
        printed_json = list(_flat(js[name]["evidence"]))
        printed_text = [float(x) for x in re.findall(r"[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?", blocks[name])]
        nums = _numbers(cell)
        if js[name]["evidence"]:
            assert nums, f"{name}: the page gives none of the numbers `gravturn paper` prints"
        for x in nums:
            assert any(_same(x, y) for y in printed_json), f"{name}: {x} not in --json {printed_json}"
            assert any(_same(x, y) for y in printed_text), f"{name}: {x} not in the text output"
        assert all(len(x.lower().partition("e")[0].replace("-", "").replace(".", "").lstrip("0"))
                   <= 6 for x in nums), f"{name}: more digits than `gravturn paper` prints"
        if not js[name]["evidence"]:
            assert not nums, f"{name}: the page has numbers {nums} that `gravturn paper` does not print"
