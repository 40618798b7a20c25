"""Events at one instant, and at an arc's end.  At one instant: a recorded event whose
function vanishes at the very time of a terminal one (two events of one function, a recorded
altitude at a terminal altitude's level).  At an arc's end: an event whose level is the
state there (the flight's burn-out, a stage's, a coast's end) is reached there, to rounding,
and recorded once -- where the arc before took a value within rounding of zero at its end as
not yet zero and the next one held it at its start, and the recording hung on the last bits.  The definition (docs/theory.md, "Events at the start"; gravturn.events): an event is
where its function changes sign or reaches zero in its direction, so the recorded one is
recorded there and the terminal one ends the flight.  The series methods keep such ties (the
step's records up to the stop, ties included); the numeric reference's DOP853 drops a root
that sorts after the terminal one among equal roots, and now takes it back
(gravturn.events.reached_at_stop).

Independent truths: the physical meaning of the records (at an apogee the vertical speed is
zero, at an altitude event the altitude is the level), and the two methods -- the series
steps and DOP853 -- agreeing on the records, their times and their derivatives.
"""

from __future__ import annotations

import numpy as np
import pytest

import gravturn as gt

ENV = dict(g=9.81, rho0=1.225, scale_height=8400.0)
VEH = dict(m0=1500.0, thrust=1.8e4, mass_flow=6.0, propellant_mass=300.0, area=0.12,
           cd=0.45, cl=0.2, alpha_deg=2.0, eps_deg=-0.7)
#: A low sounding flight that tops out before burn-out.
LOW = dict(name="low", environment=ENV, launch=dict(z0=5.0, gamma_deg=40.0, speed=20.0),
           vehicle=VEH)
#: The same from a launch rail (a path angle is not located on it).
RAIL = dict(LOW, launch=dict(z0=5.0, gamma_deg=40.0, rail_release_speed=20.0))

APOGEES = (gt.Event(kind="apogee", terminal=True), gt.Event(kind="apogee", terminal=False))


def _level() -> float:
    """The altitude the flight reaches at 1.5 s (climbing), by method III."""
    return float(gt.simulate(gt.case_from_dict(LOW))(1.5).z)


def _altitudes() -> tuple:
    z = _level()
    return (gt.Event(kind="altitude", value=z, terminal=True),
            gt.Event(kind="altitude", value=z, direction="rising"))


@pytest.mark.parametrize("d", [LOW, RAIL], ids=["regular", "rail"])
@pytest.mark.parametrize("make", [lambda: APOGEES, lambda: APOGEES[::-1], _altitudes],
                         ids=["apogees", "apogees-reversed", "altitudes"])
def test_a_recorded_event_at_a_terminal_ones_instant_is_recorded_by_both_methods(d, make):
    events = make()
    case = gt.case_from_dict(d)
    flights = {m: gt.simulate(case, m, events=events) for m in ("III", "numeric")}
    for m, traj in flights.items():
        assert traj.status is gt.Status.EVENT, m
        user = [r for r in traj.events if r.name == events[0].name]
        assert [r.terminal for r in user] == [False, True], (m, traj.events)
        assert user[0].t == user[1].t
        if events[0].kind == "apogee":
            assert abs(user[1].state.w) < 1e-9 * abs(user[1].state.u), m
        else:
            assert user[1].state.z == pytest.approx(events[0].value, rel=1e-12, abs=1e-9), m
    iii, num = flights["III"], flights["numeric"]
    assert [(r.name, r.terminal) for r in iii.events] == \
        [(r.name, r.terminal) for r in num.events]
    assert np.allclose([r.t for r in iii.events], [r.t for r in num.events], rtol=1e-9)


@pytest.mark.parametrize("order", [1, 2])
def test_the_sensitivities_keep_the_tie_too(order):
    """Both methods' sensitivities record the tie where the plain flight does (they refused
    the flight before, the numeric one locating other events than its plain flight), and its
    derivatives are the terminal event's: one function, one point."""
    case = gt.case_from_dict(LOW)
    keys = ["vehicle.cd", "launch.gamma_deg"]
    res = {m: gt.sensitivity(case, keys, events=APOGEES, order=order, method=m)
           for m in ("III", "numeric")}
    for m, r in res.items():
        assert [e[0] for e in r.events] == ["apogee", "apogee"], m
        np.testing.assert_array_equal(r.event_jacobians[0], r.event_jacobians[1])
    a, b = res["III"].event_jacobians[0], res["numeric"].event_jacobians[0]
    # (each quantity's largest entry; the vertical speed and the path angle at an apogee are
    # zero to rounding, 1e-12 the floor)
    assert np.all(np.abs(a - b) <= 1e-7 * np.abs(a).max(axis=1, keepdims=True) + 1e-12)


@pytest.mark.parametrize("launch", [dict(z0=5.0, kick_speed=20.0, kick_deg=6.0),
                                    dict(z0=5.0, gamma_deg=90.0, rail_release_speed=20.0)],
                         ids=["kick", "release"])
