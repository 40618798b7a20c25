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
from sweep_truth import count_cases, same_point

PAPER = gt.preset("paper-regular")
#: The geometric altitude of the standard atmosphere's 11 km geopotential boundary,
#: z = r0 H / (r0 - H) with the standard's r0 = 6356766 m.
_ON_BOUNDARY = 11000.0 * 6356766.0 / (6356766.0 - 11000.0)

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
        same_point(res, i, gt.simulate(case, method, tol=1e-10))


def test_family_points_take_the_array_path(monkeypatch):
    """A Monte Carlo over vehicle keys builds no case per point (the base case once a chunk),
    and its
    points equal simulate's."""
    calls = count_cases(monkeypatch)
    res = gt.monte_carlo(PAPER, {"vehicle.thrust": ("normal", 1.555e7, 1.5e5),
                                 "vehicle.cd": ("uniform", 0.1, 0.2),
                                 "environment.scale_height": ("normal", 26000.0, 500.0)},
                         samples=200, seed=5, tol=1e-9, workers=1, progress=False)
    assert len(calls) <= 8  # one base case per chunk, not one per point (200)
    for i in (0, 57, 199):
        case = sw.point_case(PAPER, res.names, res.inputs[i])
        same_point(res, i, gt.simulate(case, "III", tol=1e-9))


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


def _base(environment=None, z0=0.0, **vehicle):
    d = case_to_dict(PAPER)
    if environment:
        d["environment"] = environment
    d["vehicle"].update(vehicle)
    d["launch"]["z0"] = z0
    return case_from_dict(d)


#: The families' cases: the paper's, on a round earth, in the standard atmosphere, with an
#: exit area whose acting thrust at launch is near zero (p(z0) exit_area near the thrust).
BASES = (PAPER, _base({"earth": "round"}), _base({"atmosphere": "us76"}),
         _base(exit_area=150.0), _base({"atmosphere": "us76"}, 3000.0, exit_area=220.0))


@st.composite
def _point(draw):
    """A family's case and up to four of its family fields moved to edge values or ordinary
    ones."""
    case = draw(st.sampled_from(BASES))
    chosen = draw(st.lists(st.sampled_from(_RANGES), min_size=1, max_size=4,
                           unique_by=lambda r: r[:2]))
    names, row = [], []
    for sec, name, rule in chosen:
        base = float(getattr(getattr(case, sec), name))
        floor = family.FLOORS.get((sec, name))
        v = draw(st.one_of(st.sampled_from(_edges(name, rule[0], rule[1], floor)),
                           st.floats(0.0, 3.0).map(lambda f, b=base: b * f)))
        names.append(f"{sec}.{name}")
        row.append(v)
    return case, names, row


@settings(max_examples=1500, deadline=None)  # (300 a base case, as the paper's had 600)
@given(_point())
def test_array_checks_accept_exactly_what_the_case_accepts(point):
    """The array checks (field ranges, floors, the vehicle's own checks, the acting thrust
    at launch with an exit area; a key the environment refuses whatever its value, g on a
    round earth, rho0 and scale_height in the standard atmosphere) accept a point if and
    only if the case built from it validates: no invalid point flies unchecked, no valid one
    is turned away."""
    case, names, row = point
    values = np.array([row])
    fields = family.family_fields(case, names, values)
    ok = not family.refused_keys(case, names) and bool(family.accepted(fields, 1, case)[0])
    try:
        case_from_dict(point_dict(case_to_dict(case), names, row))
        valid = True
    except InputError:
        valid = False
    assert ok == valid, (names, row)


