"""gt.sensitivity of flights that lift off from a launch rail or rise vertically to a pitch-over
kick (method III), against truth that shares none of its derivation: Richardson-extrapolated
central differences of a flight integrated here by scipy's DOP853 at rtol 1e-13 from the
physics itself --

- on the rail (and in the vertical rise, a rail at 90 deg) the motion is along the rail's
  direction e: the distance s along it and the speed v obey ds/dt = v, m dv/dt = F . e, F the
  thrust (at alpha + eps from e), the air force of the body (its axial coefficient cd along
  the body axis at alpha from e, its normal one cl across it: lift included) and gravity; the
  rail takes every force normal to it; on a round, rotating earth the rail is fixed in the
  local frame, where gravity and the centrifugal force act along it too (the Coriolis force is
  normal to it) and the ground track moves as R/r of the motion along the horizontal;
- the rail is left where s reaches its length or v its release speed; the rise ends at the
  kick time or speed, where the velocity is turned to 90 deg - kick_deg at its speed;
- then free flight: thrust, the same air force about the velocity, gravity (flat: uniform; round:
  the inertial Cartesian motion about the centre, the air turning with the earth), each stage
  burning its propellant, its coast, the next --

none of the package's formulations, kernels, variational equations or event formulas; and the
refusals of what this slice does not cover.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import gravturn as gt
from gravturn.errors import InputError
from gravturn.sweeps.points import point_case
from refusals import assert_refused

QUANTITIES = ("t", "x", "z", "u", "w", "speed", "gamma_deg", "mass")
OMEGA = 7.2921159e-5
_RTOL, _ATOL = 1e-13, 1e-14

#: A small sounding rocket off a 12 m rail at 84 deg, a 15 s burn; lift and an attack angle
#: (which the rail takes), launched from a hill at t0 = 3 s.
ROCKET = dict(name="rail rocket", environment=dict(g=9.81, rho0=1.225, scale_height=8400.0),
              launch=dict(t0=3.0, x0=50.0, z0=120.0, speed=0.0, gamma_deg=84.0,
                          rail_length=12.0),
              vehicle=dict(m0=1000.0, thrust=40.0e3, mass_flow=16.0, propellant_mass=240.0,
                           area=0.1, cd=0.4, cl=0.3, alpha_deg=-1.5, eps_deg=0.5))
#: A small launcher rising vertically to a 3 deg kick at 30 m/s, a 20 s burn.
RISER = dict(name="riser", environment=dict(g=9.81, rho0=1.225, scale_height=8400.0),
             launch=dict(z0=15.0, kick_speed=30.0, kick_deg=3.0),
             vehicle=dict(m0=20000.0, thrust=4.0e5, mass_flow=120.0, propellant_mass=2400.0,
                          area=2.0, cd=0.35, cl=0.1, alpha_deg=1.0, eps_deg=0.3))


def _case(d: dict, section: str = "launch", **kw) -> gt.Case:
    d = json.loads(json.dumps(d))
    for k, v in kw.items():
        if v is None:
            d[section].pop(k, None)
        else:
            d[section][k] = v
    return gt.case_from_dict(d)


def _round(case: gt.Case, om: float = OMEGA) -> gt.Case:
    env = case.environment
    return gt.case_from_dict(dict(gt.case_to_dict(case), environment=dict(
        earth="round", rotation_rate=om, rho0=env.rho0, scale_height=env.scale_height)))


# ---- the independent truth --------------------------------------------------------------------

def _turn(vh, angle: float) -> np.ndarray:
    """The unit vector ``vh`` turned by ``angle`` (rad, counter-clockwise)."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([c * vh[0] - s * vh[1], s * vh[0] + c * vh[1]])


def _force(T: float, body: tuple, rho: float, v: float, vh) -> np.ndarray:
    """Thrust and air force (N) on a body flying at the speed ``v`` along the unit vector
    ``vh``: the body axis at ``alpha`` above it, the thrust at ``alpha + eps``, the axial force
    ``q S cd`` back along the body axis, the normal force ``q S cl`` across it."""
    area, cd, cl, alpha, eps = body
    q = 0.5 * rho * v * v * area
    axis, normal = _turn(vh, alpha), _turn(vh, alpha + math.pi / 2)
    return T * _turn(vh, alpha + eps) + q * (-cd * axis + cl * normal)