@pytest.mark.parametrize("method", ["III", "numeric"])
def test_an_event_at_the_instant_of_a_kick_or_a_release_has_no_derivatives(launch, method):
    """A recorded vertical speed at the kick's (or the release's) speed is reached at the very
    end of the rise (or the rail): the plain flight records it there; its derivatives are
    one-sided (the kick turns the velocity, the release frees the motion), and the
    sensitivities say so in one line naming the two, rather than pairing the value after the
    kick with derivatives from before it."""
    case = gt.case_from_dict(dict(LOW, launch=launch))
    event = gt.Event(kind="vertical_speed", value=20.0)
    traj = gt.simulate(case, method, events=[event])
    at = [r for r in traj.events if r.name == event.name]
    assert at and at[0].t == traj.events[0].t  # (the lift-off's own record, at one time)
    with pytest.raises(gt.IntegrationError) as e:
        gt.sensitivity(case, ["vehicle.thrust"], events=[event], method=method)
    text = str(e.value)
    assert "one instant" in text and event.name in text and "one-sided" in text
    assert "\n" not in text


def test_a_terminal_level_at_the_top_of_a_rail_ends_both_flights_alike_or_says_so():
    """A terminal altitude within a few units of rounding of the rail's top (the release
    point): the numeric flight with its sensitivities ends where the plain one does, or, where
    the rail's release and the level's root sort the other way by their last bits, refuses in
    one line naming both ends and the time (it said "an end within rounding of burn-out")."""
    case = gt.load_case("examples/sounding_rocket.toml")
    top = gt.simulate(case, "numeric").phases[0].end.z
    for k in range(-4, 5):
        level = top + k * np.spacing(top)
        events = [gt.Event(kind="altitude", value=level, terminal=True)]
        plain = gt.simulate(case, "numeric", events=events)
        try:
            res = gt.sensitivity(case, "vehicle.thrust", method="numeric", events=events)
        except gt.IntegrationError as e:
            text = str(e)
            assert "\n" not in text and f"the plain flight at {events[0].name}" in text, text
            assert f"t = {plain.t_end:.9g} s" in text and "move the event's level" in text
        else:
            assert res.status is plain.status and res.value("t") == plain.t_end


def _phase_end(traj: gt.Trajectory, name: str) -> gt.State:
    return next(p.end for p in traj.phases if p.name == name)


@pytest.mark.parametrize("where", ["burn-out", "stage 1 burn", "coast 1"])
@pytest.mark.parametrize("kind", ["altitude", "vertical_speed"])
@pytest.mark.parametrize("method", ["III", "numeric"])
def test_an_event_at_an_arcs_end_state_is_recorded_there_once(method, kind, where):
    """examples/two_stage.toml (a rise and kick, two stages, a coast between): the level of an
    event the state at the end of an arc, by the method's own flight; recorded once at that
    time (the same level crossed earlier is recorded there too), and the terminal event ends
    the flight at the first of those times."""
    case = gt.load_case("examples/two_stage.toml")
    plain = gt.simulate(case, method)
    end = plain.end if where == "burn-out" else _phase_end(plain, where)
    level = float(end.z if kind == "altitude" else end.w)
    e = gt.Event(kind=kind, value=level)
    traj = gt.simulate(case, method, events=[e])
    mine = [r for r in traj.events if r.name == e.name]
    assert len([r for r in mine if abs(r.t - end.t) <= 1e-9]) == 1, traj.events
    if where == "burn-out":
        assert traj.status is gt.Status.BURNOUT
    stop = gt.simulate(case, method, events=[gt.Event(kind=kind, value=level, terminal=True)])
    assert stop.status is gt.Status.EVENT and stop.t_end == mine[0].t


def test_a_sweep_point_whose_end_is_an_events_level_ends_as_simulate_ends_it():
    """The sweep's lanes take the last step of a point whose terminal event's level is its own
    burn-out altitude to the scalar step, which stops there as gt.simulate does."""
    from gravturn.sweeps.points import point_case
    case = gt.preset("paper-regular")
    angles = np.linspace(80.0, 89.0, 37)
    k = 11
    level = gt.simulate(point_case(case, ["launch.gamma_deg"], [angles[k]])).end.z
    d = gt.case_to_dict(case)
    d["event"] = [dict(kind="altitude", value=float(level), terminal=True)]
    with_event = gt.case_from_dict(d)
    res = gt.sweep(with_event, {"launch.gamma_deg": angles}, progress=False)
    for j in range(angles.size):
        one = gt.simulate(point_case(with_event, ["launch.gamma_deg"], [angles[j]]))
        assert res.status[j] == one.status.name.lower(), j
        assert res.z[j] == pytest.approx(one.end.z, rel=1e-14), j
    assert res.status[k] == "event"


