"""The equation engine (gravturn.engine): expressions, their Taylor decomposition, and the
LLVM kernels generated from them, against independent truth.

- sympy: the Taylor coefficients y^(n)(t_k)/n! by repeated total derivatives of the
  right-hand side (Lie derivatives), exact rational arithmetic, orders 0..6;
- mpmath: the same recurrences at 50 digits, orders 0..25, the series summed at a step inside
  its radius (what an integrator uses);
- the hand-written method III recurrences (gravturn.series.method3) on the paper's vehicle.
"""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest
import sympy as sp

from gravturn.engine import expr as E
from gravturn.engine.formulations import METHOD_III_PARAMS, method_iii
from gravturn.engine.llvm import compile_program
from gravturn.engine.taylor import System, coefficients, decompose


def to_sympy(e, syms, t):
    """An engine expression as a sympy expression (state and parameter names -> symbols)."""
    memo = {}
    for n in E.walk([e]):
        a = [memo[id(x)] if isinstance(x, E.Expr) else x for x in n.args]
        op = n.op
        r = {"var": lambda: syms[a[0]], "param": lambda: syms[a[0]], "time": lambda: t,
             "const": lambda: sp.Rational(a[0]),
             "add": lambda: a[0] + a[1], "sub": lambda: a[0] - a[1],
             "mul": lambda: a[0] * a[1], "div": lambda: a[0] / a[1], "neg": lambda: -a[0],
             "pow": lambda: a[0] ** sp.Rational(a[1]),
             "exp": lambda: sp.exp(a[0]), "sqrt": lambda: sp.sqrt(a[0])}[op]()
        memo[id(n)] = r
    return memo[id(e)]


def lie_coefficients(system, point, prm, t_k, order):
    """y_i^(n)(t_k)/n! by sympy: D f = df/dt + sum_j df/dy_j f_j, evaluated exactly."""
    t = sp.Symbol("t")
    syms = {n: sp.Symbol(n) for n in system.state + system.params}
    psubs = {syms[n]: sp.Rational(v) for n, v in zip(system.params, prm)}  # exact binary
    f = [to_sympy(r, syms, t).subs(psubs) for r in system.rhs]
    subs = {syms[n]: sp.Rational(v) for n, v in zip(system.state, point)}
    subs[t] = sp.Rational(t_k)
    out = np.zeros((len(system.state), order + 1))
    for i, name in enumerate(system.state):
        g = syms[name]
        for n in range(order + 1):
            out[i, n] = float(sp.N(g.subs(subs), 30)) / math.factorial(n)
            if n < order:
                g = sp.diff(g, t) + sum(sp.diff(g, syms[s]) * fj
                                        for s, fj in zip(system.state, f))
    return out


def synthetic():
    """A system that uses every operation, scalar subexpressions and t."""
    a, b = E.state("a b")
    t = E.time()
    p, q = E.params("p q")
    k = E.exp(p * q) / (1.0 + q)             # parameters only: a scalar slot
    da = k * b - a / (2.0 + t) + E.sqrt(1.0 + a * a) * q
    db = -(b ** 1.5) * p + E.exp(-a) / (b + 1.0) - t * t ** 3.0 + (a - b) ** 2.0
    return System(("a", "b"), (da, db), ("p", "q"))


def _case_iii():
    import gravturn as gt
    from gravturn.dynamics import P, pack
    case = gt.preset("paper-regular")
    prm = pack(case)
    names = ["T", "C", "M0", "KA", "A", "B", "CAE", "SAE", "G", "ELL", "Z0"]
    p = np.array([prm[getattr(P, n)] for n in names])
    y = np.array([120.0, 350.0, case.launch.u0 + 3.0, case.launch.w0 + 20.0])
    return prm, p, y


def test_expressions_are_shared_and_folded():
    x, y = E.state("x y")
    assert (x * y + 1.0) is (x * y + 1.0)   # hash-consed: one node
    assert (x + 0.0) is x and (x * 1.0) is x and (x ** 1) is x
    assert (E.const(2.0) * 3.0).args == (6.0,)
    prog = decompose(System(("x", "y"), (x * y + E.sqrt(x * y), -(x * y)), ()))
    muls = [op for op in prog.series_ops if op.kind == "mul"]
    assert len(muls) == 1                    # x*y computed once for three uses


def test_system_checks_its_names():
    x, = E.state("x")
    p, = E.params("p")
    with pytest.raises(ValueError, match="parameters"):
        System(("x",), (x * p,), ())
    with pytest.raises(ValueError, match="variables"):
        System(("x",), (E.state("z")[0],), ())


