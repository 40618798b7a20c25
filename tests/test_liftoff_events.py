"""Events at lift-off, in every lift-off mode (issue 13).

The convention (docs/theory.md, "Events"; :mod:`gravturn.events`): an event is where its
function changes sign, or reaches zero from a nonzero value, in the requested direction.  A
function that is zero at the start of the flight (or of the free flight after a kick or a rail
release) holds there: no crossing, neither recorded nor terminal.  The truth is scipy's DOP853
on eq (1) written out in ``truth.py``, with its own event functions; scipy reports a function
that is zero at t0 as an event at t0, which this convention is not, so the truth's roots at the
start itself are left out explicitly here.
"""

import math

import numpy as np
import pytest

import gravturn as gt

import truth

METHODS = ["III", "I", "II", "numeric"]
T_REL = 1e-9  # event times against the truth (tol 1e-12 flights)


def _path_fn(level_deg, direction=0.0, terminal=False):
    cl, sl = math.cos(math.radians(level_deg)), math.sin(math.radians(level_deg))

    def f(t, y):
        return y[3] * cl - y[2] * sl
    f.direction = direction
    f.terminal = terminal
    return f


def _gamma_deg(y):
    return math.degrees(math.atan2(y[3], y[2]))


START_WINDOW = 1e-9  # s: a truth root this close after the start is the start itself


def _after_start(sol, k, t0):
    """The truth's roots of event k after the start itself (see the module notes): a function
    zero at the start only to rounding (6e-15 after a rail release, on one machine) may change
    sign within the truth's first step, and scipy reports that as a root a few ulps after
    ``t0``; roots within ``START_WINDOW`` of the start are the start."""
    return [t for t in sol.t_events[k] if t > t0 + START_WINDOW]


# --- regular start ----------------------------------------------------------------------------

REG = truth.case_dict(alpha_deg=2.0)  # 50 m/s at 80 deg from the origin


def _reg_truth(fns):
    t0, y0 = truth.initial_state(REG)
    return truth.solve(truth.rhs_matrix_form(REG), t0, y0, t0 + truth.burn_time(REG), events=fns)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("kind,value", [("path_angle", 80.0), ("altitude", 0.0),
                                        ("vertical_speed", 50.0 * math.sin(math.radians(80.0)))])
def test_regular_start_event_at_its_level_is_no_crossing(method, kind, value):
    """Each function is zero at t0 and moves away: the truth has no root after t0, so no event
    and the flight is not stopped (it was stopped at t = 1e-61 s or 0.172 s)."""
    t0, y0 = truth.initial_state(REG)
    if kind == "path_angle":
        fn = _path_fn(value)
    elif kind == "altitude":
        def fn(t, y):
            return y[1] - value
    else:
        def fn(t, y):
            return y[3] - value
    assert abs(fn(t0, y0)) < 1e-12
    sol = _reg_truth([fn])
    assert _after_start(sol, 0, t0) == []
    case = gt.case_from_dict(REG)
    traj = gt.simulate(case, method, tol=1e-12,
                       events=[gt.Event(kind=kind, value=value, terminal=True)])
    assert traj.status is gt.Status.BURNOUT, traj.message
    assert list(traj.events) == []


@pytest.mark.parametrize("method", METHODS)
def test_regular_start_real_crossing_still_located(method):
    t0, y0 = truth.initial_state(REG)

    def alt(t, y):
        return y[1] - 1000.0
    alt.direction = 1.0
    sol = _reg_truth([alt, _path_fn(80.0)])
    (t_alt,) = _after_start(sol, 0, t0)
    assert _after_start(sol, 1, t0) == []
    traj = gt.simulate(gt.case_from_dict(REG), method, tol=1e-12,
                       events=[gt.Event(kind="altitude", value=1000.0, direction="rising"),
                               gt.Event(kind="path_angle", value=80.0)])
    assert [e.name for e in traj.events] == ["altitude=1000"]
    assert traj.events[0].t == pytest.approx(t_alt, rel=T_REL)