@pytest.mark.parametrize("environment, vehicle, z0", [
    ({"earth": "round", "rotation_rate": 7.2921159e-5}, {}, 0.0),
    ({"atmosphere": "us76"}, {}, 0.0),
    ({"earth": "round", "atmosphere": "us76"}, {"exit_area": 0.9}, 0.0),
    ({"atmosphere": "us76"}, {}, _ON_BOUNDARY),  # (a launch on a layer boundary)
    (None, {"exit_area": 120.0}, 5000.0),  # (the thrust warnings at a low end)
], ids=["round", "us76", "round-us76-exit", "us76-boundary", "exit-area"])
def test_a_family_on_a_round_earth_or_in_the_layers_packs_on_arrays(monkeypatch, environment,
                                                                     vehicle, z0):
    """A Monte Carlo over vehicle and environment keys of a case the lanes do not fly (a
    round earth, the standard atmosphere, an exit area) is packed on arrays too, no case per
    point, and each point equals its own gt.simulate to the bit (status, steps, end, error
    estimate, message and warnings), launches up and down from a layer boundary too."""
    calls = count_cases(monkeypatch)
    case = _base(environment, z0, **vehicle)
    n = 24
    rng = np.random.default_rng(17)
    values = {"vehicle.thrust": rng.uniform(1.3e7, 1.7e7, n),
              "vehicle.cd": rng.uniform(0.1, 0.4, n),
              "vehicle.mass_flow": rng.uniform(1800.0, 2300.0, n),
              ("environment.g" if case.environment.us76 and not case.environment.round
               else "vehicle.area" if case.environment.us76 else
               "environment.scale_height"): rng.uniform(0.9, 1.1, n) * (
                   9.81 if case.environment.us76 and not case.environment.round else
                   37.6 if case.environment.us76 else 26000.0),
              "launch.gamma_deg": np.select([np.arange(n) % 4 == 0, np.arange(n) % 4 == 1],
                                            [-30.0, 40.0], rng.uniform(80.0, 89.5, n))}
    res = gt.sweep(case, values, grid=False, tol=1e-10, workers=1, progress=False)
    assert len(calls) <= 2  # (the base case of the one chunk)
    # (the exit area's: an acting thrust too low for any to reach burn-out; from the
    # boundary at 11 km even the launches at 40 degrees reach it)
    expected = {"burnout" if z0 != 5000.0 else "ground_impact",
                "ground_impact" if z0 < 1e4 else "burnout"}
    assert expected <= set(res.counts())
    for i in range(n):
        tr = gt.simulate(sw.point_case(case, res.names, res.inputs[i]), "III", tol=1e-10)
        same_point(res, i, tr)
    if case.environment.round:
        assert res.orbit and np.isfinite(res.orbit["energy"]).all()
    warned = sum("warning: stage 1: the thrust acting" in m for m in res.messages.values())
    assert (warned > 0) == (case.vehicle.exit_area == 120.0)


@pytest.mark.parametrize("extra", [{}, {"vehicle.cd": [0.2, 0.2]}], ids=["group", "family"])
def test_a_launch_whose_vertical_speed_is_subnormal_is_invalid_as_its_case_says(extra):
    """gamma_deg = 1e-310 at 50 m/s: w0 = 50 sin(gamma) is subnormal, which the point's own
    case refuses (Launch.from_speed); the sweep marks it invalid with that message instead of
    flying it, on the launch-key group path and on the family path (found by a review)."""
    values = {"launch.gamma_deg": [80.0, 1e-310], **extra}
    res = gt.sweep(PAPER, values, grid=False, tol=1e-10, workers=1, progress=False,
                   invalid="mark")
    assert [str(s) for s in res.status] == ["burnout", "invalid_input"]
    with pytest.raises(InputError) as err:
        sw.point_case(PAPER, res.names, res.inputs[1])
    assert str(err.value) in res.messages[1]