def _arcs(case: gt.Case) -> list[tuple]:
    """``(T, c, m at the start, t start, t end, body)`` of each burn and coast, in order: stage
    K's burn of ``propellant_mass / mass_flow``, its jettison and coast, the next stage's
    ignition at the coast's end with the mass left."""
    t, m, out = case.launch.t0, case.stages[0].vehicle.m0, []
    for st in case.stages:
        v = st.vehicle
        body = (v.area, v.cd, v.cl, math.radians(v.alpha_deg), math.radians(v.eps_deg))
        tb = v.propellant_mass / v.mass_flow
        out.append((v.thrust, v.mass_flow, m, t, t + tb, body))
        t, m = t + tb, m - v.propellant_mass - st.jettison_mass
        if st.coast_time > 0.0:
            coast = tuple(b if c is None else c for b, c in zip(body, (
                st.coast_area, st.coast_cd, st.coast_cl,
                None if st.coast_alpha_deg is None else math.radians(st.coast_alpha_deg))))
            out.append((0.0, 0.0, m, t, t + st.coast_time, coast + body[4:]))
            t += st.coast_time
    return out


def _row(t: float, x: float, z: float, u: float, w: float, m: float) -> np.ndarray:
    return np.array([t, x, z, u, w, math.hypot(u, w), math.degrees(math.atan2(w, u)), m])


class _Earth:
    """The earth of the truth: ``along(z, e)`` the acceleration of gravity (and the
    centrifugal one) along the rail direction ``e`` at the altitude ``z``, ``track(z)`` the
    ground track's rate per unit horizontal speed, and the free flight after the lift-off
    (``fly``)."""

    def __init__(self, case: gt.Case):
        self.env, self.la = case.environment, case.launch

    def rho(self, z: float) -> float:
        return self.env.rho0 * math.exp(-(z - self.la.z0) / self.env.scale_height)


class _Flat(_Earth):
    def along(self, z: float, e) -> float:
        return -self.env.g * e[1]

    def track(self, z: float) -> float:
        return 1.0

    def fly(self, arcs, t, y, levels):
        """Free flight from ``(t, y = x, z, u, w)`` over ``arcs`` (the first from ``t``):
        ``(end row, {altitude level: row})``, the end at the last arc's end or the ground."""
        g, found = self.env.g, {}
        for T, c, m_a, t_a, t_b, body in arcs:
            def f(s, Y):
                v = math.hypot(Y[2], Y[3])
                F = _force(T, body, self.rho(Y[1]), v, Y[2:] / v) / (m_a - c * (s - t_a))
                return [Y[2], Y[3], F[0], F[1] - g]
            ground = _crossing(lambda s, Y: Y[1], -1.0, True)
            evs = [ground] + [_crossing(lambda s, Y, lv=lv: Y[1] - lv, 0.0) for lv in levels]
            sol = solve_ivp(f, (t, t_b), y, method="DOP853", rtol=_RTOL, atol=_ATOL,
                            events=evs)
            for lv, ts, ys in zip(levels, sol.t_events[1:], sol.y_events[1:]):
                if ts.size and lv not in found:
                    found[lv] = _row(ts[0], *ys[0], m_a - c * (ts[0] - t_a))
            if sol.t_events[0].size:
                te, ye = sol.t_events[0][0], sol.y_events[0][0]
                return _row(te, *ye, m_a - c * (te - t_a)), found
            t, y = t_b, sol.y[:, -1]
        return _row(t, *y, m_a - c * (t - t_a)), found


class _Round(_Earth):
    """The round, rotating earth: the rail fixed in the local frame; the free flight in
    inertial polar coordinates about the centre, ``r = R + z`` and the angle ``th`` from the
    launch site's meridian at t0 (``r'' - r th'^2 = a_r - mu/r^2``, ``r th'' + 2 r' th' =
    a_th``), integrated as the angle from the site's meridian now, ``th - Om (t - t0)``, the
    air turning with the earth (``u = r (th' - Om)`` across, ``w = r'`` up)."""

    def r(self, z: float) -> float:
        return self.env.radius + z

    def along(self, z: float, e) -> float:
        r = self.r(z)
        return e[1] * (self.env.rotation_rate ** 2 * r - self.env.mu / (r * r))

    def track(self, z: float) -> float:
        return self.env.radius / self.r(z)

    def fly(self, arcs, t, y, levels):
        env, om, R = self.env, self.env.rotation_rate, self.env.radius
        # (z, th - Om (t - t0), r', th'): z and the angle small, their rounding small
        Y = np.array([y[1], y[0] / R, y[3], y[2] / (R + y[1]) + om])
        for T, c, m_a, t_a, t_b, body in arcs:
            def f(s, Y):
                r = R + Y[0]
                u, w = r * (Y[3] - om), Y[2]
                v = math.hypot(u, w)
                F = _force(T, body, self.rho(Y[0]), v, np.array([u, w]) / v) \
                    / (m_a - c * (s - t_a))
                return [Y[2], Y[3] - om, r * Y[3] ** 2 - env.mu / r ** 2 + F[1],
                        (F[0] - 2.0 * Y[2] * Y[3]) / r]
            sol = solve_ivp(f, (t, t_b), Y, method="DOP853", rtol=_RTOL,
                            atol=_ATOL * np.array([1.0, 1.0 / R, 1.0, 1.0 / R]))  # (per m)
            t, Y = t_b, sol.y[:, -1]
        r = R + Y[0]
        return _row(t, R * Y[1], Y[0], r * (Y[3] - om), Y[2],
                    m_a - c * (t - t_a)), {}


