"""Sine and cosine in the equation engine (gravturn.engine): the paired recurrence
``s' = k a'``, ``k' = -s a'`` over any argument series, in the Python reference, its mpmath
form, the unrolled kernel (scalar and lanes) and the loop form, against mpmath's Taylor
coefficients of closed forms (mpmath.taylor at 40 digits: numerical differentiation of the
closed form, independent of the recurrences)."""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest

from gravturn.engine import expr as E
from gravturn.engine.llvm import compile_program
from gravturn.engine.taylor import System, coefficients, decompose
from lanecall import call_lanes


def _quadratic_argument():
    """``x' = 0``; outputs ``sin(q)``, ``cos(q)``, ``q = a + b t + c t^2`` (a polynomial
    argument: the Cauchy sums stop at its degree), and ``sin(a) cos(b)`` (scalars only)."""
    x, = E.state("x")
    t = E.time()
    a, b, c = E.params("a b c")
    q = a + b * t + c * t * t
    return System(("x",), (E.const(0.0),), ("a", "b", "c"),
                  outputs=((0, E.sin(q)), (1, E.cos(q)), (2, E.sin(a) * E.cos(b) + x)))


def _gudermannian():
    """``x' = cos(x)`` (the sine unused: the pair is made anyway), whose solution through
    ``x(t_k) = x_0`` is ``asin(tanh(t - t_k + atanh(sin x_0)))``; output ``sin(x) + cos(x)``."""
    x, = E.state("x")
    return System(("x",), (E.cos(x),), (), outputs=((0, E.sin(x) + E.cos(x)),))


QUAD = dict(t_k=0.7, y=[0.3], prm=[0.4, -1.3, 0.8])
GUD = dict(t_k=0.25, y=[0.6], prm=[])


def _exact_quadratic(order):
    a, b, c = (mpmath.mpf(v) for v in QUAD["prm"])
    tk = mpmath.mpf(QUAD["t_k"])
    with mpmath.workdps(40):
        return [mpmath.taylor(lambda t, f=f: f(a + b * t + c * t * t), tk, order)
                for f in (mpmath.sin, mpmath.cos)]


def _exact_gudermannian(order):
    tk, x0 = mpmath.mpf(GUD["t_k"]), mpmath.mpf(GUD["y"][0])
    with mpmath.workdps(40):
        shift = mpmath.atanh(mpmath.sin(x0)) - tk
        x = mpmath.taylor(lambda t: mpmath.asin(mpmath.tanh(t + shift)), tk, order)
        out = mpmath.taylor(lambda t: mpmath.sin(mpmath.asin(mpmath.tanh(t + shift)))
                            + mpmath.cos(mpmath.asin(mpmath.tanh(t + shift))), tk, order)
    return x, out


def _close(got, exact, h):
    """Coefficient n to 1e-13 of the largest term ``|exact_m| h^m`` over ``h^n`` (a step ``h``
    inside the radius)."""
    exact = np.array([float(v) for v in exact])
    got = np.asarray(got, float)[:len(exact)]
    scale = np.max(np.abs(exact) * h ** np.arange(len(exact)))
    bound = 1e-13 * scale / h ** np.arange(len(exact))
    return np.all(np.abs(got - exact) <= bound), got - exact


def _reference(prog, case, order, mp=False):
    if not mp:
        return coefficients(prog, case["t_k"], case["y"], case["prm"], order)
    with mpmath.workdps(40):
        return coefficients(prog, mpmath.mpf(case["t_k"]), [mpmath.mpf(v) for v in case["y"]],
                            [mpmath.mpf(v) for v in case["prm"]], order, mp=mpmath)


