"""gt.sensitivity(method="numeric") in the 1976 standard atmosphere and with thrust against
ambient pressure (``vehicle.exit_area``, ``stage.K.exit_area``, ``environment.p0``): a column
per key by DOP853 on the arc's own formulation, layer by layer
(gravturn.sensitivities.reference_columns), against truth that shares nothing with gravturn:
the Richardson-extrapolated central differences of tests/atmos_truth.py (its own us76, the
thrust ``T - p(z) Ae``, staging, a Cartesian integration on the round earth, DOP853 at rtol
1e-13 stopped at every layer boundary) of tests/test_sensitivity_us76.py, within 1e-7 relative
with a floor of 1e-9 of each row's scale (that file's allowance); then numeric against method
III on the same flights (1e-8 relative plus 1e-9 of the row's scale), and the refusals that
remain.
"""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest

import gravturn as gt
from test_sensitivity_us76 import (CASES, FLAT_ROWS, ONE_STAGE_KEYS, ROUND_ROWS, _assert_close,
                                   _case, _truth, _truth_jacobian, _where)

TOL = 1e-12
WORST: list[float] = []  # (the worst ratio of error to allowance of each check)


def _check(name: str, keys, level: float | None = None) -> gt.SensitivityResult:
    """The end's derivatives (and at the rise through ``level``) of case ``name`` by the
    numeric reference against the truth's and against method III's."""
    d = CASES[name]
    rows = ROUND_ROWS if d["environment"].get("earth") == "round" else FLAT_ROWS
    values = [_where(d, k)[0][_where(d, k)[1]] for k in keys]
    events = [gt.Event(kind="altitude", value=level)] if level is not None else []
    res = gt.sensitivity(_case(d), list(keys), method="numeric", tol=TOL, events=events)
    iii = gt.sensitivity(_case(d), list(keys), tol=TOL, events=events)
    assert res.method == "numeric" and res.trajectory.method == "numeric"
    want = _truth(json.dumps(d))
    for q in rows[1:]:
        assert res.value(q) == pytest.approx(want[q], rel=1e-9, abs=1e-6), q
    got = np.array([[res.d(q, k) for k in keys] for q in rows])
    WORST.append(_assert_close(got, _truth_jacobian(name, keys, rows), values))
    _assert_close(res.jacobian, iii.jacobian, np.ones(len(keys)), rel=1e-8)
    if level is not None:
        ev, rows = f"altitude={level:g}", tuple(q for q in rows if q != "z")
        assert [n for n, _ in res.events] == [n for n, _ in iii.events] == [ev]
        got = np.array([[res.event_d(ev, q, k) for k in keys] for q in rows])
        WORST.append(_assert_close(got, _truth_jacobian(name, keys, rows, level), values))
        _assert_close(res.event_jacobians[0], iii.event_jacobians[0], np.ones(len(keys)),
                      rel=1e-8)
    return res


def test_one_stage_on_a_flat_earth_through_five_boundaries():
    _check("flat", ONE_STAGE_KEYS)


def test_one_stage_on_a_round_rotating_earth_and_at_an_event():
    _check("round", ("vehicle.exit_area", "vehicle.thrust", "vehicle.area"), 3.0e4)


@pytest.mark.parametrize("name,keys", [
    ("exponential", ("vehicle.exit_area", "environment.p0", "vehicle.thrust")),
    ("exponential, two stages", ("stage.1.exit_area", "stage.2.exit_area", "environment.p0",
                                 "stage.1.coast_time", "environment.rho0")),
])
def test_the_exponential_atmosphere_with_an_exit_area(name, keys):
    _check(name, keys)


@pytest.mark.parametrize("name,keys", [
    ("two stages", ("stage.1.exit_area", "stage.2.exit_area", "stage.2.thrust",
                    "stage.1.coast_time")),
    ("lofted", ("vehicle.exit_area", "vehicle.thrust", "launch.gamma_deg", "vehicle.cd")),
    ("above 86 km", ("vehicle.thrust", "vehicle.exit_area", "launch.z0", "launch.speed")),
])
def test_stages_coasts_and_boundaries_crossed_up_and_down(name, keys):
    """Seven boundaries and a coast; up through two and back down through both (the
    columns pass each boundary by the saltation, zero to rounding: the air is continuous)."""
    _check(name, keys)