@pytest.mark.parametrize("z0", [_ON_BOUNDARY, 3000.0], ids=["on-boundary", "inside"])
def test_the_family_packs_each_point_as_its_own_prepared_run(z0):
    """In the standard atmosphere, launches up and down: the family's packed parameters and
    event tables of each point (its start layer and switching levels among them) are the
    very arrays gravturn.prepared.prepare makes for that point's own case."""
    from gravturn.prepared import prepare
    from gravturn.sweeps.chunk import simulate_run_path
    case = _base({"atmosphere": "us76"}, z0)
    names = ["vehicle.thrust", "launch.gamma_deg"]
    values = np.array([[1.5e7, 80.0], [1.6e7, -30.0], [1.45e7, -0.0], [1.55e7, -89.0]])
    fields = family.family_fields(case, names, values)
    rows = np.arange(len(values))
    code, _, job, _, _ = simulate_run_path().prepare(case, "III", 1e-10, 100_000)
    polar = np.column_stack([np.full(len(values), 50.0), values[:, 1]])  # (the case's speed)
    got = family.family_inputs(case, fields, rows, code, job, polar)
    for i in rows:
        run = prepare(sw.point_case(case, names, values[i]), "III", 1e-10, 100_000)
        np.testing.assert_array_equal(got.prm[i], run.prm, err_msg=str(i))
        np.testing.assert_array_equal(got.events[i], run.events, err_msg=str(i))
        np.testing.assert_array_equal(got.job[i], run.job, err_msg=str(i))


def test_pack_arc_on_arrays_is_each_scalar_packing_to_the_bit():
    """pack_arc of arrays (the family's packing) and of each point's floats (the flight plan's)
    give the same bits in every slot: 3,000 random vehicles and atmospheres.  (Squares written
    ``x ** 2`` were the C library's pow for a float and a product for an array: an ulp apart
    for about one value in a thousand, so a sweep over vehicle.m0 by method I had 4 of 3,000
    points off their own simulate.)"""
    from gravturn.dynamics import Aerodynamics, ArcEngine, pack_arc

    class Env:
        def __init__(self, g, rho0, scale_height):
            self.g, self.rho0, self.scale_height = g, rho0, scale_height

    rng = np.random.default_rng(11)
    n = 3000
    cols = {"thrust": rng.uniform(1e4, 2e7, n), "mass_flow": rng.uniform(1.0, 3e3, n),
            "m0": rng.uniform(1e2, 1e6, n), "alpha": rng.uniform(-5.0, 5.0, n),
            "cd": rng.uniform(0.0, 1.0, n), "g": rng.uniform(1.0, 20.0, n),
            "rho0": rng.uniform(0.1, 2.0, n), "ell": rng.uniform(5e3, 3e4, n)}

    def packed(i=None):
        c = cols if i is None else {k: float(v[i]) for k, v in cols.items()}
        return pack_arc(Env(c["g"], c["rho0"], c["ell"]),
                        ArcEngine(c["thrust"], c["mass_flow"], c["alpha"], 0.5),
                        Aerodynamics(3.0, c["cd"], 0.1), m_start=c["m0"], t_start=2.0,
                        x_ref=0.0, z_ref=10.0)
    P = packed()
    for i in range(n):
        np.testing.assert_array_equal(P[i], packed(i), err_msg=f"point {i}")


def test_pack_arc_of_an_array_of_exit_areas_alone_is_each_scalar_packing():
    """An array of nozzle areas as pack_arc's only array (the shape counts it): one row a
    point, each the scalar packing's bits."""
    from gravturn.dynamics import Aerodynamics, ArcEngine, pack_arc
    env = PAPER.environment
    areas = np.array([0.5, 1.0, 7.25])

    def packed(ae):
        return pack_arc(env, ArcEngine(1.555e7, 2029.0, 2.0, 0.0, exit_area=ae),
                        Aerodynamics(37.6, 0.15, 0.1), m_start=7.77e5, t_start=0.0,
                        x_ref=0.0, z_ref=0.0)
    P = packed(areas)
    assert P.shape[0] == 3
    for i, ae in enumerate(areas):
        np.testing.assert_array_equal(P[i], packed(float(ae)))
