"""Method III: the Taylor coefficients of the kernel generated from eq (1)
(gravturn.series.formulations) against sympy, the paper's cubic (7)-(10), convergence."""

import functools
import math

import mpmath
import numpy as np
import pytest
import sympy as sp

import gravturn as gt
from gravturn.dynamics import pack
from gravturn.series import continuation as cont

import truth


def _coeffs(case, t_k, y, order):
    C = np.zeros((4, order + 1))
    W = np.zeros((cont.NWORK, order + 1))
    cont.method_coefficients(cont.METHOD_III, t_k, np.asarray(y, float), order, pack(case), C, W)
    return C


def _case(**kw):
    return gt.case_from_dict(truth.case_dict(**kw))


@functools.lru_cache(maxsize=None)
def _symbolic_derivatives(n_max):
    """d^n/dt^n of (u, w), n = 0..n_max, by repeated total differentiation of eq (1) in sympy,
    with the case's numbers as symbols (derived once for every case), as one function of
    (t, x, z, u, w, the case's numbers) that mpmath evaluates."""
    t, x, z, u, w = sp.symbols("t x z u w", real=True)
    thrust, al, ae, cd, cl, m0, flow, t0, rho0, z0, ell, area, g = sp.symbols(
        "thrust alpha alpha_eps cd cl m0 mass_flow t0 rho0 z0 ell area g", real=True)
    Tij = thrust * sp.Matrix([[sp.cos(ae), -sp.sin(ae)], [sp.sin(ae), sp.cos(ae)]])
    Fij = sp.Matrix([[sp.cos(al), sp.sin(al)], [sp.sin(al), -sp.cos(al)]]) * \
        sp.Matrix([[cd, cl], [cl, -cd]])
    speed = sp.sqrt(u ** 2 + w ** 2)
    m = m0 - flow * (t - t0)
    rho = rho0 * sp.exp(-(z - z0) / ell)
    vel = sp.Matrix([u, w])
    acc = (Tij * vel / speed - sp.Rational(1, 2) * rho * area * speed * Fij * vel) / m
    fu, fw = acc[0], acc[1] - g

    def D(ex):
        return (sp.diff(ex, t) + sp.diff(ex, x) * u + sp.diff(ex, z) * w
                + sp.diff(ex, u) * fu + sp.diff(ex, w) * fw)
    out = []
    eu, ew = u, w
    for _ in range(n_max + 1):
        out.append((eu, ew))
        eu, ew = D(eu), D(ew)
    args = (t, x, z, u, w, thrust, al, ae, cd, cl, m0, flow, t0, rho0, z0, ell, area, g)
    return sp.lambdify(args, out, modules="mpmath")


def _sympy_derivatives(case, t_k, y, n_max):
    """d^n/dt^n of (u, w) at (t_k, y) by repeated total differentiation of eq (1) in sympy,
    evaluated with 30 digits."""
    e, v, la = case.environment, case.vehicle, case.launch
    with mpmath.workdps(30):
        F = mpmath.mpf
        args = [F(t_k), *map(F, y), F(v.thrust), mpmath.radians(F(v.alpha_deg)),
                mpmath.radians(F(v.alpha_deg + v.eps_deg)), F(v.cd), F(v.cl), F(v.m0),
                F(v.mass_flow), F(la.t0), F(e.rho0), F(la.z0), F(e.scale_height), F(v.area),
                F(e.g)]
        return [(float(du), float(dw)) for du, dw in _symbolic_derivatives(n_max)(*args)]


@pytest.mark.slow  # sympy to order 5 takes minutes; test_recurrence_matches_sympy (order 3)
def test_recurrence_matches_sympy_order5():
    case = _case(alpha_deg=-3.0, eps_deg=2.0, cl=0.2)
    t_k, y = 20.0, (3.0e3, 6.0e3, 300.0, 500.0)
    C = _coeffs(case, t_k, y, 6)
    ders = _sympy_derivatives(case, t_k, y, 5)
    for n in range(6):
        for i, row in ((0, 2), (1, 3)):
            assert C[row, n] == pytest.approx(ders[n][i] / math.factorial(n), rel=1e-10)


@pytest.mark.parametrize("kw,t_k,y", [
    (dict(alpha_deg=2.0), 0.0, (0.0, 0.0, 8.682408883346517, 49.24038765061039)),
    (dict(alpha_deg=-4.0, eps_deg=1.5, cl=0.3), 37.0, (1.2e4, 2.1e4, 510.0, 640.0)),
    (dict(alpha_deg=3.0, eps_deg=-2.0, z0=5.0e3), 12.0, (-300.0, 7.5e3, -40.0, 220.0)),
])
def test_recurrence_matches_sympy(kw, t_k, y):
    case = _case(**kw)
    n_max = 3
    C = _coeffs(case, t_k, y, n_max + 1)
    ders = _sympy_derivatives(case, t_k, y, n_max)
    for n in range(n_max + 1):
        for i, row in ((0, 2), (1, 3)):
            want = ders[n][i] / math.factorial(n)
            assert C[row, n] == pytest.approx(want, rel=1e-11, abs=1e-14 * abs(ders[0][i])), (n, i)
            # positions are the integrals of the velocities
            assert C[row - 2, n + 1] == pytest.approx(want / (n + 1), rel=1e-11, abs=1e-300)


