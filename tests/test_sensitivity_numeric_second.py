"""Second derivatives by the numeric reference (``gt.sensitivity(..., method="numeric",
order=2)``, gravturn.sensitivities.reference_second: the second-order variational equations
by DOP853 arc by arc, composed by method III's formulas), against truth that shares none of
their derivation:

- one stage on the flat earth: central differences (Richardson-extrapolated) of the
  independent sympy variational integration of tests/test_sensitivity.py
  (tests/test_sensitivity_second.py's truth and check);
- several arcs on the flat earth: the same of tests/test_sensitivity_stages.py's (every
  arc's eq (1) in sympy in the case keys, the saltations by its own formulas;
  tests/test_sensitivity_second_stages.py's truth and allowance);
- two stages and a coast on a round, rotating earth: mixed central differences of the end of
  tests/test_round_earth.py's Cartesian inertial integration, the orbit rows too;
- a step schedule and pitch program, a linear schedule (the ``VARYING`` formulation's
  second-order system): mixed differences of the independent flight of
  tests/schedule_truth.py (tests/test_sensitivity_second_schedules.py's check);
- an exit area in the exponential atmosphere: mixed differences of the independent burn-out of
  tests/atmos_truth.py (tests/test_sensitivity_second_air.py's check);
- events (a terminal path angle, a terminal apogee in a coast, recorded ones): central
  differences of the independent variational integration with DOP853's own event finder
  (tests/events_truth.py; tests/test_sensitivity_second_events.py's check);

all to 1e-5 relative (floor: 1e-7 of the entry's natural size); the first derivatives of order 2
equal to order 1's (numeric) to 1e-9; and the numeric reference against method III on the same
flights (1e-8 relative plus 1e-9 of the entry's natural size).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import gravturn as gt
import test_sensitivity_second as one
import test_sensitivity_second_air as air
import test_sensitivity_second_events as with_events
import test_sensitivity_second_linear as linear
import test_sensitivity_second_schedules as schedules
import test_sensitivity_second_stages as arcs
from test_sensitivity import CLIMBER, LOB, reference
from test_sensitivity import _scale as one_scale
from test_sensitivity_stages import FALL, QUANTITIES, _flat, _scale

TOL = 1e-12
NQ = len(QUANTITIES)


def _against(res: gt.SensitivityResult, iii: gt.SensitivityResult, size: np.ndarray,
             kscale: np.ndarray) -> float:
    """The numeric Jacobian and Hessian within 1e-8 relative of method III's plus 1e-9 of each
    entry's natural size (``size``: the first derivatives', quantities x keys; ``kscale``:
    each key's size, at least one unit); the worst error in units of that allowance."""
    floor2 = 1e-9 * size[:, :, None] / kscale[None, None, :]
    units = np.abs(res.hessian[:NQ] - iii.hessian[:NQ]) / (1e-8 * np.abs(iii.hessian[:NQ])
                                                          + floor2)
    jac = np.abs(res.jacobian[:NQ] - iii.jacobian[:NQ]) / (1e-8 * np.abs(iii.jacobian[:NQ])
                                                         + 1e-9 * size)
    assert units.max() <= 1.0 and jac.max() <= 1.0, (units.max(), jac.max())
    return float(max(units.max(), jac.max()))


def _first_equal(case: gt.Case, keys, res: gt.SensitivityResult, size: np.ndarray) -> None:
    """The first derivatives of order 2 equal the numeric reference's of order 1 to 1e-9."""
    first = gt.sensitivity(case, list(keys), method="numeric", tol=TOL).jacobian[:NQ]
    assert np.all(np.abs(res.jacobian[:NQ] - first) <= 1e-9 * np.abs(first) + 1e-9 * size)


