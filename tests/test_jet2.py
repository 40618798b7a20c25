"""The second-order jets of series/jet2.py: every operation a recurrence uses carries the
Hessian, against sympy's symbolic second derivatives; comparisons by value; the recurrence
from rest over them gives the compiled kernel's coefficients."""

import math

import numpy as np
import pytest
import sympy as sp

import gravturn as gt
from gravturn.dynamics import pack, with_gamma_star
from gravturn.series import liftoff
from gravturn.series.jet2 import JET2_MATH, Jet2

GAMMA_STAR_DEG = 85.91727854491666  # the paper's vehicle (tests/test_liftoff.py)


def _seed(x0: float, y0: float) -> tuple[Jet2, Jet2]:
    return (Jet2(x0, np.array([1.0, 0.0]), np.zeros((2, 2))),
            Jet2(y0, np.array([0.0, 1.0]), np.zeros((2, 2))))


@pytest.mark.parametrize("name", ["mul", "div", "rdiv", "pow", "exp", "sqrt", "cos", "sin",
                                  "acos", "log", "sub", "abs"])
def test_each_operation_has_sympys_gradient_and_hessian(name):
    X, Y = sp.symbols("x y")
    forms = {"mul": (lambda x, y: x * y * x, X * Y * X),
             "div": (lambda x, y: (x + 2.0) / (y * x), (X + 2) / (Y * X)),
             "rdiv": (lambda x, y: 3.0 / (x - y), 3 / (X - Y)),
             "pow": (lambda x, y: (x * y) ** -0.5, (X * Y) ** sp.Rational(-1, 2)),
             "exp": (lambda x, y: JET2_MATH.exp(-x * y), sp.exp(-X * Y)),
             "sqrt": (lambda x, y: JET2_MATH.sqrt(1.0 - x * y), sp.sqrt(1 - X * Y)),
             "cos": (lambda x, y: JET2_MATH.cos(x / y), sp.cos(X / Y)),
             "sin": (lambda x, y: JET2_MATH.sin(x * y), sp.sin(X * Y)),
             "acos": (lambda x, y: JET2_MATH.acos(x * y), sp.acos(X * Y)),
             "log": (lambda x, y: JET2_MATH.log(x + y * y), sp.log(X + Y * Y)),
             "sub": (lambda x, y: 1.0 - x - (y - 2.0) * y, 1 - X - (Y - 2) * Y),
             "abs": (lambda x, y: abs(y - x) * x, (X - Y) * X)}  # (y - x < 0 at the point)
    f, expr = forms[name]
    point = {X: 0.7, Y: 0.4}
    got = f(*_seed(0.7, 0.4))
    grad = [float(sp.diff(expr, v).subs(point)) for v in (X, Y)]
    hess = [[float(sp.diff(expr, a, b).subs(point)) for b in (X, Y)] for a in (X, Y)]
    assert math.isclose(got.v, float(expr.subs(point)), rel_tol=1e-14)
    np.testing.assert_allclose(got.d, grad, rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(got.h, hess, rtol=1e-13, atol=1e-15)


def test_comparisons_are_by_value_and_jets_are_unhashable():
    a = Jet2(2.0, np.ones(1), np.ones((1, 1)))
    assert a == 2.0 and a != 3.0 and a < 3.0 and a <= 2.0 and a > 1.0 and a >= 2.0
    assert not (a < 2.0) and 3.0 > a
    with pytest.raises(TypeError):
        hash(a)


def test_the_recurrence_from_rest_over_second_order_jets_gives_the_kernels_numbers():
    prm = with_gamma_star(pack(gt.preset("paper")), math.radians(GAMMA_STAR_DEG))
    y = np.array([0.0, 0.0, 0.0, 0.0])
    want = liftoff.rest_series(prm, 0.0, 0.0, 12)
    C, dC, d2C = liftoff.rest_jet2(prm, ({}, {}), y, (np.zeros((4, 2)), np.zeros((4, 2, 2))),
                                   12)
    np.testing.assert_allclose(C, want, rtol=1e-14, atol=0.0)
    assert not dC.any() and not d2C.any() and d2C.shape == (4, 13, 2, 2)


def test_the_coefficients_second_derivatives_are_second_differences_of_the_kernels():
    # (the compiled kernel's coefficients, differenced twice in the thrust and the drag's kA,
    # gamma* held: a direction of the packed parameters, Richardson-extrapolated)
    from gravturn.dynamics import I_KA, I_T
    prm = with_gamma_star(pack(gt.preset("paper")), math.radians(GAMMA_STAR_DEG))
    y, order = np.zeros(4), 12
    slots, scale = (I_T, I_KA), np.array([prm[I_T], prm[I_KA]])
    first = {s: np.eye(2)[i] for i, s in enumerate(slots)}
    _, _, d2C = liftoff.rest_jet2(prm, (first, {}), y, (np.zeros((4, 2)),
                                                         np.zeros((4, 2, 2))), order)

    def C(da, db):
        p = prm.copy()
        p[I_T] += da
        p[I_KA] += db
        return liftoff.rest_series(p, 0.0, 0.0, order)

    def D(f):
        h = 1e-3 * f * scale
        return (C(h[0], h[1]) - C(h[0], -h[1]) - C(-h[0], h[1]) + C(-h[0], -h[1])) \
            / (4.0 * h[0] * h[1])
    want = (4.0 * D(0.5) - D(1.0)) / 3.0
    big = np.abs(want).max(axis=1, keepdims=True)
    assert np.any(want != 0.0)
    np.testing.assert_allclose(d2C[:, :, 0, 1], want, rtol=0, atol=1e-6 * big.max())
    assert np.all(np.abs(d2C[:, :, 0, 1] - want) <= 1e-5 * np.abs(want) + 1e-8 * big)