@pytest.mark.parametrize("method", ["III", "numeric"])
def test_the_sensitivities_record_an_event_at_the_burn_out_state(method):
    """A recorded altitude at the burn-out altitude: recorded at burn-out in the sensitivities
    too, and its altitude is the level whatever the keys (its z derivatives zero: the level is
    no key; its time moves as the crossing does, not with the fixed burn time)."""
    case = gt.preset("paper-regular")
    level = gt.simulate(case, method).end.z
    event = gt.Event(kind="altitude", value=level)
    keys = ["vehicle.thrust", "vehicle.cd"]
    res = gt.sensitivity(case, keys, events=[event], method=method)
    assert res.status is gt.Status.BURNOUT and [n for n, _ in res.events] == [event.name]
    assert res.events[0][1] == res.value("t")
    for k in keys:
        assert res.event_d(event.name, "z", k) == pytest.approx(
            0.0, abs=1e-9 * abs(res.d("z", k)))
        # (the crossing moves by -dz/dk / w: the altitude at the fixed end time over its rate)
        assert res.event_d(event.name, "t", k) == pytest.approx(
            -res.d("z", k) / res.value("w"), rel=1e-9)


@pytest.mark.parametrize("above", [0.0, 1e-12], ids=["at", "1e-12-above"])
def test_an_event_at_the_end_of_the_start_from_rest_is_recorded_by_every_method(above):
    """The start from rest is one series step (its budget's last): its end is an arc's end for
    the rule too; the arc after it (in methods I and II the mass variables, whose zero window
    is wider) records a level just above, as before the rule (found by the cold review)."""
    case = gt.preset("paper")
    z = gt.simulate(case).phases[0].end.z * (1.0 + above)
    times = {}
    for m in ("III", "I", "II", "numeric"):
        e = gt.Event(kind="altitude", value=z)
        traj = gt.simulate(case, m, events=[e])
        times[m] = [r.t for r in traj.events if r.name == e.name]
        assert len(times[m]) == 1, (m, traj.events)
        stop = gt.simulate(case, m, events=[gt.Event(kind="altitude", value=z, terminal=True)])
        assert stop.status is gt.Status.EVENT and stop.t_end == times[m][0], m
    assert max(t[0] for t in times.values()) - min(t[0] for t in times.values()) < 1e-9


@pytest.mark.parametrize("method", ["III", "I", "II", "numeric"])
def test_a_level_the_flight_never_reaches_is_not_reached_at_its_end(method):
    """The end's zero window is the size of the function's terms at the end, not at the last
    step's start: a vertical speed falling from 56 m/s to 0.01 m/s over the last step never
    reaches a level 6e-13 m/s below its end (found by the cold review: methods III and II
    stopped there, the window taken from 56 m/s)."""
    d = gt.case_to_dict(gt.load_case("examples/upper_stage.toml"))
    d["launch"]["gamma_deg"] = 34.93656166615897
    case = gt.case_from_dict(d)
    w_end = gt.simulate(case, method).end.w
    assert 0.0 < w_end < 0.02
    e = gt.Event(kind="vertical_speed", value=w_end - 6e-13, terminal=True)
    assert gt.simulate(case, method, events=[e]).status is gt.Status.BURNOUT


def test_the_sensitivities_do_not_drop_the_plain_flights_events():
    """A plain flight with events and an augmented one that located none: refused, not a
    result without the events (found by the cold review: an event at a rounding distance of
    burn-out, numeric)."""
    from gravturn import sensitivities as sens
    from gravturn.sensitivities.endpoint import QUANTITIES
    case = gt.preset("paper-regular")
    level = gt.simulate(case).end.z * 0.5
    traj = gt.simulate(case, events=[gt.Event(kind="altitude", value=level)])
    assert traj.events
    with pytest.raises(gt.IntegrationError):
        sens._result(traj, ("numeric", 1e-12), (("vehicle.cd",), ("1",)),
                     (np.zeros((len(QUANTITIES), 1)), [], None), ())


def _round_two_stage() -> gt.Case:
    d = gt.case_to_dict(gt.load_case("examples/two_stage.toml"))
    d["environment"] = dict(earth="round", rho0=1.225, scale_height=8400.0)
    return gt.case_from_dict(d)


@pytest.mark.parametrize("make", [lambda: gt.load_case("examples/two_stage.toml"),
                                  _round_two_stage,
                                  lambda: gt.load_case("examples/circular_orbit.toml")],
                         ids=["two-stage", "two-stage-round", "circular-orbit"])
@pytest.mark.parametrize("method", ["III", "numeric"])
def test_a_terminal_event_at_the_kicks_altitude_ends_the_flight_at_the_kick(make, method):
    """The rise's own stop (the kick speed) and an altitude event at the kick's altitude tie:
    the recorded one is recorded at the kick, and the terminal one ends the flight there,
    before the kick, whichever root sorts first (it flew on to burn-out where the stop won the
    tie by an ulp: found by the cold review)."""
    case = make()
    z_kick = gt.simulate(case, method).phases[0].end.z
    rec = gt.simulate(case, method, events=[gt.Event(kind="altitude", value=z_kick)])
    kick = next(r.t for r in rec.events if r.name == "pitch-over kick")
    assert [r.t for r in rec.events if r.name.startswith("altitude")][0] == kick
    stop = gt.simulate(case, method, events=[gt.Event(kind="altitude", value=z_kick,
                                                      terminal=True)])
    assert stop.status is gt.Status.EVENT and stop.t_end == kick
    assert [r.name for r in stop.events] == [f"altitude={z_kick:g}"]  # (no kick: before it)
