"""The kernels of method III on an arc of a linear schedule (code VARYING) and of the rail,
generated from gravturn.series.formulations and served by gravturn.series.kernels: their
equations against the independent right-hand sides (eq1_truth.rhs, eq (1) by hand, with
engine_at, and eq1_truth's rail), their coefficients against sympy and against the recurrences at 50
digits, and the kernel contract (the state rows, the speed row the event functions read)."""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest

import gravturn as gt
from gravturn.dynamics import Aerodynamics, ArcEngine, pack_arc
from gravturn.engine import expr as E
from gravturn.engine.taylor import coefficients, decompose
from gravturn.layout import I_RCOS, I_RSIN, I_T0
from gravturn.series import continuation as cont
from gravturn.series.formulations import FORMULATIONS, VARYING, method_iii_linear, rail
from lie import lie_coefficients

S_K = 7.0  # the expansion point, s after the arc start


def _linear_arc():
    """A packed arc where thrust, flow, alpha and eps all vary, and a state on it."""
    env = gt.Environment(g=9.81, rho0=1.225, scale_height=8.4e3)
    prm = pack_arc(env, ArcEngine(thrust=1.5e6, mass_flow=480.0, alpha_deg=2.0, eps_deg=0.5,
                                  thrust_rate=-4.0e3, mass_flow_rate=-1.2, alpha_deg_rate=-0.15,
                                  eps_deg_rate=0.07),
                   Aerodynamics(5.0, 0.3, 0.1), m_start=9.0e4, t_start=3.0, x_ref=0.0,
                   z_ref=0.0)
    return prm, np.array([1.2e3, 4.5e3, 260.0, 610.0])


def _rail_arc(deg=85.0, speed=30.0):
    """The arc's parameters with a rail at ``deg``, and a state moving along it at ``speed``."""
    prm = pack_arc(gt.Environment(g=9.81, rho0=1.225, scale_height=8.4e3),
                   ArcEngine(thrust=4.0e4, mass_flow=16.0, alpha_deg=0.0, eps_deg=0.0),
                   Aerodynamics(0.1, 0.4, 0.0), m_start=1.0e3, t_start=0.0, x_ref=0.0,
                   z_ref=0.0)
    g = math.radians(deg)
    cr, sr = (0.0, 1.0) if deg == 90.0 else (math.cos(g), math.sin(g))
    prm[I_RCOS], prm[I_RSIN] = cr, sr
    return prm, np.array([3.0, 40.0, speed * cr, speed * sr])


CASES = {VARYING: _linear_arc, cont.RAIL: _rail_arc}


def _served(code, y, prm, order):
    """C and W of the kernel the step loops get for ``code`` (kernels.kernel_address)."""
    C = np.zeros((4, order + 1))
    W = np.zeros((cont.NWORK, order + 1))
    if code == VARYING:
        cont.method_coefficients(cont.METHOD_III, S_K, y, order, prm, C, W, varying=True)
    else:
        cont.method_coefficients(code, S_K, y, order, prm, C, W)
    return C, W


def test_both_are_served_by_the_engine():
    assert FORMULATIONS[VARYING] is method_iii_linear and FORMULATIONS[cont.RAIL] is rail
    assert cont.VARYING == VARYING


def test_linear_schedule_equations_are_the_hand_written_eq1():
    """Eq (1) as written in method_iii_linear evaluates to eq1_truth.rhs (eq (1) by hand),
    which forms T, A, B and the angles at t by engine_at (an independent hand-written
    kernel)."""
    from eq1_truth import rhs
    prm, y = _linear_arc()
    system = method_iii_linear()
    vals = dict(zip(system.state, y)) | {n: prm[s] for n, s in zip(system.params, system.slots)}
    out = np.zeros(4)
    rhs(prm[I_T0] + S_K, y, prm, out)
    got = [E.evaluate(r, vals, S_K) for r in system.rhs]
    assert np.allclose(got, out, rtol=1e-14, atol=0)


