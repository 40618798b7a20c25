"""Sweeps and Monte Carlo over vehicle and environment keys (gravturn.sweeps.family): the points
are validated and packed on arrays, every lane flies its own vehicle, and each point still
equals its own gt.simulate; the points the array checks accept are exactly those the case
accepts."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import gravturn as gt
import gravturn.sweeps as sw
from gravturn.caseio import case_from_dict, case_to_dict
from gravturn.errors import InputError
from gravturn.sweeps import family
from gravturn.sweeps.points import point_dict

PAPER = gt.preset("paper-regular")

def _same(res, i, tr):
    """Point ``i`` of the sweep equals the trajectory ``tr`` to the bit."""
    e = tr.end
    want = {"t": e.t, "x": e.x, "z": e.z, "u": e.u, "w": e.w, "mass": e.mass,
            "n_steps": tr.n_steps, "error_estimate": tr.error_estimate}
    for k, v in want.items():
        assert getattr(res, k)[i] == v, (i, k, getattr(res, k)[i], v)
    assert res.status[i] == tr.status.code


@pytest.mark.parametrize("method", ["III", "I", "II"])
def test_vehicle_and_environment_sweep_equals_simulate_point_by_point(method):
    """Eight keys at once, every point a vehicle of its own (burn times differ, so every lane
    ends at its own time), launch angles low enough for some ground impacts: each point is its
    own simulate, to the bit."""
    rng = np.random.default_rng(3)
    n = 27
    values = {
        "vehicle.thrust": rng.uniform(1.3e7, 1.7e7, n),
        "vehicle.mass_flow": rng.uniform(1800.0, 2300.0, n),
        "vehicle.propellant_mass": rng.uniform(2.5e5, 3.0e5, n),
        "vehicle.cd": rng.uniform(0.1, 0.3, n),
        "vehicle.alpha_deg": rng.choice([0.0, 2.0, 3.5], n),
        "environment.scale_height": rng.uniform(2.0e4, 3.0e4, n),
        "environment.g": rng.uniform(9.7, 9.9, n),
        "launch.gamma_deg": np.where(np.arange(n) % 5 == 0, 4.0, rng.uniform(30.0, 89.0, n)),
    }
    res = gt.sweep(PAPER, values, grid=False, tol=1e-10, method=method, workers=1,
                   progress=False)
    statuses = {str(s) for s in res.status}
    assert "burnout" in statuses and "ground_impact" in statuses
    for i in range(n):
        case = sw.point_case(PAPER, res.names, res.inputs[i])
        _same(res, i, gt.simulate(case, method, tol=1e-10))


def test_family_points_take_the_array_path(monkeypatch):
    """A Monte Carlo over vehicle keys builds no case per point (the base case once a chunk),
    and its
    points equal simulate's."""
    from gravturn.sweeps import chunk
    calls = []
    real = chunk.case_from_dict

    def counted(d, *a, **k):
        calls.append(1)
        return real(d, *a, **k)
    monkeypatch.setattr(chunk, "case_from_dict", counted)
    res = gt.monte_carlo(PAPER, {"vehicle.thrust": ("normal", 1.555e7, 1.5e5),
                                 "vehicle.cd": ("uniform", 0.1, 0.2),
                                 "environment.scale_height": ("normal", 26000.0, 500.0)},
                         samples=200, seed=5, tol=1e-9, workers=1, progress=False)
    assert len(calls) <= 8  # one base case per chunk, not one per point (200)
    for i in (0, 57, 199):
        case = sw.point_case(PAPER, res.names, res.inputs[i])
        _same(res, i, gt.simulate(case, "III", tol=1e-9))


def test_rejected_points_of_a_family_get_the_cases_own_message():
    """A point the checks reject (propellant above the lift-off mass, a negative drag
    coefficient, a burn time beyond the limit) is marked invalid with the case's own words;
    the others fly."""
    values = {"vehicle.propellant_mass": [2.8e5, 8.0e5, 2.8e5, 2.8e5],
              "vehicle.cd": [0.15, 0.15, -0.2, 0.15],
              "vehicle.mass_flow": [2000.0, 2000.0, 2000.0, 1e-8]}
    res = gt.sweep(PAPER, values, grid=False, tol=1e-9, workers=1, progress=False,
                   invalid="mark")
    assert [str(s) for s in res.status] == ["burnout", "invalid_input", "invalid_input", "invalid_input"]
    for i, key in ((1, "vehicle.propellant_mass"), (2, "vehicle.cd"), (3, "vehicle.")):
        assert key in res.messages[i]
        with pytest.raises(InputError) as err:
            sw.point_case(PAPER, res.names, res.inputs[i])
        assert str(err.value) in res.messages[i]


def _cross_limits(name):
    """The values of a field at the limits of the vehicle's own checks, the other fields
    the paper case's: propellant below the lift-off mass, burn time within its limits."""
    from gravturn.model.checks import MAX_BURN_TIME, MIN_BURN_TIME
    v = PAPER.vehicle
    return {"m0": [v.propellant_mass],
            "propellant_mass": [v.m0, v.mass_flow * MIN_BURN_TIME, v.mass_flow * MAX_BURN_TIME],
            "mass_flow": [v.propellant_mass / MAX_BURN_TIME,
                          v.propellant_mass / MIN_BURN_TIME]}.get(name, [])


def _edges(name, lo, hi, floor):
    """Values at and around a field's limits (its range, floor and the vehicle's own checks),
    and some that no field accepts."""
    out = [0.0, -0.0, -1.0, 1.0, 0.5, 2.0e4, math.nan, math.inf, -math.inf, 1e-300, 1e300]
    for b in (lo, hi, floor, *_cross_limits(name)):
        if b is not None:
            out += [b, math.nextafter(b, -math.inf), math.nextafter(b, math.inf)]
    return out


_RANGES = [(sec, name, rule) for sec, table in family.FAMILY_RANGES.items()
           for name, rule in table.items()]


@st.composite
def _point(draw):
    """Up to four family fields of the paper case moved to edge values or ordinary ones."""
    chosen = draw(st.lists(st.sampled_from(_RANGES), min_size=1, max_size=4,
                           unique_by=lambda r: r[:2]))
    names, row = [], []
    for sec, name, rule in chosen:
        base = float(getattr(getattr(PAPER, sec), name))
        floor = family.FLOORS.get((sec, name))
        v = draw(st.one_of(st.sampled_from(_edges(name, rule[0], rule[1], floor)),
                           st.floats(0.0, 3.0).map(lambda f, b=base: b * f)))
        names.append(f"{sec}.{name}")
        row.append(v)
    return names, row


@settings(max_examples=600, deadline=None)
@given(_point())
def test_array_checks_accept_exactly_what_the_case_accepts(point):
    """The array checks (field ranges, floors, the vehicle's own checks) accept a point if and
    only if the case built from it validates: no invalid point flies unchecked, no valid one
    is turned away."""
    names, row = point
    values = np.array([row])
    fields = family.family_fields(PAPER, names, values)
    ok = bool(family.accepted(fields, 1)[0])
    try:
        case_from_dict(point_dict(case_to_dict(PAPER), names, row))
        valid = True
    except InputError:
        valid = False
    assert ok == valid, (names, row)
