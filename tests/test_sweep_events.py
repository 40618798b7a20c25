"""Sweeps of cases with events of their own (``[[event]]``, ``case.events``) fly the chain of
arcs (gravturn.sweeps.chain): recorded events leave a point's end alone, a point that reaches
a terminal event in free flight ends there with simulate's status and message, one that
reaches it in the lift-off phase goes to gt.simulate (the chain hands over exactly those
points), and every point equals its own simulate to the bit -- with the
events at a release from a rail, crossed by a kick's turn, at a layer boundary of the
standard atmosphere, from rest, by methods III, I and II."""

import dataclasses
import math

import numpy as np
import pytest

import gravturn as gt
import gravturn.sweeps as sw
from gravturn.caseio import case_from_dict, case_to_dict
from gravturn.flight.launch import Rail, Rise, liftoff_of
from gravturn import layout
from sweep_truth import equals_simulate, spy_paths

E = gt.Event
TWO = gt.load_case("examples/two_stage.toml")  # a rise to 60 m/s and a 2 deg kick


def _launch(case, launch, **vehicle):
    d = case_to_dict(case)
    d["launch"] = launch
    (d["stage"][0] if "stage" in d else d["vehicle"]).update(vehicle)
    return case_from_dict(d)


def _with(case, *events):
    return dataclasses.replace(case, events=tuple(events))


def _top(case, share=0.98):
    """A terminal altitude a little below the case's own end: reached by some of the points
    of a thrust dispersion, not by others."""
    z = gt.simulate(case, "III", tol=1e-10).end.z
    return E(kind="altitude", value=float(z) * share, direction="rising", terminal=True,
             name="top")


def _climb(case, share=0.98):
    """A terminal vertical speed a little below the case's own at its end (rising)."""
    w = gt.simulate(case, "III", tol=1e-10).end.w
    return E(kind="vertical_speed", value=float(w) * share, direction="rising",
             terminal=True, name="climb")


RAIL = _launch(TWO, {"gamma_deg": 89.0, "rail_length": 200.0})
REGULAR = _launch(TWO, {"speed": 100.0, "gamma_deg": 88.0})
PAPER_KICK = _launch(gt.preset("paper"), {"kick_time": 5.0, "kick_deg": 3.0})
REST = gt.preset("paper")  # from rest along gamma*
ORBIT = gt.load_case("examples/circular_orbit.toml")  # round earth, us76, nozzles, a kick

CASES = {
    "kick, recorded and a top": _with(TWO, E(kind="altitude", value=2e4),
                                      E(kind="path_angle", value=60.0, direction="falling"),
                                      _top(TWO)),
    "regular start, vertical speed": _with(REGULAR, _climb(REGULAR)),
    # the rail's own angle never fires on the rail; an altitude at the release's height
    # (every point stops there: simulate's rule at a release)
    "rail, its height": _with(
        RAIL, E(kind="altitude", value=200.0 * math.sin(math.radians(89.0)),
                direction="rising", terminal=True, name="release height")),
    "rail, its angle and a top": _with(
        RAIL, E(kind="path_angle", value=89.0, terminal=True, name="rail angle"),
        _top(RAIL, 0.99)),
    "kick speed, crossed by the turn": _with(
        TWO, E(kind="path_angle", value=89.0, direction="falling", terminal=True)),
    "kick time, crossed by the turn or not": _with(
        PAPER_KICK,
        E(kind="path_angle", value=88.5, direction="falling", terminal=True, name="88.5 down"),
        E(kind="path_angle", value=89.5, direction="rising", name="89.5 up")),
    "from rest": _with(REST, E(kind="altitude", value=1e3), E(kind="apogee", terminal=True),
                       _top(REST)),
    "layered air, a layer boundary": _with(
        ORBIT, E(kind="altitude", value=11000.0, name="11 km"),
        E(kind="altitude", value=11000.0, direction="falling", terminal=True, name="down"),
        _top(ORBIT, 0.995)),
}


def _thrusts(case, n, seed):
    rng = np.random.default_rng(seed)
    key = "vehicle" if len(case.stages) == 1 else "stage.1"
    v = case.stages[0].vehicle
    out = {f"{key}.thrust": v.thrust * rng.uniform(0.93, 1.07, n)}
    if len(case.stages) > 1:
        out["stage.2.cd"] = rng.uniform(0.0, 1.0, n)
    return out