def _crossing(g, direction: float, terminal: bool = False):
    g.direction, g.terminal = direction, terminal
    return g


def _truth(case: gt.Case, levels: tuple = ()) -> dict:
    """The flight of ``case`` by the physics of the module docstring: ``{"end": row, the
    lift-off's record ("rail release" or "pitch-over kick", the state after the kick): row,
    altitude level: row}`` (rows: t, x, z, u, w, speed, gamma_deg, mass), ``levels`` the
    altitudes whose first crossing is wanted."""
    la = case.launch
    earth = (_Round if case.environment.round else _Flat)(case)
    arcs = _arcs(case)
    T, c, m_a, t_a, t_b, body = arcs[0]
    gamma = 90.0 if la.mode == "kick" else la.gamma_deg
    e = np.array([math.cos(math.radians(gamma)), math.sin(math.radians(gamma))])
    if gamma == 90.0:
        e = np.array([0.0, 1.0])

    def rail(tau, Y):  # (x - x0, z - z0, v) in the time since launch: the motion along e
        z = la.z0 + Y[1]
        F = _force(T, body, earth.rho(z), Y[2], e)
        a = F @ e / (m_a - c * tau) + earth.along(z, e)
        return [Y[2] * e[0] * earth.track(z), Y[2] * e[1], a]
    t_end, ends = t_b, []
    if la.rail_length is not None:  # (its length as the case-file reference defines it)
        ends.append(_crossing(lambda t, Y: Y[0] * e[0] + Y[1] * e[1] - la.rail_length, 1.0,
                              True))
    elif la.rail_release_speed is not None or la.kick_speed is not None:
        level = la.kick_speed if la.mode == "kick" else la.rail_release_speed
        ends.append(_crossing(lambda t, Y: Y[2] - level, 1.0, True))
    else:
        t_end = min(t_b, la.t0 + la.kick_time)
    evs = ends + [_crossing(lambda t, Y, lv=lv: Y[1] - (lv - la.z0), 0.0) for lv in levels]
    sol = solve_ivp(rail, (0.0, t_end - la.t0), [0.0, 0.0, la.speed], method="DOP853",
                    rtol=_RTOL, atol=_ATOL, events=evs)
    out = {}

    def on_rail(tau, Y):
        return _row(la.t0 + tau, la.x0 + Y[0], la.z0 + Y[1], Y[2] * e[0], Y[2] * e[1],
                    m_a - c * tau)
    for lv, ts, ys in zip(levels, sol.t_events[len(ends):], sol.y_events[len(ends):]):
        if ts.size:
            out[lv] = on_rail(ts[0], ys[0])
    left = (ends and sol.t_events[0].size) or (not ends and t_end < t_b)
    tau, Y = sol.t[-1], sol.y[:, -1]
    if ends and left:  # the release found by DOP853, polished by Newton steps on the
        tau = float(sol.t_events[0][0])  # integration's end (not its dense output)
        for _ in range(2):
            Y = solve_ivp(rail, (0.0, tau), [0.0, 0.0, la.speed], method="DOP853",
                          rtol=_RTOL, atol=_ATOL).y[:, -1]
            dg = np.array(rail(tau, Y))
            grad = np.array([e[0], e[1], 0.0]) if la.rail_length is not None else \
                np.array([0.0, 0.0, 1.0])
            tau -= ends[0](tau, Y) / float(grad @ dg)
        Y = solve_ivp(rail, (0.0, tau), [0.0, 0.0, la.speed], method="DOP853", rtol=_RTOL,
                      atol=_ATOL).y[:, -1]
        if la.rail_length is not None and not case.environment.round:
            Y[:2] = la.rail_length * e  # (on the flat earth: at the rail's end, exactly)
    if not left:  # (the rail never left: the end on it)
        out["end"] = on_rail(tau, Y)
        return out
    t, x, z, v = la.t0 + tau, la.x0 + Y[0], la.z0 + Y[1], Y[2]
    d = e if la.mode == "rail" else \
        np.array([math.cos(math.radians(90.0 - la.kick_deg)),
                  math.sin(math.radians(90.0 - la.kick_deg))])
    y = np.array([x, z, v * d[0], v * d[1]])
    name = "rail release" if la.mode == "rail" else "pitch-over kick"
    out[name] = _row(t, *y, m_a - c * (t - t_a))
    end, found = earth.fly([(T, c, m_a, t_a, t_b, body)] + arcs[1:], t, y,
                           tuple(lv for lv in levels if lv not in out))
    out.update(found, end=end)
    return out


