"""Second derivatives (``gt.sensitivity(..., order=2)``) of flights with linear schedules and
linear pitch programs (``interpolate = "linear"``: thrust, flow and angles ramp between their
knots; method III's ``VARYING`` formulation), against truth that shares none of their
derivation: the mixed Richardson differences of test_sensitivity_second_schedules of the
independent flight of tests/schedule_truth.py (its own linear interpolation of the knots,
propellant root, sequencing; DOP853 knot to knot), to 1e-5 relative (floor 1e-7 of each
entry's natural size); the first derivatives of order 2 equal to order 1's to 1e-9; what
still refuses.
"""

from __future__ import annotations

import copy

import pytest

import gravturn as gt
from refusals import assert_refused
from test_sensitivity_schedules import LINEAR, PITCH
from test_sensitivity_second_schedules import ONE, _check

#: One stage, linear: the flow ramps 250 -> 200 kg/s and the thrust 8e5 -> 7e5 N over the
#: first 30 s (then held), alpha through its pitch rows (1 -> 2 deg by 15 s, 0.5 deg by 50 s).
ONE_LINEAR = copy.deepcopy(ONE)
ONE_LINEAR["name"] = "one linear"
ONE_LINEAR["stage"][0]["interpolate"] = "linear"
ONE_KEYS = ("stage.1.mass_flow", "stage.1.schedule.1.t", "stage.1.schedule.1.mass_flow",
            "stage.1.schedule.1.thrust", "stage.1.alpha_deg")


def test_a_linear_schedule_and_pitch_program_on_one_stage():
    # every pair: the rates' second derivatives in the knot time (1, 1), the flow's and the
    # time's (the burned mass, the burn time), the thrust's, the angle's at ignition
    _check(ONE_LINEAR, ONE_KEYS, [(a, b) for a in range(5) for b in range(a, 5)])


LINEAR_KEYS = ("stage.1.schedule.1.t", "stage.1.schedule.2.mass_flow", "stage.1.mass_flow",
               "stage.1.schedule.1.alpha_deg", "stage.1.schedule.3.t",
               "stage.1.propellant_mass", "stage.1.schedule.2.eps_deg", "launch.gamma_deg",
               "stage.2.thrust", "stage.1.schedule.4.thrust")


@pytest.mark.slow
def test_two_stages_a_linear_schedule_a_coast_and_a_constant_stage():
    # (the interval 40..60 s is constant, its rates moved by the knot at 60 s: key 4)
    _check(LINEAR, LINEAR_KEYS, [(0, 0), (0, 1), (1, 1), (1, 2), (2, 2), (3, 0), (3, 3),
                                 (4, 4), (4, 0), (5, 2), (5, 5), (6, 6), (6, 3), (7, 7),
                                 (8, 8), (8, 1), (9, 9), (9, 4)])


PITCH_KEYS = ("stage.1.alpha_deg", "stage.1.schedule.1.t", "stage.1.schedule.2.t",
              "stage.1.schedule.2.mass_flow", "stage.1.cl", "environment.scale_height",
              "launch.speed")


@pytest.mark.slow
def test_a_linear_pitch_program_with_entries_between_its_rows():
    _check(PITCH, PITCH_KEYS, [(0, 0), (0, 1), (1, 1), (2, 2), (2, 3), (3, 3), (4, 0),
                               (4, 4), (5, 5), (5, 2), (6, 6), (6, 0)])


@pytest.mark.parametrize("method", ["III", "numeric"])
def test_a_linear_schedule_that_ramps_the_thrust_on_a_rail_is_refused(method):
    # (either method: the rail's constrained motion takes a constant engine; a rail or a kick
    # before a schedule that holds it, by method III: test_sensitivity_second_liftoff_linear)
    rail = dict(ONE_LINEAR, launch=dict(ONE_LINEAR["launch"], rail_length=20.0))
    assert_refused(lambda: gt.sensitivity(gt.case_from_dict(rail), "stage.1.thrust",
                                          order=2, method=method),
                   "stage.1.schedule.1.thrust")
