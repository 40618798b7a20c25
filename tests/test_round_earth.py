"""The round and rotating earth (issue 17): its case keys, its equations written once (the
engine formulation against the reference's right-hand side), and method III and the numeric
reference against an independent integration in Cartesian inertial coordinates."""

from __future__ import annotations

import dataclasses
import math
import tomllib

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import gravturn as gt
from gravturn.caseio import case_from_dict, case_to_dict, dumps_toml
from gravturn.dynamics import Aerodynamics, ArcEngine, pack_arc
from eq1_truth import rhs
from gravturn.engine.expr import evaluate
from gravturn.errors import InputError
from eq1_truth import make_rail_rhs
from gravturn.flight.launch import rail_prm
from gravturn.series.formulations import FORMULATIONS, ROUND, ROUND_RAIL, ROUND_VARYING
from gravturn.sweeps.points import point_case

OMEGA = 7.2921159e-5
STILL = dict(earth="round")
ROTATING = dict(earth="round", rotation_rate=OMEGA)


def _on(case: gt.Case, **env) -> gt.Case:
    e = case.environment
    return dataclasses.replace(case, environment=gt.Environment(
        rho0=e.rho0, scale_height=e.scale_height, **env))


def _two_stage(**env) -> gt.Case:
    s1 = gt.Stage(vehicle=gt.Vehicle(m0=1.2e5, thrust=1.8e6, mass_flow=600.0,
                                     propellant_mass=9.0e4, area=4.9, cd=0.3),
                  jettison_mass=8.0e3, coast_time=5.0)
    m2 = 1.2e5 - 9.0e4 - 8.0e3
    s2 = gt.Stage(vehicle=gt.Vehicle(m0=m2, thrust=2.5e5, mass_flow=80.0,
                                     propellant_mass=1.6e4, area=4.9, cd=0.3, alpha_deg=1.0,
                                     cl=0.1))
    return gt.Case(environment=gt.Environment(rho0=1.225, scale_height=8.4e3, **env),
                   stages=(s1, s2), launch=gt.Launch.from_speed(speed=60.0, gamma_deg=88.0),
                   name="two-stage, regular start")


# --- the case keys ---------------------------------------------------------------------------

def test_round_earth_case_keys_round_trip():
    d = case_to_dict(gt.preset("paper-regular"))
    d["environment"] = {"earth": "round", "rotation_rate": -OMEGA, "mu": 3.9e14,
                        "radius": 6.4e6, "rho0": 1.0}
    case = case_from_dict(d)
    e = case.environment
    assert (e.earth, e.mu, e.radius, e.rotation_rate, e.rho0) == \
        ("round", 3.9e14, 6.4e6, -OMEGA, 1.0)
    assert case_from_dict(tomllib.loads(dumps_toml(case))) == case
    assert "g" not in case_to_dict(case)["environment"]
    flat = gt.preset("paper-regular")
    assert case_to_dict(flat)["environment"] == {"g": 9.81, "rho0": 1.225,
                                                 "scale_height": 2.6e4}


@pytest.mark.parametrize("table,field,allowed", [
    ({"earth": "round", "g": 9.81}, "environment.g", 'no g with environment.earth = "round"'),
    ({"rotation_rate": 1e-4}, "environment.rotation_rate", 'earth = "round" only'),
    # (no effect on a flat earth: refused, not ignored; a fuzzed case file with mu = 1 on a
    # flat earth came back from dumps_toml with the default mu)
    ({"mu": 1.0}, "environment.mu", 'a mu with environment.earth = "round" only'),
    ({"radius": 6.4e6}, "environment.radius", 'a radius with environment.earth = "round" only'),
    ({"earth": "sphere"}, "environment.earth", '"flat" or "round"'),
    ({"earth": "round", "mu": -1.0}, "environment.mu", "0 < mu <= 1e+21 (m^3/s^2)"),
    ({"earth": "round", "radius": 0.0}, "environment.radius", "1 <= radius <= 1e+09 (m)"),
    ({"earth": "round", "rotation_rate": 0.02}, "environment.rotation_rate",
     "-0.01 <= rotation_rate <= 0.01 (rad/s)"),
])
def test_round_earth_keys_refused(table, field, allowed):
    assert_environment_refused(table, field, allowed)


def assert_environment_refused(table: dict, field: str, allowed: str) -> None:
    """paper-regular with the ``[environment]`` table ``table`` is refused: an InputError
    naming ``field``, its message saying ``allowed``."""
    d = case_to_dict(gt.preset("paper-regular"))
    d["environment"] = table
    with pytest.raises(InputError) as ei:
        case_from_dict(d)
    assert ei.value.field == field and allowed in str(ei.value)