#: The keys that only translate the flight, in x, in time, in z with the air's reference
#: (not so the altitude events'): differences of any step are exact for them, so a large one
#: holds the truth's rounding under the derivative's floor.
_TRANSLATIONS = {"launch.x0": True, "launch.t0": True, "launch.z0": False}


def _truth_jacobians(case: gt.Case, keys, values, levels=(), rel: dict | None = None) -> dict:
    """``{name: (8, len(keys))}``: the Richardson-extrapolated central differences of
    :func:`_truth` along each key, of the step ``rel[key]`` (1e-3 unless given) of its value
    (``rel`` itself where it is 0), and of 1 for a translation (:data:`_TRANSLATIONS`) where
    it translates."""
    out: dict = {}
    for j, (k, v) in enumerate(zip(keys, values)):
        r = (rel or {}).get(k, 1e-3)
        def D(step):
            up = _truth(point_case(case, [k], [v + step]), levels)
            dn = _truth(point_case(case, [k], [v - step]), levels)
            return {n: (up[n] - dn[n]) / (2.0 * step) for n in up}
        steps = [(r * abs(v) if v else r, False)] + \
            ([(1.0, True)] if k in _TRANSLATIONS else [])
        for h, big in steps:
            d1, d2 = D(h), D(0.5 * h)
            for n in d1:
                if big and not _TRANSLATIONS[k] and n in levels:
                    continue
                out.setdefault(n, np.zeros((len(QUANTITIES), len(keys))))[:, j] = \
                    (4.0 * d2[n] - d1[n]) / 3.0
    return out


def _assert_close(got: np.ndarray, want: np.ndarray, what: str) -> float:
    """``got`` within 1e-7 relative of ``want``, or 1e-9 of the derivative's scale for each
    key (its largest over the quantities); the worst error in units of that allowance."""
    scale = np.abs(want).max(axis=0, keepdims=True)
    units = np.abs(got - want) / (1e-7 * np.abs(want) + 1e-9 * scale + 1e-300)
    assert np.all(units <= 1.0), (what, np.argwhere(units > 1.0), units)
    return float(units.max())


def _check(case: gt.Case, keys, values, levels=(), rel: dict | None = None):
    """gt.sensitivity of ``case`` along ``keys`` (at ``values``) against the truth, at the end,
    at the lift-off's record and at every altitude level's first crossing (``rel``: the
    relative steps of the differences where not 1e-3); the worst error in units of the
    allowance."""
    events = [gt.Event(kind="altitude", value=lv) for lv in levels]
    res = gt.sensitivity(case, list(keys), tol=1e-12, events=events)
    want = _truth_jacobians(case, keys, values, levels, rel)
    rows = [res.quantities.index(q) for q in QUANTITIES]
    worst = _assert_close(res.jacobian[rows], want["end"], "end")
    names = {lv: f"altitude={lv:g}" for lv in levels}
    for n, J in want.items():
        if n == "end":
            continue
        got = np.array([[res.event_d(names.get(n, n), q, k) for k in keys] for q in QUANTITIES])
        worst = max(worst, _assert_close(got, J, str(n)))
    return res, worst


# ---- the flat earth ---------------------------------------------------------------------------

ROCKET_KEYS = {"launch.rail_length": 12.0, "launch.gamma_deg": 84.0, "launch.x0": 50.0,
               "launch.z0": 120.0, "launch.t0": 3.0, "vehicle.thrust": 40.0e3,
               "vehicle.m0": 1000.0}
