"""The event functions written once (gravturn.series.event_functions) and every form made from
or checked against them: the step loops' compiled event values and path-angle branch in each
method's variables, the event polynomials' linear forms, the scipy functions of the numeric
reference, the gradients and Hessians of the event-time derivatives.

Independent truths: the event functions written out here by hand (the physical meaning of
each event), central differences for the derivatives."""

import math

import numpy as np
import pytest

import gravturn as gt
from gravturn import events as ev
from gravturn import _reference
from gravturn.layout import (E_A0, E_AW, E_C, E_POLY, EV_ALTITUDE, EV_PATH_ANGLE,
                             EV_RAIL_DISTANCE, EV_SPEED, EV_VERTICAL_SPEED, I_RCOS, I_RSIN, I_RX,
                             I_RZ)
from gravturn.prepared import prepare
from gravturn.series import event_functions as F
from gravturn.series.event_location import accept, event_value, linearize_events
from gravturn.series.arithmetic import horner
from gravturn.series.variables import to_physical, to_series

RAIL = (math.cos(1.2), math.sin(1.2), 3.0, -2.0)  # rcos, rsin, rx, rz


def truth(etype, y, lv, rail=RAIL):
    """Each event's meaning, written out independently of the package."""
    x, z, u, w = y
    if etype == EV_ALTITUDE:
        return z - lv
    if etype == EV_VERTICAL_SPEED:
        return w - lv
    if etype == EV_SPEED:
        return math.hypot(u, w) - lv
    if etype == EV_RAIL_DISTANCE:
        return (x - rail[2]) * rail[0] + (z - rail[3]) * rail[1] - lv
    # the path angle: v sin(gamma - level)
    return math.hypot(u, w) * math.sin(math.atan2(w, u) - lv)


def states(n, seed):
    rng = np.random.default_rng(seed)
    speed = rng.uniform(5.0, 3000.0, n)
    gamma = rng.uniform(-3.0, 3.0, n)
    return np.column_stack([rng.uniform(-1e4, 1e5, n), rng.uniform(0.0, 8e4, n),
                            speed * np.cos(gamma), speed * np.sin(gamma)])


TYPES = (EV_ALTITUDE, EV_VERTICAL_SPEED, EV_PATH_ANGLE, EV_SPEED, EV_RAIL_DISTANCE)


@pytest.mark.parametrize("etype", TYPES)
def test_the_definitions_mean_the_events(etype):
    """value_function (Python generated from the expressions) equals the event written out."""
    f = F.value_function(etype)
    for y in states(50, etype):
        lv = 0.7 if etype == EV_PATH_ANGLE else 1234.5
        g, t = f(y, lv, *RAIL), truth(etype, y, lv)
        assert g == pytest.approx(t, rel=1e-12, abs=1e-9 * (1.0 + abs(lv) + np.abs(y).max()))


@pytest.mark.parametrize("method", ["I", "II", "III"])
@pytest.mark.parametrize("etype", [EV_ALTITUDE, EV_VERTICAL_SPEED, EV_PATH_ANGLE, EV_SPEED])
def test_the_step_loops_event_values_in_each_methods_variables(method, etype):
    """event_value (the compiled step loops' form, in the method's own variables) is the
    definition's value at the same physical state, and accept keeps the definition's branch."""
    run = prepare(gt.preset("paper-regular"), method, 1e-12, 1000)
    C = np.zeros((5, 2))
    W = np.zeros((8, 2))
    ys = np.empty(4)
    for y in states(40, 100 + etype):
        to_series(run.code, y, run.prm, ys)
        C[:4, 0] = ys
        lv = -0.4 if etype == EV_PATH_ANGLE else 2000.0
        g = event_value(etype, lv, run.code, C, W, 1, 0.0, run.prm)
        t = truth(etype, y, lv)
        assert g == pytest.approx(t, rel=1e-9, abs=1e-9 * (abs(lv) + np.abs(y).max()))
        # the branch: the velocity within 90 deg of the level (every zero of the others)
        branch = math.cos(math.atan2(y[3], y[2]) - lv) > 0.0 if etype == EV_PATH_ANGLE \
            else True
        assert accept(etype, lv, run.code, C, 1, 0.0, run.prm) == branch
        assert F.on_branch(etype, y, lv) == branch
    assert not F.on_branch(EV_PATH_ANGLE, (0.0, 0.0, -1.0, -1.0), math.radians(45.0))


@pytest.mark.parametrize("method", ["I", "II", "III", "rail"])
def test_the_event_polynomials_linear_forms(method):
    """The linear forms of the step loops' event polynomials: in physical variables (method
    III, the rail: the rail's speed along it) the affine function itself; in methods I and II
    a function of the same sign in their variables."""
    run = prepare(gt.preset("paper-regular"), "III" if method == "rail" else method, 1e-12,
                  1000)
    code = 4 if method == "rail" else run.code
    prm = run.prm.copy()
    prm[[I_RCOS, I_RSIN, I_RX, I_RZ]] = RAIL
    types = [EV_ALTITUDE, EV_VERTICAL_SPEED, EV_PATH_ANGLE, EV_SPEED, EV_RAIL_DISTANCE]
    table = np.array([[t, 0.3 if t == EV_PATH_ANGLE else 1500.0, 0.0, 0.0] for t in types])
    lin = linearize_events(table, code, prm)
    ys = np.empty(4)
    for y in states(40, 7):
        to_series(code, y, prm, ys)
        for e, t in enumerate(types):
            assert lin[e, E_AW] == 0.0  # (the speed series' weight: the speed's sign only)
            if lin[e, E_POLY] == 0.0:  # no polynomial: sampled
                assert t == EV_SPEED and code != 4 or t == EV_PATH_ANGLE and code < 3
                continue
            g = lin[e, E_A0:E_A0 + 4] @ ys + lin[e, E_C]
            lv = table[e, 1]
            if code == 4 and t == EV_SPEED:  # on the rail: the velocity along it
                want = y[2] * RAIL[0] + y[3] * RAIL[1] - lv
            else:
                want = truth(t, y, lv)
            if code >= 3:
                assert g == pytest.approx(want, rel=1e-12, abs=1e-9 * np.abs(y).max())
            elif t == EV_RAIL_DISTANCE:
                continue  # (a rail's event only: methods I and II fly no rail)
            elif abs(want) > 1e-6 * np.abs(y).max():
                assert np.sign(g) == np.sign(want)