@pytest.mark.parametrize("method", METHODS)
def test_start_on_the_ground_moving_down_is_an_impact_at_t0(method):
    """The one zero at the start that counts: the ground, when the flight moves below it."""
    d = truth.case_dict(alpha_deg=2.0, gamma_deg=-10.0)
    t0, y0 = truth.initial_state(d)

    def ground(t, y):
        return y[1]
    ground.terminal, ground.direction = True, -1.0
    sol = truth.solve(truth.rhs_matrix_form(d), t0, y0, 10.0, events=[ground])
    assert sol.status == 1 and sol.t_events[0][0] == t0
    traj = gt.simulate(gt.case_from_dict(d), method, tol=1e-12)
    assert traj.status is gt.Status.GROUND_IMPACT and traj.end.t == t0


# --- from rest ----------------------------------------------------------------------------------

def _rest_truth(traj, events=()):
    """DOP853 from the end of the analytic lift-off segment, forward to burn-out and backward
    to 1e-6 s (backward the solution from rest attracts its neighbours: stable)."""
    rest = traj.phases[0]
    assert rest.kind == "rest"
    d = truth.case_dict(alpha_deg=2.0)
    f = truth.rhs_matrix_form(d)
    y = [rest.end.x, rest.end.z, rest.end.u, rest.end.w]
    fwd = truth.solve(f, rest.end.t, y, truth.burn_time(d), events=list(events) or None)
    back = truth.solve(f, rest.end.t, y, 1e-6)
    return fwd, back


def test_from_rest_path_angle_80_is_never_crossed():
    """gamma starts at gamma* = 85.917 deg and rises (past 90 deg): it never comes to 80 deg,
    so no method may report it (all did, at t = 1.0873 s where gamma = 86.18 deg)."""
    case = gt.preset("paper")
    ref = gt.simulate(case, "numeric", tol=1e-12)
    fwd, back = _rest_truth(ref)
    gam = [_gamma_deg(fwd.sol(t)) for t in np.linspace(fwd.t[0], fwd.t[-1], 400)]
    gam += [_gamma_deg(back.sol(t)) for t in np.geomspace(1e-6, back.t[0], 200)]
    assert min(gam) > 85.9
    for method in METHODS:
        traj = gt.simulate(case, method, tol=1e-12,
                           events=[gt.Event(kind="path_angle", value=80.0)])
        assert traj.status is gt.Status.BURNOUT
        assert list(traj.events) == [], (method, traj.events)


def test_from_rest_terminal_path_angle_90_stops_at_the_real_crossing():
    """Zero at the start (v = 0), then below zero (gamma* < 90 deg), then a real crossing of 90
    deg at ~15.7 s: the flight stops there (it stopped at t = 6.8e-61 s)."""
    case = gt.preset("paper")
    ev = [gt.Event(kind="path_angle", value=90.0, terminal=True)]
    ref = gt.simulate(case, "numeric", tol=1e-12)
    fwd, _ = _rest_truth(ref, [_path_fn(90.0, terminal=True)])
    assert fwd.status == 1
    t_true = fwd.t_events[0][0]
    assert 10.0 < t_true < 20.0
    times = {}
    for method in METHODS:
        traj = gt.simulate(case, method, tol=1e-12, events=ev)
        assert traj.status is gt.Status.EVENT, traj.message
        assert [e.name for e in traj.events] == ["path_angle=90"]
        times[method] = traj.events[0].t
        assert traj.end.t == pytest.approx(t_true, rel=T_REL), method
        assert _gamma_deg(traj.end.as_array()) == pytest.approx(90.0, abs=1e-7)
    assert max(times.values()) - min(times.values()) <= 1e-10 * t_true


# --- launch rail ----------------------------------------------------------------------------------

def _rail_case():
    d = truth.case_dict(alpha_deg=2.0, speed=0.0, gamma_deg=80.0)
    d["launch"]["rail_release_speed"] = 30.0
    return d


