"""The equation engine (gravturn.engine): expressions, their Taylor decomposition, and the
LLVM kernels generated from them, against independent truth.

- sympy: the Taylor coefficients y^(n)(t_k)/n! by repeated total derivatives of the
  right-hand side (Lie derivatives), exact rational arithmetic, orders 0..6;
- mpmath: the same recurrences at 50 digits, orders 0..25, the series summed at a step inside
  its radius (what an integrator uses);
- eq (1) as written in gravturn.series.formulations against eq1_truth.rhs (eq (1) by hand); the lane
  form against the scalar one.
"""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest

from gravturn.engine import expr as E
from gravturn.engine.llvm import compile_program
from gravturn.series.formulations import method_i, method_ii, method_iii
from gravturn.engine.taylor import System, coefficients, decompose
from lie import lie_coefficients


def synthetic():
    """A system that uses every operation, scalar subexpressions and t."""
    a, b = E.state("a b")
    t = E.time()
    p, q = E.params("p q")
    k = E.exp(p * q) / (1.0 + q)             # parameters only: a scalar slot
    da = k * b - a / (2.0 + t) + E.sqrt(1.0 + a * a) * q + E.log(1.5 + a * b * t)
    db = -(b ** 1.5) * p + E.exp(-a) / (b + 1.0) - t * t ** 3.0 + (a - b) ** 2.0
    return System(("a", "b"), (da, db), ("p", "q"))


def _case_iii():
    """The packed parameters of the paper's vehicle, the parameters of eq (1) in their order
    (what the reference evaluators read), a state."""
    import gravturn as gt
    from gravturn.dynamics import pack
    case = gt.preset("paper-regular")
    prm = pack(case)
    p = np.array([prm[i] for i in method_iii().slots])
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
        packed = prm
    else:
        packed, prm, y = _case_iii()
        system, t_k = method_iii(), 2.5
    truth = lie_coefficients(system, y, prm, t_k, order)
    prog = decompose(system)
    ref = coefficients(prog, t_k, y, prm, order)[:len(y)]
    kernel = compile_program(prog, order).coefficients(t_k, y, packed)
    compact = _compact(prog).coefficients(t_k, y, packed, order)
    scale = np.abs(truth).max(axis=1, keepdims=True)
    for got in (ref, kernel, compact):
        assert np.all(np.abs(got - truth) <= 1e-13 * np.abs(truth) + 1e-15 * scale), got - truth


@pytest.mark.parametrize("which", ["synthetic", "method_iii"])
def test_high_orders_against_mpmath(which):
    """Orders 0..25 in double against the same recurrences at 50 digits; the series summed at
    a step of half the radius must agree to 1e-14 of its size."""
    if which == "synthetic":
        system, y, prm, t_k, h = synthetic(), [0.3, 0.7], [0.4, -0.25], 0.6, 0.2
        packed = prm
    else:
        packed, prm, y = _case_iii()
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
                compile_program(prog, order).coefficients(t_k, y, packed),
                _compact(prog).coefficients(t_k, y, packed, order)):
        for i in range(len(y)):
            err = abs(float(got[i] @ hp) - float(ex_sum[i]))
            assert err <= 1e-14 * float(ex_abs[i]), (which, i, err, float(ex_abs[i]))


def _compact(prog):
    """``prog``'s kernel in the compact form (gravturn.engine.compact), the order a run-time
    argument."""
    from gravturn.engine.compact import emit_compact
    return compile_program(prog, None, "compact", text=emit_compact(prog, "compact"))


def test_the_compact_form_makes_the_loop_forms_coefficients():
    """The compact form (the operations a table, read by one loop) and the loop form (a loop
    per operation) make the same operations in the same order: the same coefficients and
    outputs to the bit, at orders 1, 2 and 15, on method III's second-order variational system
    (products, quotients, the sine and cosine pair, a square root) and on the synthetic
    system (every operation); and the compact form's IR does not grow with the system."""
    from gravturn.engine.compact import emit_compact
    from gravturn.engine.variational import variational
    packed, _, y4 = _case_iii()
    wrt = ("T", "c", "w")
    v1 = variational(method_iii(), wrt)
    second = decompose(variational(v1.system, wrt).system)
    rng = np.random.default_rng(5)
    y2 = np.concatenate([y4, rng.uniform(-2.0, 2.0, second.nstate - 4)])
    for prog, y, prm in ((second, y2, packed), (decompose(synthetic()), [0.3, 0.7], [0.4, -0.25])):
        loop = compile_program(prog, None, "loop", optimise=False)
        compact = _compact(prog)
        for order in (1, 2, 15):
            a = loop.coefficients_and_outputs(1.5, y, prm, order)
            b = compact.coefficients_and_outputs(1.5, y, prm, order)
            np.testing.assert_array_equal(a[0], b[0])
            np.testing.assert_array_equal(a[1], b[1])
    small = emit_compact(decompose(method_iii()), "f").count("\n")
    large = emit_compact(second, "f").count("\n")
    assert len(second.series_ops) > 20 * len(decompose(method_iii()).series_ops)
    assert large < 2 * small, (small, large)


