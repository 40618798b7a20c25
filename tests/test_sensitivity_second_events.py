"""Second derivatives (``gt.sensitivity(..., order=2)``) of flights with events -- recorded
ones (the case's ``[[event]]`` tables, ``events=``), which leave the end where it is, and
terminal ones, whose time moves to second order -- against truth that shares none of their
derivation: the independent variational integration of tests/test_sensitivity_events.py
(eq (1) of every arc in sympy in the case keys, DOP853 at rtol 1e-13 with the saltation at
every switching time, the events located by DOP853's own event finder, each event function
written there in sympy and the first-order motion of its time by the implicit function
theorem) differentiated once more by central differences in each key at steps ``h`` and
``h/2``, Richardson-extrapolated (error O(h^4)): to 1e-5 relative (floor 1e-7 of each entry's
natural size), the first derivatives of order 2 equal to order 1's to 1e-9 and the event
points' the same.
"""

from __future__ import annotations

import copy
import functools
import json

import numpy as np
import pytest

import gravturn as gt
import test_sensitivity_events as events_truth
from test_sensitivity_events import ARCH, ONE, THREE, _value_of
from test_sensitivity_second_stages import _changed

E = gt.Event
QUANTITIES = events_truth.QUANTITIES


def _end_jacobian(d: dict, keys: tuple, events: tuple, change: tuple) -> np.ndarray:
    """The independent first derivatives of the end of case dict ``d`` (with ``events``)
    where the key ``change[0]`` is ``change[1]``: the sympy system of ``d``'s arcs (the same
    structure, in the key symbols) evaluated at the changed keys, not re-derived."""
    built = events_truth.reference_system(json.dumps(d), keys)
    saved = events_truth.reference_system
    events_truth.reference_system = lambda text, k: built
    try:
        (_, jac, _), _ = events_truth.reference(_changed(d, *change), keys, events)
    finally:
        events_truth.reference_system = saved
    return jac


#: The relative steps of the differences where the default's (1e-3) is not the best
#: compromise of the truncation (O(h^4)) and the integration's noise (over h): the launch
#: angle's (84 deg) close to the path angle of the event (82.2 deg), the derivatives growing
#: fast in it.
STEPS = {"launch.gamma_deg": 5e-5}


@functools.lru_cache(maxsize=None)
def _truth(text: str, keys: tuple, events: tuple) -> np.ndarray:
    """``H[q, a, b] = d/dk_b (dq/dk_a)`` at the end by central differences of the
    independent first derivatives at steps ``h`` and ``h/2``, Richardson-extrapolated."""
    d = json.loads(text)
    H = np.zeros((len(QUANTITIES), len(keys), len(keys)))
    for b, kb in enumerate(keys):
        x0 = _value_of(d, kb)
        h = STEPS.get(kb, 1e-3) * max(abs(x0), 1.0)

        def D(step):
            return (_end_jacobian(d, keys, events, (kb, x0 + step))
                    - _end_jacobian(d, keys, events, (kb, x0 - step))) / (2.0 * step)
        H[:, :, b] = (4.0 * D(0.5 * h) - D(h)) / 3.0
    return H


def _check(d: dict, keys: tuple, extra: tuple, own: list, status: gt.Status,
           method: str = "III") -> gt.SensitivityResult:
    """order 2 of case dict ``d`` with its own ``[[event]]`` tables ``own`` and the caller's
    ``extra`` events against the independent truth (module docstring), by ``method``."""
    full = dict(copy.deepcopy(d), event=own) if own else d
    case = gt.case_from_dict(full)
    res = gt.sensitivity(case, list(keys), order=2, events=extra, method=method)
    first = gt.sensitivity(case, list(keys), events=extra, method=method)
    assert res.status is status is first.status
    (values, jac, _), points = events_truth.reference(d, keys, tuple(case.events) + extra)
    kv = np.array([max(abs(_value_of(d, k)), 1.0) for k in keys])
    size = np.maximum(np.abs(values), 1.0)[:, None] / kv[None, :]
    # the first derivatives of order 2: order 1's; the event points: order 1's, the same
    assert np.all(np.abs(res.jacobian - first.jacobian) <= 1e-9 * np.abs(first.jacobian)
                  + 1e-9 * size)
    assert np.all(np.abs(res.jacobian - jac) <= 1e-7 * np.abs(jac) + 1e-9 * size)
    assert res.events == first.events and [n for n, *_ in points] == [n for n, _ in res.events]
    np.testing.assert_array_equal(res.event_jacobians, first.event_jacobians)
    np.testing.assert_array_equal(res.hessian, res.hessian.transpose(0, 2, 1))
    want = _truth(json.dumps(d), keys, tuple(case.events) + extra)
    floor = 1e-7 * size[:, :, None] / kv[None, None, :]
    bad = np.abs(res.hessian - want) > 1e-5 * np.abs(want) + floor
    assert not bad.any(), [(QUANTITIES[i], keys[a], keys[b], res.hessian[i, a, b],
                            want[i, a, b]) for i, a, b in zip(*np.nonzero(bad))]
    return res


ONE_KEYS = ("launch.gamma_deg", "stage.1.thrust", "stage.1.mass_flow")