@pytest.mark.parametrize("method", METHODS)
def test_rail_path_angle_at_the_rail_angle_never_fires(method):
    """On the rail the path angle is the rail's (the function holds); after the release the
    truth never brings gamma back to 80 deg: no event, same flight as without it."""
    d = _rail_case()
    env, veh, la = d["environment"], d["vehicle"], d["launch"]
    e = np.array([math.cos(math.radians(80.0)), math.sin(math.radians(80.0))])
    f_rail = truth.arc_rhs(env, veh, 0.0, veh["m0"], 0.0, rail_gamma_deg=80.0)

    def rel(t, y):
        return math.hypot(y[2], y[3]) - 30.0
    rel.terminal, rel.direction = True, 1.0
    s1 = truth.solve(f_rail, 0.0, [0.0, 0.0, 0.0, 0.0], 100.0, events=[rel])
    t_rel, y_rel = s1.t_events[0][0], s1.y_events[0][0]
    assert abs(y_rel[3] * e[0] - y_rel[2] * e[1]) < 1e-9
    s2 = truth.solve(truth.arc_rhs(env, veh, 0.0, veh["m0"], 0.0), t_rel, y_rel,
                     truth.burn_time(d), events=[_path_fn(80.0)])
    assert _after_start(s2, 0, t_rel) == []
    case = gt.case_from_dict(d)
    plain = gt.simulate(case, method, tol=1e-12)
    traj = gt.simulate(case, method, tol=1e-12,
                       events=[gt.Event(kind="path_angle", value=80.0, terminal=True)])
    assert traj.status is gt.Status.BURNOUT, traj.message
    assert [e.name for e in traj.events] == ["rail release"]
    assert traj.end.as_array().tolist() == plain.end.as_array().tolist()


# --- vertical rise and pitch-over kick -----------------------------------------------------------

KICK = 4.0


def _kick_case():
    d = truth.case_dict(alpha_deg=0.0, cl=0.0, speed=0.0)
    d["launch"].pop("gamma_deg")
    d["launch"].update(kick_time=8.0, kick_deg=KICK)
    return d


def _kick_truth(d, events=()):
    env, veh = d["environment"], d["vehicle"]
    f_up = truth.arc_rhs(env, veh, 0.0, veh["m0"], 0.0, rail_gamma_deg=90.0)
    s1 = truth.solve(f_up, 0.0, [0, 0, 0, 0], 8.0)
    y_k = s1.y[:, -1]
    sp = math.hypot(y_k[2], y_k[3])
    y_k = [y_k[0], y_k[1], sp * math.sin(math.radians(KICK)), sp * math.cos(math.radians(KICK))]
    return truth.solve(truth.arc_rhs(env, veh, 0.0, veh["m0"], 0.0), 8.0, y_k,
                       truth.burn_time(d), events=list(events) or None)


@pytest.mark.parametrize("method", METHODS)
def test_vertical_rise_and_kick_events(method):
    """path_angle = 90 holds along the rise and the kick turns gamma away from it: never.
    path_angle = 90 - kick: the kick turns gamma onto it, from above: at the kick.
    path_angle = 88: crossed by the kick's instantaneous turn: at the kick (terminal: it ends
    there).  path_angle = 80: the truth's crossing after the kick."""
    d = _kick_case()
    s2 = _kick_truth(d, [_path_fn(90.0), _path_fn(90.0 - KICK), _path_fn(80.0)])
    assert _after_start(s2, 0, 8.0) == [] and _after_start(s2, 1, 8.0) == []
    (t80,) = _after_start(s2, 2, 8.0)
    case = gt.case_from_dict(d)
    evs = [gt.Event(kind="path_angle", value=90.0, terminal=True),
           gt.Event(kind="path_angle", value=90.0 - KICK),
           gt.Event(kind="path_angle", value=80.0)]
    traj = gt.simulate(case, method, tol=1e-12, events=evs)
    assert traj.status is gt.Status.BURNOUT, traj.message
    got = {e.name: e.t for e in traj.events}
    assert sorted(got) == ["path_angle=80", "path_angle=86", "pitch-over kick"], got
    assert got["path_angle=86"] == got["pitch-over kick"] == 8.0
    assert got["path_angle=80"] == pytest.approx(t80, rel=T_REL)
    stop = gt.simulate(case, method, tol=1e-12,
                       events=[gt.Event(kind="path_angle", value=88.0, terminal=True)])
    assert stop.status is gt.Status.EVENT and stop.end.t == 8.0
    assert sorted(e.name for e in stop.events) == ["path_angle=88", "pitch-over kick"]