def test_paper_cubic_7_10():
    """R2, S2 by eq (7) and R3, S3 by eq (80) (= (9) with its erratum mended) for a regular start."""
    case = gt.preset("paper-regular")
    v, e, la = case.vehicle, case.environment, case.launch
    u0, w0, v0 = la.u0, la.w0, la.speed
    ae = math.radians(v.alpha_deg + v.eps_deg)
    al = math.radians(v.alpha_deg)
    Tij = v.thrust * np.array([[math.cos(ae), -math.sin(ae)], [math.sin(ae), math.cos(ae)]])
    Fij = np.array([[math.cos(al), math.sin(al)], [math.sin(al), -math.cos(al)]]) @ \
        np.array([[v.cd, v.cl], [v.cl, -v.cd]])
    S, rho0, ell, c, m0, g = v.area, e.rho0, e.scale_height, v.mass_flow, v.m0, e.g
    # (7): m0 v0 [x''0; z''0 + g] = T_ij [u0; w0] - (1/2) rho0 S v0^2 F_ij [u0; w0]
    acc = (Tij @ [u0, w0] - 0.5 * rho0 * S * v0 ** 2 * (Fij @ [u0, w0])) / (m0 * v0)
    R2, S2 = acc[0] / 2, (acc[1] - g) / 2
    # (80): 3 m0 [2R3; 2S3] = c [2R2; 2S2 + g] + (2/v0^3)(w0 R2 - u0 S2) T_ij [w0; -u0]
    #        - (1/2)(S rho0/v0) F_ij [2R2(2u0^2 + w0^2) + 2u0w0S2 - v0^2 u0w0/ell;
    #                                 2S2(u0^2 + 2w0^2) + 2u0w0R2 - v0^2 w0^2/ell]
    vec = np.array([2 * R2 * (2 * u0 ** 2 + w0 ** 2) + 2 * u0 * w0 * S2 - v0 ** 2 * u0 * w0 / ell,
                    2 * S2 * (u0 ** 2 + 2 * w0 ** 2) + 2 * u0 * w0 * R2 - v0 ** 2 * w0 ** 2 / ell])
    rhs = (c * np.array([2 * R2, 2 * S2 + g])
           + 2 / v0 ** 3 * (w0 * R2 - u0 * S2) * (Tij @ [w0, -u0])
           - 0.5 * S * rho0 / v0 * (Fij @ vec))
    R3, S3 = rhs / (6 * m0)
    C = _coeffs(case, 0.0, (0.0, 0.0, u0, w0), 6)
    assert C[0, :2].tolist() == [0.0, u0] and C[1, :2].tolist() == [0.0, w0]
    assert C[0, 2] == pytest.approx(R2, rel=1e-13)
    assert C[1, 2] == pytest.approx(S2, rel=1e-13)
    assert C[0, 3] == pytest.approx(R3, rel=1e-12)
    assert C[1, 3] == pytest.approx(S3, rel=1e-12)
    # The printed (9) counts u0^2 z''0 twice in its second row: that is not the ODE.
    vec9 = vec + np.array([0.0, u0 ** 2 * 2 * S2])
    S3_printed = (c * (2 * S2 + g) + (2 / v0 ** 3 * (w0 * R2 - u0 * S2) * (Tij @ [w0, -u0]))[1]
                  - 0.5 * S * rho0 / v0 * (Fij @ vec9)[1]) / (6 * m0)
    assert abs(S3_printed - C[1, 3]) > 1e-3 * abs(C[1, 3])


def test_error_falls_geometrically_with_order():
    """One segment about t0: the error at h falls like (h/rho)^N, rho = 4.93 s (vectors.json)."""
    d = truth.case_dict(alpha_deg=2.0)
    case = gt.case_from_dict(d)
    h = 2.0
    _, y_true, _, _ = truth.integrate(d, t_end=h, rtol=2.5e-14, atol=1e-13)
    C = _coeffs(case, 0.0, (0.0, 0.0, case.launch.u0, case.launch.w0), 30)
    errs = []
    for N in range(4, 29, 2):
        y = [np.polynomial.polynomial.polyval(h, C[i, :N + 1]) for i in range(4)]
        errs.append(truth.rel_err(y, y_true))
    errs = np.array(errs)
    ratio = h / truth.RADIUS_CASE_A
    usable = errs > 1e-11  # well above the accuracy of the truth (~1e-13)
    rates = (errs[1:] / errs[:-1])[usable[1:]] ** 0.5  # per order
    assert np.all(errs[1:][usable[1:]] < errs[:-1][usable[1:]])
    assert np.median(rates) == pytest.approx(ratio, rel=0.35)
    # beyond the radius the same series diverges: more terms, larger error
    _, y_far_true, _, _ = truth.integrate(d, t_end=8.0, rtol=1e-13)
    far = [truth.rel_err([np.polynomial.polynomial.polyval(8.0, C[i, :N + 1]) for i in range(4)],
                         y_far_true) for N in (10, 20, 30)]
    assert far[0] < far[1] < far[2]


def test_nonfinite_at_rest():
    case = gt.preset("paper-regular")
    C = _coeffs(case, 0.0, (0.0, 0.0, 0.0, 0.0), 4)
    assert not np.all(np.isfinite(C))