@pytest.mark.parametrize("which, order", [
    ("synthetic", 5), ("method_iii", 4),
    pytest.param("synthetic", 7, marks=pytest.mark.slow),
    pytest.param("method_iii", 6, marks=pytest.mark.slow)])
def test_coefficients_equal_sympy_lie_derivatives(which, order):
    """Exact derivatives (the cost of sympy's expressions grows fast with the order: 2 s at
    order 4 of method III, minutes at 6, hence the slow set); orders above are checked
    against mpmath below."""
    if which == "synthetic":
        system, y, prm, t_k = synthetic(), [0.3, 0.7], [0.4, -0.25], 0.6
    else:
        _, prm, y = _case_iii()
        system, t_k = method_iii(), 2.5
    truth = lie_coefficients(system, y, prm, t_k, order)
    prog = decompose(system)
    ref = coefficients(prog, t_k, y, prm, order)[:len(y)]
    loop = compile_program(prog).coefficients(t_k, y, prm, order)[:len(y)]
    unrolled = compile_program(prog, order=order).coefficients(t_k, y, prm, order)[:len(y)]
    scale = np.abs(truth).max(axis=1, keepdims=True)
    for got in (ref, loop, unrolled):
        assert np.all(np.abs(got - truth) <= 1e-13 * np.abs(truth) + 1e-15 * scale), got - truth


@pytest.mark.parametrize("which", ["synthetic", "method_iii"])
def test_high_orders_against_mpmath(which):
    """Orders 0..25 in double against the same recurrences at 50 digits; the series summed at
    a step of half the radius must agree to 1e-14 of its size."""
    if which == "synthetic":
        system, y, prm, t_k, h = synthetic(), [0.3, 0.7], [0.4, -0.25], 0.6, 0.2
    else:
        _, prm, y = _case_iii()
        system, t_k, h = method_iii(), 2.5, 2.0
    order = 25
    prog = decompose(system)
    with mpmath.workdps(50):
        exact = coefficients(prog, mpmath.mpf(t_k), [mpmath.mpf(v) for v in y],
                             [mpmath.mpf(v) for v in prm], order, mp=mpmath)
        powers = [mpmath.mpf(h) ** n for n in range(order + 1)]
        ex_sum = [sum(exact[i, n] * powers[n] for n in range(order + 1)) for i in range(len(y))]
        ex_abs = [sum(abs(exact[i, n]) * powers[n] for n in range(order + 1))
                  for i in range(len(y))]
    hp = h ** np.arange(order + 1)
    for got in (coefficients(prog, t_k, y, prm, order),
                compile_program(prog).coefficients(t_k, y, prm, order),
                compile_program(prog, order=order).coefficients(t_k, y, prm, order)):
        for i in range(len(y)):
            err = abs(float(got[i] @ hp) - float(ex_sum[i]))
            assert err <= 1e-14 * float(ex_abs[i]), (which, i, err, float(ex_abs[i]))


def test_method_iii_matches_the_hand_written_recurrences():
    from gravturn.series import method3
    prm_full, p, y = _case_iii()
    order = 20
    C = np.zeros((4, order + 1))
    W = np.zeros((method3.NWORK, order + 1))
    method3.coefficients(2.5, y, order, prm_full, C, W)
    got = compile_program(decompose(method_iii())).coefficients(2.5, y, p, order)[:4]
    h = 2.0 ** np.arange(order + 1)
    assert np.allclose(got @ h, C @ h, rtol=1e-14, atol=0)
    assert np.allclose(got[:, :4], C[:, :4], rtol=1e-12, atol=0)


def test_rhs_written_once_equals_the_kernel_rhs():
    """The expression of eq (1) evaluates to gravturn.dynamics.rhs."""
    from gravturn.dynamics import rhs
    prm_full, p, y = _case_iii()
    system = method_iii()
    vals = dict(zip(system.state, y)) | dict(zip(METHOD_III_PARAMS, p))
    out = np.zeros(4)
    rhs(prm_full[3] + 2.5, y, prm_full, out)
    got = [E.evaluate(r, vals, 2.5) for r in system.rhs]
    assert np.allclose(got, out, rtol=1e-14, atol=0)


def test_unrolled_and_loop_kernels_agree():
    """The same operations in the same order: the same bits (compile times are measured by
    benchmarks/bench_engine.py, not here)."""
    prog = decompose(method_iii())
    _, p, y = _case_iii()
    loop, unrolled = compile_program(prog), compile_program(prog, order=15)
    a, b = loop.coefficients(1.0, y, p, 15)[:4], unrolled.coefficients(1.0, y, p, 15)
    assert np.array_equal(a, b[:4])