#: The air's keys, on a 300 m rail at 80 deg (a tower) where the air force on the rail is
#: large enough for the differences of the truth to resolve its derivatives at the release
#: (on the 12 m rail the air moves the release by 1e-7 of the state: the differences' rounding
#: is most of that).
TOWER = dict(ROCKET, launch=dict(ROCKET["launch"], gamma_deg=80.0, rail_length=300.0),
             vehicle=dict(ROCKET["vehicle"], alpha_deg=-10.0, eps_deg=1.0))
TOWER_KEYS = {"vehicle.cd": 0.4, "vehicle.cl": 0.3, "vehicle.alpha_deg": -10.0,
              "vehicle.eps_deg": 1.0, "vehicle.area": 0.1, "environment.rho0": 1.225,
              "environment.scale_height": 8400.0, "environment.g": 9.81,
              "vehicle.mass_flow": 16.0, "vehicle.propellant_mass": 240.0}


def test_a_rail_from_rest_at_burnout_at_the_release_and_at_events_on_and_off_the_rail():
    case = gt.case_from_dict(ROCKET)
    res, _ = _check(case, tuple(ROCKET_KEYS), tuple(ROCKET_KEYS.values()), levels=(125.0, 2000.0))
    assert [n for n, _ in res.events] == ["altitude=125", "rail release", "altitude=2000"]
    # the release moves with the rail's length as the rail's speed there says: dt/dL = 1/v
    assert res.event_d("rail release", "t", "launch.rail_length") == pytest.approx(
        1.0 / res.event_value("rail release", "speed"), rel=1e-10)


def test_the_air_keys_on_a_long_rail():
    _check(gt.case_from_dict(TOWER), tuple(TOWER_KEYS), tuple(TOWER_KEYS.values()),
           levels=(2000.0,), rel={k: 1e-2 for k in TOWER_KEYS})


def test_a_rail_left_at_a_release_speed_from_a_start_speed():
    case = _case(ROCKET, rail_length=None, rail_release_speed=35.0, speed=4.0)
    keys = {"launch.rail_release_speed": 35.0, "launch.speed": 4.0, "launch.gamma_deg": 84.0,
            "vehicle.thrust": 40.0e3}
    _check(case, tuple(keys), tuple(keys.values()))


def test_a_vertical_rise_to_a_kick_at_a_speed():
    case = gt.case_from_dict(RISER)
    keys = {"launch.kick_speed": 30.0, "launch.kick_deg": 3.0, "vehicle.thrust": 4.0e5,
            "launch.z0": 15.0, "vehicle.cd": 0.35}
    # (the air barely moves the kick at 30 m/s: a larger step resolves its derivatives there)
    _check(case, tuple(keys), tuple(keys.values()), rel={"vehicle.cd": 1e-2})


def test_a_kick_at_a_time_and_an_event_its_turn_crosses():
    """An event the kick's instantaneous turn crosses is located at the kick: its
    derivatives are the kick's (the state after it); a terminal one ends the flight there."""
    case = _case(RISER, kick_speed=None, kick_time=4.0)
    keys = {"launch.kick_time": 4.0, "launch.kick_deg": 3.0, "launch.t0": 0.0,
            "vehicle.mass_flow": 120.0}
    res, _ = _check(case, tuple(keys), tuple(keys.values()))
    crossed = gt.Event(kind="path_angle", value=88.0)
    both = gt.sensitivity(case, list(keys), events=[crossed])
    assert [n for n, _ in both.events] == ["path_angle=88", "pitch-over kick"]
    for k in keys:
        for q in QUANTITIES:
            assert both.event_d("path_angle=88", q, k) == both.event_d("pitch-over kick", q, k)
            assert both.d(q, k) == res.d(q, k)
    stop = gt.sensitivity(case, list(keys), events=[gt.Event(kind="path_angle", value=88.0,
                                                             terminal=True)])
    assert stop.trajectory.status is gt.Status.EVENT
    assert np.array_equal(stop.jacobian, res.event_jacobians[0])


