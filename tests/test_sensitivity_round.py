"""Sensitivities on a round, rotating earth (method III, one stage): against Richardson-
extrapolated central differences of the independent integration of test_round_earth.py
(Cartesian inertial coordinates, DOP853 at rtol 1e-13: none of the kernel's formulation or
its variational equations), for launch, vehicle and round-earth keys; and the refusals of
what this slice does not cover."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import gravturn as gt
from gravturn.errors import InputError
from test_round_earth import OMEGA, ROTATING, _two_stage, truth_jacobian

QUANTITIES = ("x", "z", "speed", "gamma_deg")


def _case() -> gt.Case:
    c = gt.preset("paper-regular")
    return dataclasses.replace(c, environment=gt.Environment(
        earth="round", rotation_rate=OMEGA, rho0=c.environment.rho0,
        scale_height=c.environment.scale_height))


@pytest.mark.parametrize("keys,values", [
    (("vehicle.thrust", "environment.rotation_rate", "launch.gamma_deg"),
     (1.555e7, OMEGA, 80.0)),
    pytest.param(("environment.mu", "environment.radius", "vehicle.mass_flow", "vehicle.cd"),
                 (3.986004418e14, 6.378137e6, 2029.0, 0.15), marks=pytest.mark.slow),
])
def test_round_earth_derivatives_equal_differences_of_an_independent_integration(keys,
                                                                                 values):
    case = _case()
    res = gt.sensitivity(case, list(keys), tol=1e-12)
    J = truth_jacobian(case, keys, values, QUANTITIES)
    rows = [res.quantities.index(q) for q in QUANTITIES]
    got = res.jacobian[rows]
    scale = np.abs(J).max(axis=1, keepdims=True)
    err = np.abs(got - J)
    assert np.all(err <= 1e-7 * np.abs(J) + 1e-9 * scale), (err / (np.abs(J) + 1e-300))


def test_two_stages_with_a_coast_on_a_round_rotating_earth():
    """The flight of several arcs on a round earth: stage, launch and earth keys against the
    same independent truth."""
    case = _two_stage(**ROTATING)
    keys = ("stage.2.thrust", "environment.rotation_rate", "launch.gamma_deg")
    values = (2.5e5, OMEGA, 88.0)
    res = gt.sensitivity(case, list(keys), tol=1e-12)
    J = truth_jacobian(case, keys, values, QUANTITIES)
    got = res.jacobian[[res.quantities.index(q) for q in QUANTITIES]]
    scale = np.abs(J).max(axis=1, keepdims=True)
    assert np.all(np.abs(got - J) <= 1e-7 * np.abs(J) + 1e-9 * scale), got - J


def test_what_the_round_earth_slice_does_not_cover_is_refused():
    case = _case()
    # (the numeric reference on a round earth is covered since: test_sensitivity_numeric_multi.py;
    # its events too since: test_sensitivity_numeric_events.py; not with second derivatives)
    # (second derivatives on a round earth are covered since: test_sensitivity_second_round.py;
    # with events since: test_sensitivity_second_events.py; by the numeric reference since:
    # test_sensitivity_numeric_second.py, with events too)
    with pytest.raises(InputError) as ei:
        gt.sensitivity(case, ["environment.g"])  # no g on a round earth
    assert ei.value.field == "wrt"
    with pytest.raises(InputError) as ei:  # and no mu on a flat one
        gt.sensitivity(gt.preset("paper-regular"), ["environment.mu"])
    assert ei.value.field == "wrt"