@pytest.mark.parametrize("etype", TYPES)
def test_gradients_and_hessians_against_differences(etype):
    """gradient and hessian (the engine's differentiation of the definitions) against central
    differences of the event written out here."""
    lv = 0.9 if etype == EV_PATH_ANGLE else 700.0
    for y in states(10, 40 + etype):
        g = F.gradient(etype, y, lv, RAIL)
        H = F.hessian(etype, y, lv, RAIL)
        for i in range(4):
            d = np.zeros(4)
            d[i] = 1e-3 * max(1.0, abs(y[i]))
            num = (truth(etype, y + d, lv) - truth(etype, y - d, lv)) / (2 * d[i])
            assert g[i] == pytest.approx(num, rel=1e-6, abs=1e-9)
            gp, gm = F.gradient(etype, y + d, lv, RAIL), F.gradient(etype, y - d, lv, RAIL)
            np.testing.assert_allclose(H[i], (gp - gm) / (2 * d[i]), rtol=1e-5, atol=1e-12)


def test_the_numeric_references_event_functions_are_the_definitions():
    """scipy_functions and the rail's stops evaluate the one definition."""
    user = [gt.Event(kind="altitude", value=5000.0), gt.Event(kind="apogee"),
            gt.Event(kind="path_angle", value=30.0)]
    fns = ev.scipy_functions(user, 1e-3)
    for y in states(20, 3):
        assert fns[0](0.0, y) == truth(EV_ALTITUDE, y, 0.0)
        assert fns[1](0.0, y) == pytest.approx(truth(EV_ALTITUDE, y, 5000.0), abs=1e-9)
        assert fns[2](0.0, y) == pytest.approx(truth(EV_VERTICAL_SPEED, y, 0.0), abs=1e-12)
        assert fns[3](0.0, y) == pytest.approx(truth(EV_PATH_ANGLE, y, math.radians(30.0)),
                                               rel=1e-12, abs=1e-9)
        assert fns[4](0.0, y) == pytest.approx(math.hypot(y[2], y[3]) - 1e-3, rel=1e-14)
    assert fns[0].terminal and fns[0].direction == -1.0 and not fns[3].terminal


@pytest.mark.parametrize("method", ["I", "II", "III"])
def test_event_values_along_a_step_of_a_flight(method):
    """event_value at points inside a real step (its polynomial, the method's variables) is
    the definition's value at the state there (the same polynomial summed, turned physical)."""
    case = gt.preset("paper-regular")
    run = prepare(case, method, 1e-12, 1000)
    tr = gt.simulate(case, method)
    piece = tr.pieces[0]
    C = np.ascontiguousarray(piece.BLOCK[3, :5])
    W = np.zeros((8, C.shape[1]))
    order = C.shape[1] - 1
    hs = C[4, 1]
    ys, y = np.empty(4), np.empty(4)
    for frac in (0.0, 0.25, 0.5, 0.9):
        h = frac * hs
        for i in range(4):
            ys[i] = horner(C[i], order, h)
        to_physical(run.code, ys, run.prm, y)
        for etype, lv in ((EV_ALTITUDE, 3000.0), (EV_VERTICAL_SPEED, 150.0),
                          (EV_PATH_ANGLE, 1.1), (EV_SPEED, 400.0)):
            g = event_value(etype, lv, run.code, C, W, order, h, run.prm)
            assert g == pytest.approx(truth(etype, y, lv), rel=1e-9,
                                      abs=1e-9 * (abs(lv) + np.abs(y).max()))


def test_the_rail_distance_on_the_rail():
    """The rail's distance along it from its foot, by the compiled form (physical variables on
    the rail) and the numeric reference's rail stop, is the distance written out."""
    run = prepare(gt.preset("paper-regular"), "III", 1e-12, 1000)
    prm = run.prm.copy()
    prm[[I_RCOS, I_RSIN, I_RX, I_RZ]] = RAIL
    C = np.zeros((5, 2))
    W = np.zeros((8, 2))
    stop = _reference.rail_event(EV_RAIL_DISTANCE, 25.0, 1.0, prm)
    speed = _reference.rail_event(EV_SPEED, 40.0, 1.0, prm)
    for y in states(20, 11):
        C[:4, 0] = y
        want = truth(EV_RAIL_DISTANCE, y, 25.0)
        assert event_value(EV_RAIL_DISTANCE, 25.0, 4, C, W, 1, 0.0, prm) == \
            pytest.approx(want, rel=1e-12, abs=1e-9)
        assert stop(0.0, y) == pytest.approx(want, rel=1e-12, abs=1e-9)
        assert speed(0.0, y) == pytest.approx(math.hypot(y[2], y[3]) - 40.0, rel=1e-13)
    assert stop.terminal and stop.direction == 1.0