def test_a_terminal_path_angle_on_one_stage_equals_differences_of_an_independent_flight():
    # (the path angle's function atan2(w, u) - level is curved: its g_yy enters t_ab)
    res = _check(ONE, ONE_KEYS, (E(kind="path_angle", value=82.2, terminal=True),), [],
                 gt.Status.EVENT)
    assert np.all(np.abs(res.hessian[QUANTITIES.index("gamma_deg")]) <= 1e-12)


def test_recorded_events_leave_the_end_and_its_second_derivatives_where_they_are():
    own = [dict(kind="vertical_speed", value=600.0)]
    res = _check(ONE, ONE_KEYS, (E(kind="altitude", value=3000.0, direction="rising"),), own,
                 gt.Status.BURNOUT)
    plain = gt.sensitivity(gt.case_from_dict(ONE), list(ONE_KEYS), order=2)
    assert len(res.events) == 2
    np.testing.assert_allclose(res.hessian, plain.hessian, rtol=1e-12, atol=0.0)
    # (the burn time m_p/c: t_cc = 2 m_p/c^3 exactly)
    assert res.d2("t", "stage.1.mass_flow", "stage.1.mass_flow") == \
        pytest.approx(2.0 * 15400.0 / 140.0 ** 3, rel=1e-12)


def test_a_terminal_apogee_in_a_coast_between_two_stages():
    keys = ("launch.w0", "stage.1.thrust", "stage.1.coast_time")
    d = copy.deepcopy(ARCH)
    res = _check(d, keys, (E(kind="apogee", terminal=True),), [], gt.Status.EVENT)
    assert not res.hessian[QUANTITIES.index("w")].any()  # (the apogee holds w = 0)
    assert not res.hessian[:, :, 2].any()  # (the coast's length does not reach its apogee)


@pytest.mark.slow
@pytest.mark.parametrize("d, keys, extra, own, status", [
    (ONE, ("launch.speed", "launch.z0", "stage.1.cd", "stage.1.alpha_deg", "environment.g",
           "environment.scale_height"), (E(kind="altitude", value=20000.0, terminal=True),),
     [], gt.Status.EVENT),
    (THREE, ("launch.gamma_deg", "stage.1.thrust", "stage.1.jettison_mass",
             "stage.1.coast_time", "stage.2.mass_flow", "stage.2.alpha_deg"),
     (E(kind="path_angle", value=30.0),),
     [dict(kind="altitude", value=150000.0, terminal=True, name="150 km")], gt.Status.EVENT),
    (ARCH, ("launch.u0", "stage.1.mass_flow", "stage.2.thrust", "stage.2.cl",
            "environment.rho0"), (E(kind="apogee"), E(kind="altitude", value=3000.0)), [],
     gt.Status.GROUND_IMPACT),
], ids=["terminal-altitude", "terminal-in-stage-2", "recorded-then-ground"])
def test_second_derivatives_with_events(d, keys, extra, own, status):
    _check(d, keys, extra, own, status)


# ---- a round, rotating earth: mixed differences of the independent Cartesian flight -----------

ROUND_ROWS = ("t", "x", "z", "speed", "gamma_deg", "speed_inertial", "apoapsis_alt", "energy")


def _round_mixed(case: gt.Case, a: tuple, b: tuple, level: float) -> np.ndarray:
    """``d2(row)/da db`` where the independent Cartesian inertial flight of
    tests/test_round_earth.py first rises through ``level`` (a terminal altitude event), by
    the four-point mixed difference at relative steps 2e-3 and 1e-3, Richardson-extrapolated
    (``a``, ``b``: ``(key, value)``, two keys)."""
    from gravturn.sweeps import point_case
    from test_round_earth import _truth as round_truth
    (ka, va), (kb, vb) = a, b
    ha, hb = 2e-3 * abs(va), 2e-3 * abs(vb)

    def end(da, db):
        t = round_truth(point_case(case, [ka, kb], [va + da, vb + db]), altitude=level)
        return np.array([t[q] for q in ROUND_ROWS])

    def D(s):
        return (end(s * ha, s * hb) - end(s * ha, -s * hb) - end(-s * ha, s * hb)
                + end(-s * ha, -s * hb)) / (4.0 * s * s * ha * hb)
    return (4.0 * D(0.5) - D(1.0)) / 3.0


def test_a_terminal_altitude_on_a_round_rotating_earth_equals_mixed_differences():
    from test_sensitivity_round import _case
    case, level = _case(), 40000.0
    a, b = ("vehicle.thrust", case.vehicle.thrust), ("environment.mu", case.environment.mu)
    event = E(kind="altitude", value=level, direction="rising", terminal=True)
    res = gt.sensitivity(case, [a[0], b[0]], order=2, events=event)
    assert res.status is gt.Status.EVENT and res.value("z") == pytest.approx(level, rel=1e-12)
    got = np.array([res.d2(q, a[0], b[0]) for q in ROUND_ROWS])
    want = _round_mixed(case, a, b, level)
    floor = 1e-7 * np.maximum(np.abs([res.value(q) for q in ROUND_ROWS]), 1.0) / (a[1] * b[1])
    assert np.all(np.abs(got - want) <= 1e-5 * np.abs(want) + floor), (got, want)
    assert got[ROUND_ROWS.index("z")] == 0.0