def test_round_earth_refuses_methods_i_ii_from_a_regular_start_and_from_rest():
    """(The start from rest itself is flown there: tests/test_rest_round.py.)"""
    case = _on(gt.preset("paper-regular"), **STILL)
    for c in (case, dataclasses.replace(case, launch=gt.Launch())):
        for m in ("I", "II"):
            with pytest.raises(InputError, match='"III" or "numeric".*earth = "round"'):
                gt.simulate(c, m)


# --- the equations written once --------------------------------------------------------------

@pytest.mark.parametrize("code", [ROUND, ROUND_VARYING])
def test_formulation_equals_the_reference_rhs(code):
    """The engine's round-earth formulation and tests/eq1_truth.rhs agree to rounding at random
    states, parameters and times (a linear schedule's rates for ROUND_VARYING)."""
    rng = np.random.default_rng(17)
    system = FORMULATIONS[code]()
    for _ in range(200):
        env = gt.Environment(earth="round", rho0=rng.uniform(0, 2),
                             scale_height=rng.uniform(5e3, 3e4), mu=rng.uniform(1e14, 5e14),
                             radius=rng.uniform(1e6, 7e6),
                             rotation_rate=rng.uniform(-1e-3, 1e-3))
        rates = rng.uniform(-1, 1, 4) * (code == ROUND_VARYING)
        engine = ArcEngine(rng.uniform(1e5, 1e7), rng.uniform(10, 3e3), rng.uniform(-10, 10),
                           rng.uniform(-5, 5), *rates)
        prm = pack_arc(env, engine, Aerodynamics(rng.uniform(1, 40), rng.uniform(0, 1),
                                                 rng.uniform(-0.5, 0.5)),
                       m_start=rng.uniform(5e5, 1e6), t_start=0.0, x_ref=0.0,
                       z_ref=rng.uniform(0, 1e3))
        y = np.array([rng.uniform(0, 1e6), rng.uniform(0, 3e5), rng.uniform(-3e3, 8e3),
                      rng.uniform(-3e3, 3e3)])
        t = rng.uniform(0, 100)
        out = np.empty(4)
        rhs(t, y, prm, out)
        values = dict(zip(system.state, y))
        values.update({n: float(prm[k]) for n, k in zip(system.params, system.slots)})
        got = [evaluate(e, values, t) for e in system.rhs]
        scale = [abs(y[2]) + abs(y[3]), abs(y[3]), 50.0, 50.0]
        for a, b, s in zip(got, out, scale):
            assert abs(a - b) <= 1e-13 * s, (code, a, b)


def test_rail_formulation_equals_the_reference_rail():
    """The round earth's rail: the engine's formulation and the reference's right-hand side
    agree to rounding on the rail (the velocity along it)."""
    rng = np.random.default_rng(18)
    system = FORMULATIONS[ROUND_RAIL]()
    for _ in range(100):
        env = gt.Environment(earth="round", mu=rng.uniform(1e14, 5e14),
                             radius=rng.uniform(1e6, 7e6), rotation_rate=rng.uniform(-1e-3, 1e-3))
        gamma = rng.uniform(30, 90)
        prm = rail_prm(pack_arc(env, ArcEngine(rng.uniform(1e5, 1e7), rng.uniform(10, 3e3),
                                               rng.uniform(-5, 5), 0.0),
                                Aerodynamics(10.0, 0.3, 0.1), m_start=rng.uniform(5e5, 1e6),
                                t_start=0.0, x_ref=0.0, z_ref=0.0), gamma, 0.0, 0.0)
        v = rng.uniform(0, 300)
        y = np.array([rng.uniform(0, 50), rng.uniform(0, 50), v * math.cos(math.radians(gamma)),
                      v * math.sin(math.radians(gamma))])
        t = rng.uniform(0, 10)
        want = make_rail_rhs(prm)(t, y)
        values = dict(zip(system.state, y))
        values.update({n: float(prm[k]) for n, k in zip(system.params, system.slots)})
        got = [evaluate(e, values, t) for e in system.rhs]
        for a, b, sc in zip(got, want, [v, v, 50.0, 50.0]):
            assert abs(a - b) <= 1e-13 * max(sc, 1.0), (a, b)


# --- against an independent integration ------------------------------------------------------

