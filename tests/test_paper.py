"""The paper's printed formulas (gravturn.paper): Tables 1-3, the errata, the global series."""

import json
import math
import warnings

import numpy as np
import pytest
import sympy as sp

import gravturn as gt
from gravturn import paper
from gravturn.cli import main
from gravturn.dynamics import pack
from gravturn.series import continuation as cont
from gravturn.series import method1, method3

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
    method3.coefficients(0.0, np.array([la.x0, la.z0, la.u0, la.w0]), N, pack(case), C3, W)
    vs = case.v_star
    method1.coefficients(0.0, np.array([0.0, 1.0, la.u0 / vs, la.w0 / vs]), N, pack(case), C1, W)
    ell, k = case.environment.scale_height, case.t_star
    R = C3[0] * k ** np.arange(N + 1) / ell
    for n in range(1, N):
        # rounding grows with the order; an accidentally small coefficient is judged against
        # the size of its neighbours
        size = max(abs(R[n]), math.sqrt(abs(R[n - 1] * R[n + 1])))
        assert abs(C1[0, n] - R[n]) <= 1e-8 * size, n
        if n <= 8:
            assert C1[0, n] == pytest.approx(R[n], rel=1e-12), n


def _sympy_low_orders(case):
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
    ser = [sp.expand(sp.series(res[i], tau, 0, 2).removeO()) for i in range(2)]
    s0 = sp.solve([ser[0].coeff(tau, 0), ser[1].coeff(tau, 0)], [X2, Z2], dict=True)[0]
    s1 = sp.solve([ser[0].coeff(tau, 1).subs(s0), ser[1].coeff(tau, 1).subs(s0)], [X3, Z3],
                  dict=True)[0]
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
    method1.coefficients(0.0, np.array([0.0, 1.0, la.u0 / vs, la.w0 / vs]), 4, pack(case), C, W)
    assert C[0, 3] == pytest.approx(m["X3"], rel=1e-10) and C[1, 3] == pytest.approx(m["Z3"], rel=1e-10)
    assert abs(m["X3_printed"] - m["X3"]) > 1e-4 * abs(m["X3"])
    assert abs(m["Z3_printed"] - m["Z3"]) > 1e-4 * abs(m["Z3"])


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
    assert P[2] == pytest.approx(2606.5, abs=0.1) and Q[2] == pytest.approx(866.3, abs=0.1)  # DESIGN.md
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
        gs = paper.global_series(case, m, 30)
        assert gs.radius_s == pytest.approx(truth.RADIUS_CASE_A, rel=2e-3)
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            gs(2.0)                                   # inside: no warning
        with pytest.warns(paper.BeyondRadiusWarning, match="beyond its estimated radius"):
            gs(10.0)
        assert gs.warnings


def test_global_series_converge_inside_diverge_outside():
    case = gt.preset("paper-regular")
    d = truth.case_dict(alpha_deg=2.0)
    _, _, _, sol = truth.integrate(d)
    gs = paper.global_series(case, "III", 40)
    inside = [truth.rel_err(gs.truncated(N)(3.0).as_array(), sol(3.0)) for N in (10, 20, 40)]
    assert inside[0] > inside[1] > inside[2] and inside[2] < 1e-11
    with pytest.warns(paper.BeyondRadiusWarning):
        outside = [truth.rel_err(gs.truncated(N)(30.0).as_array(), sol(30.0)) for N in (10, 20, 40)]
    assert outside[0] < outside[1] < outside[2] and outside[0] > 1.0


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