def test_rail_equations_are_the_reference_rail():
    """The rail as written in formulations.rail against the scipy reference's right-hand side
    (tests/eq1_truth.make_rail_rhs)."""
    from eq1_truth import make_rail_rhs
    prm, y = _rail_arc()
    system = rail()
    vals = dict(zip(system.state, y)) | {n: prm[s] for n, s in zip(system.params, system.slots)}
    want = make_rail_rhs(prm)(prm[I_T0] + S_K, y)
    got = [E.evaluate(r, vals, S_K) for r in system.rhs]
    assert np.allclose(got, want, rtol=1e-14, atol=0)


@pytest.mark.parametrize("code, order", [(VARYING, 3), (cont.RAIL, 3),
                                         pytest.param(cont.RAIL, 5, marks=pytest.mark.slow)])
def test_served_kernels_equal_sympy_lie_derivatives(code, order):
    """Exact Taylor coefficients (repeated total derivatives in sympy; 3 orders of the linear
    schedule's eq (1), whose sines and cosines make sympy's expressions grow fast)."""
    prm, y = CASES[code]()
    system = FORMULATIONS[code]()
    p = [prm[s] for s in system.slots]
    truth = lie_coefficients(system, y, p, S_K, order)
    C, _ = _served(code, y, prm, order)
    scale = np.abs(truth).max(axis=1, keepdims=True)
    assert np.all(np.abs(C - truth) <= 1e-13 * np.abs(truth) + 1e-15 * scale), C - truth


@pytest.mark.parametrize("order", [12, 19, 30])
@pytest.mark.parametrize("code", [VARYING, cont.RAIL])
def test_served_kernels_against_the_recurrences_at_50_digits(code, order):
    """Orders up to 19 (unrolled) and 30 (the loop form) against the same recurrences in
    mpmath, the series summed at half the radius (root test) to 1e-13 of its size; the speed
    row (what the event functions read) too."""
    prm, y = CASES[code]()
    prog = decompose(FORMULATIONS[code]())
    p = [prm[s] for s in prog.system.slots]
    with mpmath.workdps(50):
        S = coefficients(prog, mpmath.mpf(S_K), [mpmath.mpf(v) for v in y],
                         [mpmath.mpf(v) for v in p], order, mp=mpmath)
        exact = S[:4].astype(float)
        speed = np.array([float(v) for v in S[prog.outputs[0][1], :order]])
    rho = min(abs(exact[i, order]) ** (-1.0 / order) for i in range(4) if exact[i, order] != 0)
    hp = (0.5 * rho) ** np.arange(order + 1)
    C, W = _served(code, y, prm, order)
    assert np.all(np.abs((C - exact) @ hp) <= 1e-13 * (np.abs(exact) @ hp))
    assert abs((W[2, :order] - speed) @ hp[:order]) <= 1e-13 * (np.abs(speed) @ hp[:order])


def test_speed_rows():
    """Row 2 of the workspace: the speed ``|(u, w)|`` on a linear schedule; on the rail the
    signed speed along it, ``e . (u, w)`` (negative: sliding back)."""
    prm, y = _linear_arc()
    _, W = _served(VARYING, y, prm, 8)
    assert W[2, 0] == pytest.approx(math.hypot(y[2], y[3]), rel=1e-15)
    for speed in (30.0, -2.0):
        prm, y = _rail_arc(speed=speed)
        _, W = _served(cont.RAIL, y, prm, 8)
        assert W[2, 0] == pytest.approx(speed, rel=1e-14)


@pytest.mark.parametrize("deg", [85.0, 90.0])
def test_rail_rows_stay_on_the_rail(deg):
    """The rows of the rail kernel are the images of the motion along it: every coefficient
    of order >= 1 of (x, z) and of (u, w) is along ``e``; at 90 deg x and u stay exactly 0;
    from rest too (regular at v = 0)."""
    for speed in (30.0, 0.0):
        prm, y = _rail_arc(deg, speed)
        cr, sr = prm[I_RCOS], prm[I_RSIN]
        C, _ = _served(cont.RAIL, y, prm, 15)
        assert np.allclose(C[0, 1:] * sr, C[1, 1:] * cr, rtol=1e-14, atol=1e-300)
        assert np.allclose(C[2] * sr, C[3] * cr, rtol=1e-14, atol=1e-300)
        assert np.all(np.isfinite(C)) and C[3, 1] > 0.0  # accelerating up the rail
        if deg == 90.0:
            assert np.all(C[0, 1:] == 0.0) and np.all(C[2] == 0.0)