@pytest.mark.parametrize("d, keys, status", [
    (CLIMBER, ("launch.gamma_deg", "vehicle.thrust", "vehicle.mass_flow"), gt.Status.BURNOUT),
    (LOB, ("launch.w0", "vehicle.alpha_deg", "environment.scale_height"),
     gt.Status.GROUND_IMPACT),
], ids=["burnout", "ground"])
def test_one_stage_equals_differences_of_an_independent_integration(d, keys, status):
    case = gt.case_from_dict(d)
    res = gt.sensitivity(case, list(keys), method="numeric", tol=TOL, order=2)
    assert res.method == "numeric" and res.order == 2 and res.status is status
    np.testing.assert_array_equal(res.hessian, res.hessian.transpose(0, 2, 1))
    values, jac, _ = reference(d, keys)
    size = one_scale(values, d, keys)
    np.testing.assert_allclose(res.jacobian, jac, rtol=1e-7, atol=1e-9 * size.max())
    one._check(res, one._truth_hessian(d, keys, 1e-3), values, d, keys, 1e-5)
    _first_equal(case, keys, res, size)
    kscale = np.array([max(abs(float(d[k.split(".")[0]][k.split(".")[1]])), 1.0)
                       for k in keys])
    _against(res, gt.sensitivity(case, list(keys), tol=TOL, order=2), size, kscale)
    if status is gt.Status.GROUND_IMPACT:  # the altitude stays 0 at the moved end
        assert not res.hessian[QUANTITIES.index("z")].any()


def _check_arcs(d: dict, keys: tuple, status: gt.Status) -> gt.SensitivityResult:
    case = gt.case_from_dict(d)
    res = gt.sensitivity(case, list(keys), method="numeric", tol=TOL, order=2)
    assert res.method == "numeric" and res.status is status
    values, jac, _ = arcs.stages.reference(d, keys)
    size = _scale(values, d, keys)
    assert arcs.stages._misses(res.jacobian, jac, 1e-9 * size, keys) == []
    assert arcs._misses(res.hessian, arcs._truth_hessian(json.dumps(d), keys), d, keys,
                        values) == []
    _first_equal(case, keys, res, size)
    flat = _flat(d)
    kscale = np.array([max(abs(flat[k]), 1.0) for k in keys])
    _against(res, gt.sensitivity(case, list(keys), tol=TOL, order=2), size, kscale)
    return res


def test_two_stages_and_a_coast_equal_differences_of_an_independent_integration():
    res = _check_arcs(arcs.TWO, arcs.FAST_KEYS, gt.Status.BURNOUT)
    # (the burn time m_p/c of the last stage: t_cc = 2 m_p/c^3, t_{c m_p} = -1/c^2 exactly)
    assert res.d2("t", "stage.2.mass_flow", "stage.2.mass_flow") == \
        pytest.approx(2.0 * 8000.0 / 50.0 ** 3, rel=1e-12)


@pytest.mark.slow
def test_a_ground_impact_in_the_last_stage_and_many_keys():
    res = _check_arcs(FALL, arcs.FALL_KEYS, gt.Status.GROUND_IMPACT)
    assert not res.hessian[QUANTITIES.index("z")].any()
    _check_arcs(arcs.TWO, arcs.MANY_KEYS, gt.Status.BURNOUT)


def test_two_stages_on_a_round_rotating_earth_equal_mixed_differences():
    keys = ("stage.2.thrust", "environment.mu", "launch.gamma_deg")
    case = gt.case_from_dict(arcs.ROUND2)
    res = gt.sensitivity(case, list(keys), method="numeric", tol=TOL, order=2)
    iii = gt.sensitivity(case, list(keys), tol=TOL, order=2)
    assert res.status is gt.Status.BURNOUT and res.value("energy") < 0.0
    env = {k: v for k, v in arcs.ROUND2["environment"].items() if k != "earth"}
    flat = _flat(dict(arcs.ROUND2, environment=env)) | {"environment.mu": case.environment.mu}
    for ka, kb in [("stage.2.thrust", "environment.mu"), ("environment.mu", "environment.mu"),
                   ("launch.gamma_deg", "stage.2.thrust")]:
        got = np.array([res.d2(q, ka, kb) for q in arcs.ROWS])
        want = arcs._mixed(case, (ka, flat[ka]), (kb, flat[kb]), arcs.STEPS)
        floor = 1e-7 * np.abs(np.array([res.value(q) for q in arcs.ROWS])) \
            / (abs(flat[ka]) * abs(flat[kb]))
        assert np.all(np.abs(got - want) <= 1e-5 * np.abs(want) + floor), (ka, kb, got, want)
        # and method III's, the orbit rows too
        other = np.array([iii.d2(q, ka, kb) for q in arcs.ROWS])
        assert np.all(np.abs(got - other) <= 1e-8 * np.abs(other) + 1e-2 * floor)