def _truth(case: gt.Case, altitude: float | None = None) -> dict[str, float]:
    """The burn-out state of ``case`` (constant-thrust stages, coasts, a regular start) by an
    integration of the same model in Cartesian inertial coordinates (DOP853, rtol 1e-13),
    converted to the round earth's coordinates and the orbit through it (the time, the
    inertial speed, path angle and energy, the apsides from the eccentricity vector); with
    ``altitude``, the state where the flight first rises through that altitude instead."""
    env, la = case.environment, case.launch
    mu, R, om = env.mu, env.radius, env.rotation_rate

    def frame(P):
        r = math.hypot(P[0], P[1])
        ev = P / r
        return r, ev, np.array([-ev[1], ev[0]])  # up, and the local horizontal (+x)

    def f(t, y, T, c, m0, t_a, A, B, ca, sa, kA):
        P, V = y[:2], y[2:]
        r, ev, eh = frame(P)
        vrel = V - om * r * eh  # the air turns with the earth
        u, w = vrel @ eh, vrel @ ev
        v = math.hypot(u, w)
        m = m0 - c * (t - t_a)
        k = kA * math.exp(-(r - R - la.z0) / env.scale_height) * v
        fu = (T * (ca * u - sa * w) / v - k * (A * u + B * w)) / m
        fw = (T * (sa * u + ca * w) / v - k * (-B * u + A * w)) / m
        acc = fu * eh + fw * ev - mu * P / r ** 3
        return np.concatenate([V, acc])

    t, y = (_rise(case) if la.mode == "kick" else
            (la.t0, _cartesian(env, la.x0, la.z0, la.u0, la.w0, 0.0)))
    rise = None
    if altitude is not None:
        def rise(t, y, *args):
            return math.hypot(y[0], y[1]) - R - altitude
        rise.terminal, rise.direction = True, 1.0
    risen = False
    for k, st in enumerate(case.stages):
        if risen:
            break
        v = st.vehicle
        burn = v.propellant_mass / v.mass_flow - (t - la.t0 if k == 0 else 0.0)
        m_now = v.m0 - v.mass_flow * (t - la.t0) if k == 0 else v.m0
        arcs = [(v.thrust, v.mass_flow, m_now, burn, v)]
        if st.coast_time and k < len(case.stages) - 1:
            arcs.append((0.0, 0.0, v.m1 - st.jettison_mass, st.coast_time, v))
        for T, c, m0, dur, veh in arcs:
            a, s = math.radians(veh.alpha_deg), math.radians(veh.alpha_deg + veh.eps_deg)
            args = (T, c, m0, t, veh.cd * math.cos(a) + veh.cl * math.sin(a),
                    veh.cl * math.cos(a) - veh.cd * math.sin(a), math.cos(s), math.sin(s),
                    0.5 * env.rho0 * veh.area)
            sol = solve_ivp(f, (t, t + dur), y, method="DOP853", rtol=1e-13, atol=1e-9,
                            args=args, events=rise)
            y, t = sol.y[:, -1], t + dur
            if rise is not None and sol.t_events[0].size:  # (a terminal event: the end)
                y, t, risen = sol.y_events[0][0], float(sol.t_events[0][0]), True
                break
    P, V = y[:2], y[2:]
    r, ev, eh = frame(P)
    vrel = V - om * r * eh
    theta = math.atan2(P[1], P[0]) - om * (t - la.t0)
    u, w = vrel @ eh, vrel @ ev
    energy = V @ V / 2 - mu / r
    a_ = -mu / (2 * energy)
    e_vec = ((V @ V - mu / r) * P - (P @ V) * V) / mu
    e = math.hypot(*e_vec)
    return {"x": R * theta, "z": r - R, "speed": math.hypot(u, w),
            "gamma_deg": math.degrees(math.atan2(w, u)), "speed_inertial": math.hypot(*V),
            "apoapsis_alt": a_ * (1 + e) - R, "periapsis_alt": a_ * (1 - e) - R,
            "t": t, "energy": energy,
            "gamma_inertial_deg": math.degrees(math.atan2(V @ ev, V @ eh))}


def truth_jacobian(case: gt.Case, keys, values, quantities, rel_h: float = 1e-4, *,
                   steps: dict | None = None, point=point_case,
                   altitude: float | None = None) -> np.ndarray:
    """``d(quantity)/d(key)`` of :func:`_truth` (its end, or where it first rises through
    ``altitude``) by central differences at the steps ``h/2`` and ``h`` (``h = rel_h |value|``,
    or ``steps[key] |value|``), Richardson-extrapolated; ``point(case, keys, values)`` makes
    the perturbed case (``point_case``; ``stage_keys.point_of`` where a later stage's m0
    follows the stage before).  The one differences helper of the round-earth sensitivity
    tests."""
    J = np.zeros((len(quantities), len(keys)))
    for j, (k, v) in enumerate(zip(keys, values)):
        h = (steps or {}).get(k, rel_h) * abs(v)

        def D(step):
            up = _truth(point(case, [k], [v + step]), altitude)
            dn = _truth(point(case, [k], [v - step]), altitude)
            return np.array([(up[q] - dn[q]) / (2.0 * step) for q in quantities])
        J[:, j] = (4.0 * D(0.5 * h) - D(h)) / 3.0
    return J