def test_rhs_written_once_equals_the_kernel_rhs():
    """The expression of eq (1) evaluates to eq1_truth.rhs (eq (1) by hand)."""
    from eq1_truth import rhs
    prm_full, p, y = _case_iii()
    system = method_iii()
    vals = dict(zip(system.state, y)) | dict(zip(system.params, p))
    out = np.zeros(4)
    rhs(prm_full[3] + 2.5, y, prm_full, out)
    got = [E.evaluate(r, vals, 2.5) for r in system.rhs]
    assert np.allclose(got, out, rtol=1e-14, atol=0)


def test_lane_kernel_gives_the_scalar_kernels_numbers():
    """The 8-lane form computes, lane by lane, the scalar function's operations (no fast-math):
    the coefficients of the scalar kernel on every lane, the speed row too -- each lane with a
    state and a parameter vector of its own (lane-minor parameters: a sweep over any key)."""
    from lanecall import call_lanes
    packed, _, y = _case_iii()
    order, L = 15, 8
    prog = decompose(method_iii())
    scalar = compile_program(prog, order)
    lanes = compile_program(prog, order, "lanes", lanes=L)
    Y = np.array([y + [10.0 * l, 3.0 * l, 0.5 * l, -0.25 * l] for l in range(L)])
    S = 1.0 + 0.1 * np.arange(L)
    PL = np.array([packed * (1.0 + 0.01 * l) for l in range(L)])  # every parameter moved
    CT = np.zeros((4, order + 1, L))
    WT = np.zeros((3, order + 1, L))
    call_lanes(lanes, S, Y, order, PL, CT, WT)
    for lane in range(L):
        C, W = scalar.coefficients_and_outputs(S[lane], Y[lane], PL[lane])
        assert np.array_equal(CT[:, :, lane], C)
        assert np.array_equal(WT[2, :order, lane], W[2, :order])
    C0, _ = scalar.coefficients_and_outputs(S[1], Y[1], PL[0])
    assert not np.array_equal(CT[:, :, 1], C0)  # lane 1 did read its own parameters


def _launch_state(formulation):
    """The independent variable, the state in the formulation's variables and the packed
    parameters at the launch of the paper's regular start (eqs 15, 24: chi = beta = 0,
    eta = xi = 1, chi' = u0/v*, eta' = w0/v*, beta' = -u0/v*, xi' = w0/v*)."""
    import gravturn as gt
    from gravturn.dynamics import pack
    case = gt.preset("paper-regular")
    la, vs = case.launch, case.v_star
    return {method_i: (0.0, [0.0, 1.0, la.u0 / vs, la.w0 / vs]),
            method_ii: (1.0, [0.0, 1.0, -la.u0 / vs, la.w0 / vs]),
            method_iii: (2.0, [120.0, 350.0, la.u0 + 3.0, la.w0 + 20.0])}[formulation] + \
        (pack(case),)


@pytest.mark.parametrize("formulation", [method_i, method_ii, method_iii])
def test_speed_output_is_the_speed_series(formulation):
    """Row 2 of the workspace holds the series of the formulation's speed (what the event
    functions read): its value is sqrt of the sum of squares the state gives."""
    t, y, prm = _launch_state(formulation)
    _, W = compile_program(decompose(formulation()), 6).coefficients_and_outputs(t, y, prm)
    if formulation is method_iii:
        v = math.hypot(y[2], y[3])
    else:
        v = math.hypot(y[3], y[1] * y[2])  # sqrt(Q^2 + (eta chi')^2)
    assert W[2, 0] == pytest.approx(v, rel=1e-15)


def assert_kernels_match_mpmath(prog, t, y, prm, orders=(12, 40)):
    """The loop form at every order of ``orders`` and the unrolled kernel at the first,
    against the recurrences at 50 digits: the series summed at half the radius (root test on
    the exact coefficients) agree to 1e-13 of its size.  Returns the ``(C, W)`` of every
    kernel call checked."""
    loop = compile_program(prog, None, "loop")
    p = [prm[s] for s in prog.system.slots]
    checked = []
    for order in orders:
        with mpmath.workdps(50):
            exact = coefficients(prog, mpmath.mpf(t), [mpmath.mpf(v) for v in y],
                                 [mpmath.mpf(v) for v in p], order, mp=mpmath)[:4].astype(float)
        rho = min(abs(exact[i, order]) ** (-1.0 / order) for i in range(4)
                  if exact[i, order] != 0.0)
        hp = (0.5 * rho) ** np.arange(order + 1)
        got = [loop.coefficients_and_outputs(t, y, prm, order)]
        if order == orders[0]:
            got.append(compile_program(prog, order).coefficients_and_outputs(t, y, prm))
        for C, _ in got:
            err = np.abs((C - exact) @ hp)
            assert np.all(err <= 1e-13 * (np.abs(exact) @ hp)), err
        checked += got
    return checked


@pytest.mark.parametrize("formulation", [method_i, method_ii, method_iii])
def test_loop_form_and_unrolled_kernel_against_mpmath(formulation):
    """The loop form (the order a run-time argument; the global series' high orders) and the
    unrolled kernel sum the same terms in other orders: against the recurrences at 50 digits,
    the series summed at half the radius (root test on the exact coefficients) agree to 1e-13
    of its size at orders 12 and (loop form) 40, the speed row's value too."""
    t, y, prm = _launch_state(formulation)
    for _, W in assert_kernels_match_mpmath(decompose(formulation()), t, y, prm):
        assert W[2, 0] == pytest.approx(
            math.hypot(y[2], y[3]) if formulation is method_iii else
            math.hypot(y[3], y[1] * y[2]), rel=1e-15)