"""gt.sensitivity(method="numeric") of flights that lift off from a launch rail or rise
vertically to a pitch-over kick (gravturn.sensitivities.reference_liftoff: the rail's
formulation and every free arc with a tangent column per key by DOP853, the release located by
a DOP853 event), against truth that shares none of its derivation: the Richardson-extrapolated
central differences of tests/test_sensitivity_liftoff.py's flight, integrated there by DOP853
at rtol 1e-13 from the physics itself (the motion along the rail, the kick's turn, free flight;
flat, and round in inertial polar coordinates), and of tests/atmos_truth.py in the 1976
standard atmosphere (tests/test_sensitivity_numeric_us76.py's check); within 1e-7 relative or
1e-9 of the derivative's scale (that file's allowance); then numeric against method III on the
same flights, within 1e-8 relative or 1e-9 of the scale.
"""

from __future__ import annotations

import numpy as np
import pytest

import gravturn as gt
from test_sensitivity_liftoff import (QUANTITIES, RISER, ROCKET, ROCKET_KEYS, _assert_close,
                                      _case, _round, _truth_jacobians)

TOL = 1e-12


def _against_iii(got: np.ndarray, want: np.ndarray, what: str) -> float:
    """``got`` (numeric) within 1e-8 relative of ``want`` (method III), or 1e-9 of each key's
    scale; the worst error in units of that allowance."""
    scale = np.abs(want).max(axis=-2, keepdims=True)
    units = np.abs(got - want) / (1e-8 * np.abs(want) + 1e-9 * scale + 1e-300)
    assert np.all(units <= 1.0), (what, np.argwhere(units > 1.0), units.max())
    return float(units.max())


def _check(case: gt.Case, keys: dict, levels=(), rel: dict | None = None,
           events: tuple = ()) -> gt.SensitivityResult:
    """The numeric reference's derivatives of ``case`` along ``keys`` (their values) at the
    end, at the lift-off's record and at each altitude level's first crossing against the
    truth's, and everything (``events`` too) against method III's."""
    located = [gt.Event(kind="altitude", value=lv) for lv in levels] + list(events)
    res = gt.sensitivity(case, list(keys), method="numeric", tol=TOL, events=located)
    iii = gt.sensitivity(case, list(keys), tol=TOL, events=located)
    assert res.method == "numeric" and res.trajectory.method == "numeric"
    assert [n for n, _ in res.events] == [n for n, _ in iii.events]
    want = _truth_jacobians(case, tuple(keys), tuple(keys.values()), levels, rel)
    rows = [res.quantities.index(q) for q in QUANTITIES]
    _assert_close(res.jacobian[rows], want["end"], "end")
    names = {lv: f"altitude={lv:g}" for lv in levels}
    for n, J in want.items():
        if n != "end":
            got = np.array([[res.event_d(names.get(n, n), q, k) for k in keys]
                            for q in QUANTITIES])
            _assert_close(got, J, str(n))
    _against_iii(res.jacobian, iii.jacobian, "end against III")
    if res.events:
        _against_iii(res.event_jacobians, iii.event_jacobians, "events against III")
    return res


def test_a_rail_from_rest_at_burnout_at_the_release_and_at_events_on_and_off_the_rail():
    res = _check(gt.case_from_dict(ROCKET), ROCKET_KEYS, levels=(125.0, 2000.0))
    assert [n for n, _ in res.events] == ["altitude=125", "rail release", "altitude=2000"]
    # the release moves with the rail's length as the rail's speed there says: dt/dL = 1/v
    assert res.event_d("rail release", "t", "launch.rail_length") == pytest.approx(
        1.0 / res.event_value("rail release", "speed"), rel=1e-10)


def test_a_rail_left_at_a_release_speed_from_a_start_speed():
    _check(_case(ROCKET, rail_length=None, rail_release_speed=35.0, speed=4.0),
           {"launch.rail_release_speed": 35.0, "launch.speed": 4.0, "launch.gamma_deg": 84.0,
            "vehicle.thrust": 40.0e3})


def test_a_vertical_rise_to_a_kick_at_a_speed():
    _check(gt.case_from_dict(RISER), {"launch.kick_speed": 30.0, "launch.kick_deg": 3.0,
                                      "vehicle.thrust": 4.0e5, "launch.z0": 15.0,
                                      "vehicle.cd": 0.35}, rel={"vehicle.cd": 1e-2})


def test_a_kick_at_a_time_and_a_terminal_event_its_turn_crosses():
    case = _case(RISER, kick_speed=None, kick_time=4.0)
    keys = {"launch.kick_time": 4.0, "launch.kick_deg": 3.0, "launch.t0": 0.0,
            "vehicle.mass_flow": 120.0}
    res = _check(case, keys, events=(gt.Event(kind="path_angle", value=88.0),))
    assert [n for n, _ in res.events] == ["path_angle=88", "pitch-over kick"]
    stop = gt.sensitivity(case, list(keys), method="numeric", events=[
        gt.Event(kind="path_angle", value=88.0, terminal=True)])
    assert stop.trajectory.status is gt.Status.EVENT
    assert np.array_equal(stop.jacobian, res.event_jacobians[0])


def test_a_rail_never_left_ends_on_it():
    res = _check(_case(ROCKET, rail_length=1.0e4), {"vehicle.thrust": 40.0e3,
                                                   "launch.gamma_deg": 84.0,
                                                   "launch.rail_length": 1.0e4})
    assert res.events == () and res.d("x", "launch.rail_length") == 0.0


def test_a_rail_on_a_round_rotating_earth():
    _check(_round(gt.case_from_dict(ROCKET)), {"launch.rail_length": 12.0,
                                               "launch.gamma_deg": 84.0,
                                               "environment.rotation_rate": 7.2921159e-5})


@pytest.mark.slow
def test_a_kick_on_a_round_rotating_earth_and_two_stages_after_a_kick():
    _check(_round(gt.case_from_dict(RISER)), {
        "launch.kick_speed": 30.0, "launch.kick_deg": 3.0, "environment.mu": 3.986004418e14,
        "environment.radius": 6.378137e6, "vehicle.thrust": 4.0e5})
    import json
    d = json.loads(json.dumps(RISER))
    v = d.pop("vehicle")
    d["stage"] = [dict(v, jettison_mass=3000.0, coast_time=4.0),
                  dict(thrust=1.0e5, mass_flow=30.0, propellant_mass=900.0, area=2.0,
                       cd=0.3, alpha_deg=0.5)]
    _check(gt.case_from_dict(d), {"launch.kick_speed": 30.0, "launch.kick_deg": 3.0,
                                  "stage.1.thrust": 4.0e5, "stage.1.coast_time": 4.0,
                                  "stage.2.thrust": 1.0e5})


def test_a_vertical_rise_and_kick_in_the_standard_atmosphere():
    """Two stages and a coast on the round earth in us76 (tests/atmos_truth.py's truth)."""
    from test_sensitivity_numeric_us76 import _check as us76_check
    us76_check("kick", ("launch.kick_deg", "launch.kick_speed", "stage.1.exit_area",
                        "stage.2.thrust"))