def _cartesian(env, x, z, u, w, t_rot):
    """The inertial position and velocity of the ground-relative state ``(x, z, u, w)``, the
    earth turned by ``t_rot`` seconds of rotation."""
    r = env.radius + z
    th = x / env.radius + env.rotation_rate * t_rot
    ev = np.array([math.cos(th), math.sin(th)])
    eh = np.array([-ev[1], ev[0]])
    return np.concatenate([r * ev, (u + env.rotation_rate * r) * eh + w * ev])


def _rise(case: gt.Case):
    """The vertical rise to the kick speed, then the kick: ``(t, inertial state)``.  The body
    turns with the earth (theta' = Om), so the radial equation in inertial polar coordinates,
    r'' - r Om^2 = (T cos(ae) - kA rho/rho0 A r'^2)/m - mu/r^2, is the whole motion."""
    env, la, v = case.environment, case.launch, case.vehicle
    a = math.radians(v.alpha_deg)
    A = v.cd * math.cos(a) + v.cl * math.sin(a)
    cae = math.cos(math.radians(v.alpha_deg + v.eps_deg))
    kA = 0.5 * env.rho0 * v.area

    def f(t, y):
        r, rd = y
        m = v.m0 - v.mass_flow * (t - la.t0)
        rho = math.exp(-(r - env.radius - la.z0) / env.scale_height)
        return [rd, (v.thrust * cae - kA * rho * A * rd * rd) / m - env.mu / r ** 2
                + env.rotation_rate ** 2 * r]

    def kick(t, y):
        return y[1] - la.kick_speed
    kick.terminal = True
    sol = solve_ivp(f, (la.t0, la.t0 + 100.0), [env.radius + la.z0, 0.0], method="DOP853",
                    rtol=1e-13, atol=1e-9, events=kick)
    t = float(sol.t_events[0][0])
    gamma = math.radians(90.0 - la.kick_deg)
    return t, _cartesian(env, la.x0, la.z0 + (sol.y_events[0][0][0] - env.radius - la.z0),
                         la.kick_speed * math.cos(gamma), la.kick_speed * math.sin(gamma),
                         t - la.t0)


def _close(got, want, floor):
    return abs(got - want) <= 1e-9 * max(abs(want), floor)


CASES = {
    "paper-regular round": lambda: _on(gt.preset("paper-regular"), **STILL),
    "paper-regular rotating": lambda: _on(gt.preset("paper-regular"), **ROTATING),
    "paper-regular westward": lambda: _on(gt.preset("paper-regular"), earth="round",
                                          rotation_rate=-OMEGA),
    "two-stage round": lambda: _two_stage(**STILL),
    "two-stage rotating": lambda: _two_stage(**ROTATING),
    "two-stage kick rotating": lambda: dataclasses.replace(
        _two_stage(**ROTATING), launch=gt.Launch(kick_speed=60.0, kick_deg=2.0)),
    "two-stage kick round": lambda: dataclasses.replace(
        _two_stage(**STILL), launch=gt.Launch(kick_speed=60.0, kick_deg=2.0)),
}


@pytest.mark.parametrize("method", ["III", "numeric"])
@pytest.mark.parametrize("name", list(CASES))
def test_burnout_against_an_independent_integration(name, method):
    case = CASES[name]()
    want = _truth(case)
    b = gt.simulate(case, method, tol=1e-12).burnout
    assert b is not None
    for key, floor in (("x", 1.0), ("z", 1.0), ("speed", 1.0), ("gamma_deg", 1e-6),
                       ("speed_inertial", 1.0), ("apoapsis_alt", 1.0),
                       ("periapsis_alt", 1.0)):
        assert _close(getattr(b, key), want[key], floor), (key, getattr(b, key), want[key])


def test_rotation_adds_the_surface_speed():
    """At the launch the inertial speed is the ground speed plus Omega r along +x."""
    case = _on(gt.preset("paper-regular"), **ROTATING)
    s = gt.simulate(case).end
    la = case.launch
    start = type(s)(la.t0, la.x0, la.z0, la.u0, la.w0, 1.0)
    start.earth = s.earth
    assert start.speed_inertial == pytest.approx(
        math.hypot(la.u0 + OMEGA * 6.378137e6, la.w0), rel=1e-15)


