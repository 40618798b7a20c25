"""Sensitivities where the slices meet: a scheduled stage with a nozzle exit area in the
standard atmosphere, a launch rail with exit areas and a step schedule, a kick before a
linear schedule (the mends of a review of the merged slices: the exit area's and p0's chain
were lost on a scheduled stage, a knot ramping the engine under the lift-off was accepted).

Truth: Richardson-extrapolated central differences of gravturn's plain flight (`simulate`, tol
1e-12) -- not independent of the equations, but of the derivative machinery under test (the
tangent columns, the chains, the composition); the plain flight itself is checked against an
independent integration of the standard atmosphere in tests/test_atmosphere_reference.py, of
the schedules in tests/test_linear_schedule_reference.py and of the lift-off in
tests/test_sensitivity_liftoff.py.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

import gravturn as gt
from gravturn.errors import InputError
from gravturn.sweeps.points import point_dict

Q = ("x", "z", "u", "w")

US76_STEP = {
    "name": "us76, two stages, a step schedule, exit areas",
    "environment": {"earth": "round", "atmosphere": "us76", "rotation_rate": 7.2921159e-5},
    "launch": {"speed": 60.0, "gamma_deg": 89.0},
    "stage": [
        {"m0": 3.0e5, "thrust": 4.5e6, "mass_flow": 1480.0, "propellant_mass": 2.4e5,
         "area": 10.5, "cd": 0.3, "exit_area": 5.0, "jettison_mass": 1.2e4, "coast_time": 10.0,
         "schedule": [{"t": 40.0, "thrust": 3.6e6, "mass_flow": 1200.0},
                      {"t": 70.0, "thrust": 4.5e6, "mass_flow": 1480.0}]},
        {"thrust": 6.0e5, "mass_flow": 177.0, "propellant_mass": 3.3e4, "area": 10.5,
         "cd": 0.3, "eps_deg": -9.9, "exit_area": 1.5},
    ],
}
RAIL_EXIT = {
    "name": "a rail, exit areas, a step schedule",
    "environment": {"g": 9.81, "rho0": 1.225, "scale_height": 8.4e3, "p0": 101325.0},
    "launch": {"speed": 0.0, "gamma_deg": 89.6, "rail_length": 200.0},
    "stage": [
        {"m0": 1.2e5, "thrust": 1.8e6, "mass_flow": 600.0, "propellant_mass": 9.0e4,
         "area": 4.9, "cd": 0.3, "exit_area": 1.2, "jettison_mass": 8.0e3, "coast_time": 5.0,
         "schedule": [{"t": 50.0, "thrust": 1.5e6, "mass_flow": 500.0}]},
        {"thrust": 2.5e5, "mass_flow": 80.0, "propellant_mass": 1.6e4, "area": 4.9, "cd": 0.3,
         "exit_area": 0.4},
    ],
}


def _end(d: dict, key: str, value: float) -> np.ndarray:
    case = gt.case_from_dict(point_dict(d, [key], [value]))
    e = gt.simulate(case, tol=1e-12).end
    return np.array([getattr(e, q) for q in Q])


def _differences(d: dict, key: str, value: float, rel: float = 1e-4) -> np.ndarray:
    h = rel * abs(value)

    def central(s):
        return (_end(d, key, value + s) - _end(d, key, value - s)) / (2 * s)
    return (4 * central(h / 2) - central(h)) / 3


@pytest.mark.parametrize("d, key, value", [
    (US76_STEP, "stage.1.exit_area", 5.0),
    (US76_STEP, "stage.1.schedule.1.thrust", 3.6e6),
    (RAIL_EXIT, "stage.1.exit_area", 1.2),
    (RAIL_EXIT, "environment.p0", 101325.0),
    (RAIL_EXIT, "launch.rail_length", 200.0),
], ids=["us76-step-exit-area", "us76-step-knot", "rail-exit-area", "rail-p0", "rail-length"])
def test_derivatives_where_the_slices_meet(d, key, value):
    res = gt.sensitivity(gt.case_from_dict(copy.deepcopy(d)), key, tol=1e-12)
    got = np.array([res.d(q, key) for q in Q])
    truth = _differences(d, key, value)
    assert np.all(np.abs(truth) > 0.0)  # (the key moves the end: a 0 would be a lost chain)
    np.testing.assert_allclose(got, truth, rtol=1e-6)


def test_a_knot_ramping_the_engine_under_the_lift_off_is_refused():
    d = copy.deepcopy(RAIL_EXIT)
    d["stage"][0]["interpolate"] = "linear"
    # knots that hold the thrust through the rail (equal values at ignition and at 20 s)
    d["stage"][0]["schedule"] = [{"t": 20.0, "thrust": 1.8e6}, {"t": 50.0, "thrust": 1.5e6}]
    case = gt.case_from_dict(d)
    gt.simulate(case)  # (the nominal flight is a valid one)
    with pytest.raises(InputError, match=r"stage.1.schedule.1.thrust.*ramp the engine before the lift-off"):
        gt.sensitivity(case, "stage.1.schedule.1.thrust")