def _outputs_by_back_end(prog, case, order):
    """The output rows (orders 0..order-1) from the reference, its mpmath form, the unrolled
    kernel and the loop form."""
    rows = {}
    for name, mp in (("python", False), ("mpmath", True)):
        S = _reference(prog, case, order, mp)
        rows[name] = np.array([[float(v) for v in S[o[1], :order]] for o in prog.outputs
                               if o[0] == "s"])
    for name, k in (("unrolled", compile_program(prog, order, "trig_u")),
                    ("loop", compile_program(prog, None, "trig_l"))):
        _, W = k.coefficients_and_outputs(case["t_k"], case["y"], case["prm"], order)
        rows[name] = W[[r for r, o in zip(prog.system.output_rows, prog.outputs)
                        if o[0] == "s"], :order]
    return rows


@pytest.mark.parametrize("order", [3, 8, 16, 24])
def test_sine_and_cosine_of_a_quadratic_argument(order):
    prog = decompose(_quadratic_argument())
    exact = _exact_quadratic(order)
    for name, rows in _outputs_by_back_end(prog, QUAD, order + 1).items():
        for i in range(2):
            ok, err = _close(rows[i], exact[i], 1.0)
            assert ok, (name, i, err)


def test_a_scalar_sine_and_cosine_is_computed_once_per_call():
    """``sin(a) cos(b)`` of parameters is a scalar slot; added to the state x, the output's
    value is ``x_0 + sin(a) cos(b)`` and its higher coefficients those of x (zero)."""
    prog = decompose(_quadratic_argument())
    assert {op.kind for op in prog.scalar_ops} >= {"sin", "cos"}
    a, b, _ = QUAD["prm"]
    want = QUAD["y"][0] + math.sin(a) * math.cos(b)
    for name, rows in _outputs_by_back_end(prog, QUAD, 6).items():
        assert rows[2][0] == pytest.approx(want, rel=1e-15), name
        assert np.all(rows[2][1:] == 0.0), name


@pytest.mark.parametrize("order", [4, 10, 20])
def test_cosine_of_the_state_against_the_closed_form_solution(order):
    """``x' = cos x``: the state's coefficients (the recurrence feeds back through cos) and
    the output ``sin x + cos x``; the solution's radius is pi/2 (poles of tanh), h = 0.5."""
    prog = decompose(_gudermannian())
    assert [op.kind for op in prog.series_ops][:2] == ["cos", "sin"]  # the pair, partner too
    x_exact, out_exact = _exact_gudermannian(order + 1)
    S = _reference(prog, GUD, order + 1, mp=True)
    ok, err = _close([float(v) for v in S[0]], x_exact, 0.5)
    assert ok, ("mpmath", err)
    for C, name in ((coefficients(prog, GUD["t_k"], GUD["y"], [], order + 1), "python"),
                    (compile_program(prog, order + 1, "gud").coefficients(
                        GUD["t_k"], GUD["y"], []), "unrolled"),
                    (compile_program(prog, None, "gud_l").coefficients(
                        GUD["t_k"], GUD["y"], [], order + 1), "loop")):
        ok, err = _close(C[0], x_exact, 0.5)
        assert ok, (name, err)
    for name, rows in _outputs_by_back_end(prog, GUD, order + 1).items():
        ok, err = _close(rows[0], out_exact[:order + 1], 0.5)
        assert ok, (name, err)


def test_the_loop_form_at_a_high_order():
    """The loop form at order 40 (the global series' orders) against the closed form."""
    prog = decompose(_gudermannian())
    x_exact, _ = _exact_gudermannian(40)
    C = compile_program(prog, None, "gud_l").coefficients(GUD["t_k"], GUD["y"], [], 40)
    ok, err = _close(C[0], x_exact, 0.5)
    assert ok, err