def test_vacuum_vertical_launch_keeps_its_energy():
    """A vertical launch in vacuum on a round, still earth stays vertical (x = u = 0); over its
    coast the energy is conserved (the closed form v^2/2 - mu/r), and the burn-out orbit's
    apoapsis (radial: -mu/E) is the coast's apogee."""
    v = gt.Vehicle(m0=1e4, thrust=2.5e5, mass_flow=80.0, propellant_mass=6e3, area=1.0)
    case = gt.Case(environment=gt.Environment(earth="round", rho0=0.0),
                   stages=(gt.Stage(vehicle=v, coast_time=2000.0),),
                   launch=gt.Launch.from_speed(speed=10.0, gamma_deg=90.0))
    traj = gt.simulate(case, tol=1e-12, events=[gt.Event(kind="apogee")])
    b, end = traj.info["stage_burnouts"][-1], traj.end  # the flight stops at speed zero
    assert traj.status is gt.Status.SPEED_ZERO
    assert b.x == 0.0 and b.u == 0.0 and end.x == 0.0 and end.u == 0.0
    mu, R = 3.986004418e14, 6.378137e6
    energy = b.speed ** 2 / 2 - mu / (R + b.z)
    assert b.energy == pytest.approx(energy, rel=1e-15)
    top = -mu / energy - R  # where the coast's energy is all potential
    assert _close(end.z, top, 1.0)
    apogee, = [e for e in traj.events if e.name == "apogee"]
    assert _close(apogee.state.z, top, 1.0)
    assert b.apoapsis_alt == pytest.approx(top, rel=1e-14)


def test_vacuum_apoapsis_is_the_coasts_apogee():
    """In vacuum, the apoapsis of the burn-out orbit (rotating earth) is the altitude of the
    apogee the integrator finds on the coast that follows."""
    v = gt.Vehicle(m0=1e4, thrust=2.5e5, mass_flow=80.0, propellant_mass=6e3, area=1.0,
                   alpha_deg=-1.0)
    case = gt.Case(environment=gt.Environment(earth="round", rho0=0.0, rotation_rate=OMEGA),
                   stages=(gt.Stage(vehicle=v, coast_time=1500.0),),
                   launch=gt.Launch.from_speed(speed=50.0, gamma_deg=85.0))
    for method in ("III", "numeric"):
        traj = gt.simulate(case, method, tol=1e-12, events=[gt.Event(kind="apogee")])
        apogee, = [e for e in traj.events if e.name == "apogee"]
        b = traj.info["stage_burnouts"][-1]
        assert _close(apogee.state.z, b.apoapsis_alt, 1.0), method


def test_flat_earth_states_carry_no_orbit():
    traj = gt.simulate(gt.preset("paper-regular"))
    b = traj.burnout
    assert (b.speed_inertial, b.gamma_inertial_deg, b.apoapsis_alt, b.periapsis_alt,
            b.energy) == (None,) * 5
    assert "speed_inertial" not in traj.to_dict()["burnout"]


def test_round_earth_burnout_in_json_and_report():
    case = _on(gt.preset("paper-regular"), **ROTATING)
    traj = gt.simulate(case)
    d = traj.to_dict()["burnout"]
    b = traj.burnout
    for k in ("speed_inertial", "gamma_inertial_deg", "apoapsis_alt", "periapsis_alt",
              "energy"):
        assert d[k] == getattr(b, k)
    from gravturn.report import simulate_report
    text = simulate_report(traj)
    assert "inertial speed" in text and "apoapsis altitude" in text


def test_round_earth_sweep_and_propagate_fly_the_round_kernels():
    """A sweep over a round case runs each point's own flight (never the flat batch loop), and
    propagate from the launch state reaches simulate's burn-out."""
    case = _on(gt.preset("paper-regular"), **ROTATING)
    res = gt.sweep(case, {"launch.gamma_deg": [75.0, 85.0]}, progress=False).to_dict()
    for k, g in enumerate((75.0, 85.0)):
        b = gt.simulate(dataclasses.replace(
            case, launch=gt.Launch.from_speed(speed=50.0, gamma_deg=g))).burnout
        assert (res["results"]["x"][k], res["results"]["z"][k]) == (b.x, b.z)
    la, b = case.launch, gt.simulate(case).burnout
    p = gt.propagate(case, la.t0, (la.x0, la.z0, la.u0, la.w0), b.t).end
    assert _close(p.z, b.z, 1.0) and _close(p.w, b.w, 1.0) and _close(p.x, b.x, 1.0)