def test_a_terminal_event_in_stage_2_in_the_standard_atmosphere_as_method_iii():
    """A recorded path angle in stage 1 and a terminal altitude in stage 2 (after the coast,
    seven boundaries): numeric against method III (the second check)."""
    events = [gt.Event(kind="path_angle", value=60.0),
              gt.Event(kind="altitude", value=1.0e5, terminal=True)]
    keys = ["stage.1.exit_area", "stage.2.thrust", "stage.1.coast_time", "launch.gamma_deg"]
    case = _case(CASES["two stages"])
    res = gt.sensitivity(case, keys, method="numeric", tol=TOL, events=events)
    iii = gt.sensitivity(case, keys, tol=TOL, events=events)
    assert res.status is gt.Status.EVENT and [n for n, _ in res.events] == \
        [n for n, _ in iii.events] == [e.name for e in events]
    held = res.quantities.index("gamma_deg")  # (the path angle's: zero to rounding there)
    assert np.all(np.abs(res.event_jacobians[0, held]) <= 1e-12)
    rows = [i for i in range(len(res.quantities)) if i != held]
    _assert_close(res.event_jacobians[0, rows], iii.event_jacobians[0, rows],
                  np.ones(len(keys)), rel=1e-8)
    _assert_close(res.event_jacobians[1], iii.event_jacobians[1], np.ones(len(keys)), rel=1e-8)
    assert np.array_equal(res.jacobian, res.event_jacobians[-1])


# --- what stays refused ------------------------------------------------------------------------

def test_the_numeric_reference_keeps_the_refusals_that_still_hold_in_the_new_air():
    # (the standard atmosphere and exit areas by numeric were refused, naming
    # environment.atmosphere or the exit_area: covered now, and so is the lift-off, refused
    # naming the method; second derivatives after a regular start are taken since,
    # test_sensitivity_numeric_second.py, test_sensitivity_second_us76.py, and after a
    # lift-off, test_sensitivity_second_liftoff.py)
    from gravturn.sensitivities import check_case
    for name in ("flat", "exponential", "two stages"):
        assert check_case(_case(copy.deepcopy(CASES[name])), "numeric") == "numeric"


def test_an_event_at_a_layer_boundarys_level_is_one_crossing_each_way():
    """An altitude event whose level is a layer boundary's: the numeric reference stops at the
    boundary and starts the next layer there, where the event's function is zero to rounding;
    each crossing is recorded once (it was recorded again 1e-14 s into the next layer, or lost
    when the boundary's stop sorted first), as method III records it, and the derivatives at
    both crossings, to first and second order, are method III's."""
    from gravturn.model.atmosphere import US76_LAYERS
    d = dict(environment=dict(atmosphere="us76", g=9.80665),
             launch=dict(speed=50.0, gamma_deg=86.0),
             stage=[dict(m0=1e4, thrust=2e5, mass_flow=80.0, propellant_mass=4000.0,
                         area=0.5, cd=0.3, cl=0.02, alpha_deg=0.2, exit_area=0.3,
                         coast_time=1000.0, coast_cd=0.4)])
    case = gt.case_from_dict(d)
    event = gt.Event(kind="altitude", value=US76_LAYERS[0].z_hi)
    flights = [gt.simulate(case, m, events=event) for m in ("numeric", "III")]
    names = [[r.name for r in f.events] for f in flights]
    assert names[0] == names[1] == [event.name, event.name, "ground_impact"]
    assert np.allclose([r.t for r in flights[0].events], [r.t for r in flights[1].events],
                       rtol=0.0, atol=1e-6)
    for order in (1, 2):
        num = gt.sensitivity(case, ["stage.1.thrust"], method="numeric", order=order,
                             events=event)
        iii = gt.sensitivity(case, ["stage.1.thrust"], order=order, events=event)
        assert [n for n, _ in num.events] == [n for n, _ in iii.events]
        scale = np.abs(iii.event_jacobians).max(axis=1, keepdims=True)
        assert np.all(np.abs(num.event_jacobians - iii.event_jacobians)
                      <= 1e-7 * np.abs(iii.event_jacobians) + 1e-9 * scale)