def test_a_rail_never_left_ends_on_it_and_a_flight_that_falls_back_to_the_ground():
    never = _case(ROCKET, rail_length=1.0e4)
    res, _ = _check(never, ("vehicle.thrust", "launch.gamma_deg", "launch.rail_length"),
                    (40.0e3, 84.0, 1.0e4))
    assert res.events == () and res.d("x", "launch.rail_length") == 0.0
    low = gt.case_from_dict(dict(ROCKET, launch=dict(ROCKET["launch"], gamma_deg=25.0),
                                 vehicle=dict(ROCKET["vehicle"], thrust=13.0e3)))
    res, _ = _check(low, ("launch.rail_length", "launch.gamma_deg", "vehicle.thrust"),
                    (12.0, 25.0, 13.0e3))
    assert res.trajectory.status is gt.Status.GROUND_IMPACT


def test_two_stages_with_a_coast_after_a_kick():
    d = json.loads(json.dumps(RISER))
    v = d.pop("vehicle")
    d["stage"] = [dict(v, jettison_mass=3000.0, coast_time=4.0),
                  dict(thrust=1.0e5, mass_flow=30.0, propellant_mass=900.0, area=2.0,
                       cd=0.3, alpha_deg=0.5)]
    keys = {"launch.kick_speed": 30.0, "launch.kick_deg": 3.0, "stage.1.thrust": 4.0e5,
            "stage.1.coast_time": 4.0, "stage.2.thrust": 1.0e5}
    _check(gt.case_from_dict(d), tuple(keys), tuple(keys.values()))


# ---- the round, rotating earth ----------------------------------------------------------------

def test_a_rail_on_a_round_rotating_earth():
    case = _round(gt.case_from_dict(ROCKET))
    keys = {"launch.rail_length": 12.0, "launch.gamma_deg": 84.0,
            "environment.rotation_rate": OMEGA}
    _check(case, tuple(keys), tuple(keys.values()))


def test_a_kick_on_a_round_rotating_earth():
    case = _round(gt.case_from_dict(RISER))
    keys = {"launch.kick_speed": 30.0, "launch.kick_deg": 3.0, "environment.mu": 3.986004418e14,
            "environment.radius": 6.378137e6, "vehicle.thrust": 4.0e5}
    _check(case, tuple(keys), tuple(keys.values()))


# ---- what stays refused -----------------------------------------------------------------------

@pytest.mark.parametrize("call, field", [
    # (the numeric reference differentiates the rail and the kick since,
    # tests/test_sensitivity_numeric_liftoff.py, and refused them naming the method; to
    # second order too since, tests/test_sensitivity_second_liftoff.py)
    # (method III's second derivatives of a rail since, test_sensitivity_second_liftoff.py;
    # in the standard atmosphere too, within the launch layer: test_sensitivity_second_us76)
    # (from rest: method III differentiates it now, .rest_arcs, and the numeric reference
    # since: tests/test_sensitivity_rest.py)
    (lambda: gt.sensitivity(gt.case_from_dict(ROCKET), "launch.u0"), "wrt"),
    (lambda: gt.sensitivity(gt.case_from_dict(ROCKET), "launch.speed"), "wrt"),  # (at rest)
    (lambda: gt.sensitivity(gt.case_from_dict(ROCKET), "launch.kick_deg"), "wrt"),
    (lambda: gt.sensitivity(gt.case_from_dict(ROCKET), "launch.rail_release_speed"), "wrt"),
    (lambda: gt.sensitivity(gt.case_from_dict(RISER), "launch.gamma_deg"), "wrt"),
    (lambda: gt.sensitivity(gt.case_from_dict(RISER), "launch.speed"), "wrt"),
    (lambda: gt.sensitivity(gt.case_from_dict(RISER), "launch.kick_time"), "wrt"),
    (lambda: gt.sensitivity(gt.case_from_dict(RISER), "launch.rail_length"), "wrt"),
    # (the standard atmosphere with a rise: both methods differentiate it now -- the numeric
    # refused it naming environment.atmosphere, then the method --; to second order too,
    # tests/test_sensitivity_second_us76.py)
])
def test_what_the_liftoff_slice_does_not_cover_is_refused(call, field):
    assert_refused(call, field)


def test_a_rail_not_left_within_the_first_burn_of_several_stages_is_refused():
    d = json.loads(json.dumps(ROCKET))
    v = d.pop("vehicle")
    d["launch"]["rail_length"] = 1.0e4
    d["stage"] = [v, dict({k: x for k, x in v.items() if k != "m0"}, thrust=2.0e4,
                          mass_flow=2.0, propellant_mass=50.0)]
    with pytest.raises(InputError) as e:
        gt.sensitivity(gt.case_from_dict(d), "stage.2.thrust")
    assert e.value.field == "launch" and "\n" not in str(e.value)