def _sweep(monkeypatch, case, values, method="III"):
    seen = spy_paths(monkeypatch)
    res = gt.sweep(case, values, grid=False, tol=1e-10, method=method, workers=1,
                   progress=False, invalid="mark")
    return res, seen


def _handed(case, res, method="III"):
    """The points of ``res`` whose flight ends at a terminal event of the case in its lift-off
    phase -- on the rail or in the vertical rise, or where it is left (simulate's rules
    there) --, which the chain hands to simulate; it ends the others itself."""
    form = liftoff_of(case.launch)
    n = 0
    for i in range(len(res)):
        tr = gt.simulate(sw.point_case(case, res.names, res.inputs[i]), method, tol=1e-10)
        if tr.status is not gt.Status.EVENT:
            continue
        left = [e.t for e in tr.events if isinstance(form, (Rail, Rise)) and
                e.name == form.event]
        n += isinstance(form, (Rail, Rise)) and (not left or tr.end.t <= left[0])
    return n


@pytest.mark.parametrize("name", list(CASES))
def test_a_case_with_events_flies_the_chain_and_each_point_is_its_simulate(monkeypatch, name):
    """The chain flies every point, and ends those that reach a terminal event of the case in
    free flight itself (simulate's status and words); it hands simulate exactly those that
    end at one in the lift-off phase; each point is its own simulate."""
    case = CASES[name]
    res, seen = _sweep(monkeypatch, case, _thrusts(case, 30, 3))
    assert seen["chains"] >= 1
    assert seen["general"] == _handed(case, res), seen
    equals_simulate(res, case, "III", 1e-10)


def test_the_cases_reach_their_events_as_the_tests_say():
    """The cases above do what their names say (else the test above proves less): the top
    is reached by some points of the dispersion and not by others, the kick's turn crosses
    the falling 88.5 deg (not the rising 89.5 deg, recorded later) and the 89 deg, every
    flight off the rail stops at the release's height, the rail's angle never ends a
    flight, and the layered flight records the 11 km boundary on its way up."""
    def statuses(case):
        return [str(s) for s in gt.sweep(case, _thrusts(case, 30, 3), grid=False, tol=1e-10,
                                         workers=1, progress=False).status]
    for name in ("kick, recorded and a top", "regular start, vertical speed",
                 "rail, its angle and a top", "from rest", "layered air, a layer boundary"):
        got = statuses(CASES[name])
        assert 0 < got.count("event") < len(got), (name, got)
    assert set(statuses(CASES["rail, its height"])) == {"event"}
    assert set(statuses(CASES["kick speed, crossed by the turn"])) == {"event"}
    tr = gt.simulate(CASES["kick time, crossed by the turn or not"], "III", tol=1e-10)
    names = [e.name for e in tr.events]
    assert tr.status is gt.Status.EVENT and "88.5 down" in names and "89.5 up" not in names
    tr = gt.simulate(CASES["rail, its angle and a top"], "III", tol=1e-10)
    assert "rail angle" not in [e.name for e in tr.events]
    tr = gt.simulate(CASES["layered air, a layer boundary"], "III", tol=1e-10)
    assert [e.t for e in tr.events if e.name == "11 km"]


@pytest.mark.parametrize("method", ["I", "II"])
def test_methods_i_and_ii_with_events_on_three_stages(monkeypatch, method):
    """Three stages with coasts by methods I and II (their event forms in tau and mu, the
    coasts in t): each point its own simulate, the chain flying all but the event ends."""
    d = case_to_dict(TWO)
    d["stage"][1].update(jettison_mass=2000.0, coast_time=3.0)
    d["stage"].append({"thrust": 5e4, "mass_flow": 15.0, "propellant_mass": 2000.0,
                       "area": 2.0, "cd": 0.2})
    case = case_from_dict(d)
    case = _with(case, E(kind="altitude", value=5e4), _top(case, 0.995),
                 E(kind="path_angle", value=30.0, direction="falling"))
    res, seen = _sweep(monkeypatch, case, _thrusts(case, 24, 5), method)
    assert seen["chains"] >= 1 and seen["general"] == _handed(case, res, method)
    assert "event" in {str(s) for s in res.status}
    equals_simulate(res, case, method, 1e-10)