def test_lane_form_gives_the_scalar_numbers_with_sine_and_cosine():
    """Lane by lane the 8-lane kernel's sine and cosine are the scalar kernel's (one libm call
    per lane, no fast-math): equal coefficients and outputs, bit for bit."""
    prog = decompose(_gudermannian())
    order, L = 12, 8
    scalar = compile_program(prog, order, "gud_s")
    lanes = compile_program(prog, order, "gud_v", lanes=L)
    Y = 0.1 + 0.15 * np.arange(L).reshape(L, 1)
    S = 0.2 * np.arange(L, dtype=float)
    CT = np.zeros((1, order + 1, L))
    WT = np.zeros((1, order + 1, L))
    prm = np.zeros(1)
    call_lanes(lanes, S, Y, order, prm, CT, WT)
    for lane in range(L):
        C, W = scalar.coefficients_and_outputs(S[lane], Y[lane], prm)
        assert np.array_equal(CT[:, :, lane], C)
        assert np.array_equal(WT[0, :order, lane], W[0, :order])


def test_evaluate_and_folding():
    x, = E.state("x")
    assert E.sin(E.const(0.5)).args == (math.sin(0.5),)
    assert E.cos(x) is E.cos(x)
    assert E.evaluate(E.sin(x) * E.cos(x), {"x": 0.3}) == math.sin(0.3) * math.cos(0.3)


def test_the_generated_evaluator_gives_evaluate_s_numbers():
    """gravturn.engine.expr.evaluator: one generated function for many roots (shared nodes
    once) gives, root by root, evaluate's very numbers -- on the round earth's orbit
    formulas and their first and second partials (what the sensitivities' orbit rows
    evaluate) at random states, and on the method III right-hand side with its time -- and
    raises where evaluate of a root raises (a division by zero), so that the caller can fall
    back root by root."""
    from gravturn.engine.derivatives import jacobian
    from gravturn.series.formulations import FORMULATIONS, kernel_code
    from gravturn.series.job import METHOD_III
    from gravturn.trajectory.state import orbit_formulas
    z, u, w = E.state("z u w")
    mu, R, om = E.params("mu R om")
    roots = orbit_formulas(mu, R, om, z, u, w, E.sqrt)
    leaves = (z, u, w, mu, R, om)
    first = [e for row in jacobian(roots, leaves) for e in row]
    second = [e for row in jacobian(first[:12], leaves) for e in row]
    exprs = list(roots) + first + second
    f = E.evaluator(exprs, ("z", "u", "w", "mu", "R", "om"))
    rng = np.random.default_rng(4)
    for _ in range(25):
        at = {"z": rng.uniform(0, 4e5), "u": rng.uniform(-8e3, 8e3), "w": rng.uniform(-3e3, 3e3),
              "mu": 3.986004418e14, "R": rng.uniform(6.3e6, 6.4e6), "om": rng.uniform(0, 1e-4)}
        got = f(*(at[k] for k in ("z", "u", "w", "mu", "R", "om")))
        want = [E.evaluate(e, at) for e in exprs]
        assert list(got) == want
    system = FORMULATIONS[kernel_code(METHOD_III)]()
    g = E.evaluator(system.rhs, system.state + system.params)
    vals = [rng.uniform(0.5, 2.0) for _ in system.state + system.params]
    at = dict(zip(system.state + system.params, vals))
    assert list(g(*vals, t=0.7)) == [E.evaluate(r, at, 0.7) for r in system.rhs]
    x = E.state("x")[0]
    for e in (x + E.const(math.inf), x * E.const(math.nan), x ** math.inf):
        # (numbers without a Python literal: inf and nan)
        assert repr(E.evaluator([e], ("x",))(0.5)[0]) == repr(E.evaluate(e, {"x": 0.5}))
    assert E.evaluator([], ("x",))(1.0) == () and E.evaluator([E.const(2.0)], ())() == (2.0,)
    # (another signature: the leaves read from the parameters where used, one value back)
    k = E.evaluator([x * x - 3.0], ("x",), ("y, s=1.0", ("y[1]",), True))
    assert k((None, 2.5)) == E.evaluate(x * x - 3.0, {"x": 2.5})
    h = E.evaluator([x + 1.0, 1.0 / x], ("x",))
    with pytest.raises(ZeroDivisionError):
        h(0.0)
    with pytest.raises(ZeroDivisionError):
        E.evaluate(1.0 / x, {"x": 0.0})