def _same_as_iii(res: gt.SensitivityResult, case: gt.Case, keys: tuple) -> None:
    """The numeric reference's Jacobian and Hessian within 1e-8 relative of method III's on
    the same flight (plus 1e-9 of the largest entry of each quantity's row)."""
    iii = gt.sensitivity(case, list(keys), order=2)
    for got, want in ((res.jacobian, iii.jacobian), (res.hessian, iii.hessian)):
        scale = np.abs(want).reshape(len(want), -1).max(axis=1)
        floor = 1e-9 * scale.reshape((-1,) + (1,) * (want.ndim - 1))
        assert np.all(np.abs(got - want) <= 1e-8 * np.abs(want) + floor)


def test_a_step_schedule_and_pitch_program_equals_mixed_differences():
    pairs = [(a, b) for a in range(3) for b in range(a, 3)]
    res = schedules._check(schedules.ONE, schedules.ONE_KEYS, pairs, method="numeric")
    assert res.method == "numeric" and res.order == 2
    # the burn time t1 + (m_p - c0 t1)/c1: d2/dc1^2 = 2 (m_p - c0 t1)/c1^3 exactly
    assert res.hessian[0, 2, 2] == pytest.approx(2.0 * (25000.0 - 250.0 * 30.0) / 200.0 ** 3,
                                                 rel=1e-12)
    _same_as_iii(res, gt.case_from_dict(schedules.ONE), schedules.ONE_KEYS)


def test_a_linear_schedule_equals_mixed_differences():
    keys = linear.ONE_KEYS[1:4]  # (the knot's time, flow and thrust: the rates' quantities)
    res = schedules._check(linear.ONE_LINEAR, keys, [(0, 0), (0, 1), (1, 1), (0, 2), (2, 2)],
                           method="numeric")
    _same_as_iii(res, gt.case_from_dict(linear.ONE_LINEAR), keys)


def test_an_exit_area_in_the_exponential_atmosphere_equals_mixed_differences():
    keys = ("vehicle.exit_area", "environment.p0", "vehicle.thrust")
    res = air._check("exponential", keys, [(a, b) for i, a in enumerate(keys) for b in keys[i:]],
                     air.FLAT_ROWS, method="numeric")
    assert res.d2("z", "vehicle.exit_area", "environment.p0") != 0.0
    _same_as_iii(res, gt.case_from_dict(air.CASES["exponential"]), keys)


def test_a_terminal_path_angle_on_one_stage_equals_differences_of_an_independent_flight():
    event = gt.Event(kind="path_angle", value=82.2, terminal=True)
    res = with_events._check(with_events.ONE, with_events.ONE_KEYS, (event,), [],
                             gt.Status.EVENT, method="numeric")
    assert res.method == "numeric"
    assert np.all(np.abs(res.hessian[QUANTITIES.index("gamma_deg")]) <= 1e-12)


def test_a_terminal_apogee_in_a_coast_and_recorded_events():
    keys = ("launch.w0", "stage.1.thrust", "stage.1.coast_time")
    res = with_events._check(with_events.ARCH, keys, (gt.Event(kind="apogee", terminal=True),),
                             [], gt.Status.EVENT, method="numeric")
    assert not res.hessian[QUANTITIES.index("w")].any()  # (the apogee holds w = 0)
    own = [dict(kind="vertical_speed", value=600.0)]
    rec = with_events._check(with_events.ONE, with_events.ONE_KEYS,
                             (gt.Event(kind="altitude", value=3000.0, direction="rising"),),
                             own, gt.Status.BURNOUT, method="numeric")
    plain = gt.sensitivity(gt.case_from_dict(with_events.ONE), list(with_events.ONE_KEYS),
                           order=2, method="numeric")
    assert len(rec.events) == 2
    np.testing.assert_allclose(rec.hessian, plain.hessian, rtol=1e-12, atol=0.0)