@pytest.mark.parametrize("launch", [{"kick_speed": 60.0, "kick_deg": 0.0},
                                    {"speed": 100.0, "gamma_deg": 90.0}])
def test_a_path_angle_event_at_90_deg_in_vertical_flight_ends_where_simulate_ends(
        monkeypatch, launch):
    """A flight straight up holds a path angle of 90 deg: its event function, v sin(gamma -
    90 deg), is zero to rounding at every arc's end (cos 90 deg is 6e-17, not 0), which
    simulate takes as reached there.  The lanes (several points side by side) must hand such
    a last step to the step that decides it: every point its simulate, by the chain (two
    stages, a kick of 0 deg) and by the one-stage family (a regular start at 90 deg)."""
    d = case_to_dict(TWO)
    if "speed" in launch:  # (stage 1 alone, no coast)
        d["stage"] = [{k: v for k, v in d["stage"][0].items()
                       if k not in ("coast_time", "jettison_mass")}]
    d["launch"] = launch
    case = _with(case_from_dict(d), E(kind="path_angle", value=90.0, terminal=True))
    key = "stage.2.cd" if len(case.stages) > 1 else "vehicle.cd"
    res, seen = _sweep(monkeypatch, case, {key: np.array([0.3, 0.0, 0.5, 1.0, 0.7, 0.2])})
    assert set(str(s) for s in res.status) == {"event"}
    assert seen["general"] == 0 and seen["chains"] == (1 if len(case.stages) > 1 else 0)
    equals_simulate(res, case, "III", 1e-10)


@pytest.mark.parametrize("code", [layout.METHOD_III, layout.RAIL, layout.REST])
def test_physical_event_forms_read_only_the_levels_and_the_rails_slots(code):
    """The chain linearises one event table a distinct stop level and rail
    (gravturn.sweeps.plan_family), which holds while the forms in physical variables read no
    other parameter: random parameters with the same rail slots give the same table."""
    from gravturn.dynamics import I_RCOS, I_RSIN, I_RX, I_RZ, N_PARAMS
    from gravturn.events import build
    from gravturn.series import continuation as cont
    events = (E(kind="altitude", value=2e4), E(kind="apogee", terminal=True),
              E(kind="vertical_speed", value=-5.0, direction="falling"),
              E(kind="path_angle", value=60.0, direction="falling", terminal=True))
    table = build(events, series=True)[2]
    table = np.vstack([table, [cont.EV_SPEED, 40.0, 1.0, 1.0],
                       [cont.EV_RAIL_DISTANCE, 20.0, 1.0, 1.0]])
    rng = np.random.default_rng(4)
    rail = [I_RCOS, I_RSIN, I_RX, I_RZ]
    for _ in range(20):
        a, b = rng.uniform(-3.0, 3.0, N_PARAMS), rng.uniform(-3.0, 3.0, N_PARAMS)
        b[rail] = a[rail]
        np.testing.assert_array_equal(cont.linearize_events(table, code, a),
                                      cont.linearize_events(table, code, b))


@pytest.mark.parametrize("method", ["III", "I", "II"])
def test_a_one_stage_family_ends_at_the_cases_terminal_events_itself(monkeypatch, method):
    """One stage from a regular start (the family of gravturn.sweeps.family, in lanes): a
    point that reaches a terminal event of the case (an altitude some reach before burn-out,
    a falling path angle) ends there in the batch loop with simulate's status and message;
    none goes through simulate."""
    case = gt.preset("paper-regular")
    z1 = gt.simulate(case, "III", tol=1e-10).end.z
    case = _with(case, E(kind="altitude", value=z1, direction="rising", terminal=True,
                         name="z1"),
                 E(kind="path_angle", value=20.0, direction="falling", terminal=True),
                 E(kind="altitude", value=1e3))
    rng = np.random.default_rng(6)
    res, seen = _sweep(monkeypatch, case, {
        "vehicle.thrust": case.vehicle.thrust * rng.uniform(0.9, 1.1, 24),
        "launch.gamma_deg": rng.uniform(78.0, 88.0, 24)}, method)
    statuses = [str(s) for s in res.status]
    assert seen["general"] == 0 and 0 < statuses.count("event") < len(statuses)
    assert {m.split(" at ")[0] for m in res.messages.values()} >= {
        "terminal event z1", "terminal event path_angle=20"}
    equals_simulate(res, case, method, 1e-10)
