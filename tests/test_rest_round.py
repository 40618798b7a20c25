"""The analytic start from rest beyond the paper's model (issue 17): a round (rotating) earth,
an exit area, the standard atmosphere (gravturn.series.rest_round).

Independent truths, all written here: (a) the series summed at s up to a third of its radius
satisfies eq (1) as this file writes it, to rounding; (b) the flight from rest to burn-out
against this file's own start from rest (the analytic solution's Taylor coefficients found by
Newton's method on the residual of eq (1), extracted by an FFT on a circle of the complex s
plane) continued by DOP853 (rtol 1e-13) in Cartesian inertial coordinates; (c) the round start
tends to the flat one as the radius grows (mu/R^2 = g, no rotation)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import fsolve

import gravturn as gt
from gravturn.flight.launch import rest_prm
from gravturn.series.liftoff import rest_series
from gravturn.series.rest_round import round_rest_series

OMEGA = 7.2921159e-5
MU, RADIUS = 3.986004418e14, 6.378137e6
# the 1976 standard (its constants and layers -- base geopotential altitude, lapse rate --
# written here) and issue 17's continuation above 86 km: isothermal in the geometric altitude
# at the 86 km temperature, scale height R* T86/(M0 g0 (R0/(R0 + 86 km))^2)
G0, M0, RSTAR, P_SEA, T_SEA, R0 = 9.80665, 0.0289644, 8.31432, 101325.0, 288.15, 6356766.0
US76 = ((0.0, -0.0065), (11000.0, 0.0), (20000.0, 0.001), (32000.0, 0.0028), (47000.0, 0.0),
        (51000.0, -0.0028), (71000.0, -0.002))


def _us76_bases():
    """``(Hb, L, Tb, pb)`` of each layer by the hydrostatic law, and the 86 km state."""
    out, t, p = [], T_SEA, P_SEA
    tops = [b[0] for b in US76[1:]] + [R0 * 86e3 / (R0 + 86e3)]
    for (hb, lapse), top in zip(US76, tops):
        out.append((hb, lapse, t, p))
        p = _layer_p(hb, lapse, t, p, top)
        t += lapse * (top - hb)
    return out, t, p


def _layer_p(hb, lapse, t, p, h):
    if lapse == 0.0:
        return p * np.exp(-G0 * M0 * (h - hb) / (RSTAR * t))
    return p * ((t + lapse * (h - hb)) / t) ** (-G0 * M0 / (RSTAR * lapse))


def us76_air(z):
    """Density (kg/m^3) and pressure (Pa) of the standard at geometric altitude ``z``
    (a real number; in the launch layer complex ``z`` too)."""
    bases, t86, p86 = _us76_bases()
    if np.iscomplexobj(z) or z < 86e3:
        h = R0 * z / (R0 + z)
        k = 0 if np.iscomplexobj(z) else max(i for i, b in enumerate(bases) if b[0] <= h or i == 0)
        hb, lapse, t, p = bases[k]
        temp = t + lapse * (h - hb)
        p = _layer_p(hb, lapse, t, p, h)
        return p * M0 / (RSTAR * temp), p
    hs = RSTAR * t86 / (M0 * G0 * (R0 / (R0 + 86e3)) ** 2)
    p = p86 * math.exp(-(z - 86e3) / hs)
    return p * M0 / (RSTAR * t86), p


def _env(earth="flat", om=0.0, atmosphere="exponential", **kw):
    if earth == "flat":
        return gt.Environment(atmosphere=atmosphere, **kw)
    return gt.Environment(earth="round", rotation_rate=om, atmosphere=atmosphere, **kw)


def _paper(env, exit_area=0.0) -> gt.Case:
    c = gt.preset("paper")
    v = dataclasses.replace(c.vehicle, exit_area=exit_area)
    return dataclasses.replace(c, environment=env, vehicle=v, stages=())


def _two_stage(env) -> gt.Case:
    s1 = gt.Stage(vehicle=gt.Vehicle(m0=1.2e5, thrust=1.8e6, mass_flow=600.0,
                                     propellant_mass=9.0e4, area=4.9, cd=0.3, alpha_deg=1.5,
                                     cl=0.1),
                  jettison_mass=8.0e3, coast_time=5.0)
    m2 = 1.2e5 - 9.0e4 - 8.0e3
    s2 = gt.Stage(vehicle=gt.Vehicle(m0=m2, thrust=2.5e5, mass_flow=80.0,
                                     propellant_mass=1.6e4, area=4.9, cd=0.3, alpha_deg=1.0,
                                     cl=0.1))
    return gt.Case(environment=env, stages=(s1, s2), launch=gt.Launch(), name="two-stage")


# --- the model, written here -------------------------------------------------------------------

def _air(case: gt.Case, v: gt.Vehicle):
    """``z -> (density, thrust acting)`` (numpy, complex z allowed near the launch): eq (4b)
    with ``p = p0 rho/rho0``, or the standard (:func:`us76_air`)."""
    env, z0 = case.environment, case.launch.z0
    if env.atmosphere == "us76":
        def f(z):
            rho, p = us76_air(z)
            return rho, v.thrust - v.exit_area * p
        return f

    def f(z):
        e = np.exp(-(z - z0) / env.scale_height)
        return env.rho0 * e, v.thrust - v.exit_area * env.p0 * e
    return f


def _earth(env):
    """``(mu, R, Om)``, mu 0 (and ``g``) on the flat earth."""
    return (env.mu, env.radius, env.rotation_rate) if env.round else (0.0, math.inf, 0.0)


def _rates(case, v, m, z, u, w, sp=None, on=True):
    """Eq (1), ground-relative, in the local frame: ``(du/dt, dw/dt)`` (numpy, complex ok:
    ``sp``, the speed ``sqrt(u^2 + w^2)`` on the branch that is positive for real s > 0; ``on``
    False: a coast, no thrust)."""
    mu, R, om = _earth(case.environment)
    rho, ta = _air(case, v)(z)
    ta = ta if on else 0.0
    a, ae = math.radians(v.alpha_deg), math.radians(v.alpha_deg + v.eps_deg)
    A = v.cd * math.cos(a) + v.cl * math.sin(a)
    B = v.cl * math.cos(a) - v.cd * math.sin(a)
    sp = np.sqrt(u * u + w * w) if sp is None else sp
    k = 0.5 * rho * v.area * sp
    fu = (ta * (math.cos(ae) * u - math.sin(ae) * w) / sp - k * (A * u + B * w)) / m
    fw = (ta * (math.sin(ae) * u + math.cos(ae) * w) / sp - k * (A * w - B * u)) / m
    if mu == 0.0:
        return fu, fw - case.environment.g
    r = R + z
    return (fu - u * w / r - 2 * om * w,
            fw + u * u / r + 2 * om * u + om * om * r - mu / (r * r))


def _residual(case, C, s):
    """Eq (1) less the series ``C`` (coefficients of x, z, u, w in s) at ``s``: 4 residuals,
    each over its scale."""
    v, mu, R = case.vehicle, *_earth(case.environment)[:2]
    y = [np.polyval(c[::-1], s) for c in C]
    dy = [np.polyval((c[1:] * np.arange(1, len(c)))[::-1], s) for c in C]
    du, dw = _rates(case, v, v.m0 - v.mass_flow * s, y[1], y[2], y[3])
    dx = y[2] * (R / (R + y[1])) if mu else y[2]
    return [(dy[0] - dx) / abs(y[2]), (dy[1] - y[3]) / abs(y[3]), (dy[2] - du) / 10.0,
            (dy[3] - dw) / 10.0]


CASES = {
    "round": lambda: _paper(_env("round")),
    "rotating": lambda: _paper(_env("round", OMEGA)),
    "westward": lambda: _paper(_env("round", -OMEGA)),
    "flat, exit area": lambda: _paper(_env(), 0.5),
    "rotating, exit area": lambda: _paper(_env("round", OMEGA), 3.0),
    "flat, us76": lambda: _paper(_env(atmosphere="us76")),
    "rotating, us76, exit area": lambda: _paper(_env("round", OMEGA, "us76"), 3.0),
    "two-stage round": lambda: _two_stage(_env("round")),
    "two-stage rotating": lambda: _two_stage(_env("round", OMEGA)),
}


@pytest.mark.parametrize("name", list(CASES))
def test_series_satisfies_eq1(name):
    """(a) The series from rest, order 60, summed at s = 1, 5, 10 s (its radius is 28 to 92 s
    in these cases), satisfies eq (1) written here to rounding (1e-11 of the speeds and of
    10 m/s^2; measured: 1.2e-15)."""
    case = CASES[name]()
    C = round_rest_series(rest_prm(case), case.launch.x0, case.launch.z0, 60)
    for s in (1.0, 5.0, 10.0):
        assert max(abs(r) for r in _residual(case, C, s)) < 1e-11, (s, _residual(case, C, s))


def _gamma_star(case) -> float:
    """cos(gamma*) = Ta sin(ae)/(m0 g_eff), g_eff = mu/r0^2 - Om^2 r0 (flat: g)."""
    v, env = case.vehicle, case.environment
    mu, R, om = _earth(env)
    z0 = case.launch.z0
    g = mu / (R + z0) ** 2 - om * om * (R + z0) if mu else env.g
    ta = _air(case, v)(z0)[1]
    return math.acos(ta * math.sin(math.radians(v.alpha_deg + v.eps_deg)) / (v.m0 * g))


def test_gamma_star_is_the_effective_gravitys():
    for name, make in CASES.items():
        case = make()
        got = gt.simulate(case, tol=1e-10).info["gamma_star_deg"]
        assert got == pytest.approx(math.degrees(_gamma_star(case)), abs=1e-12), name


# --- (b) the flight from rest against an independent one ---------------------------------------

def _own_start(case, s1: float, n: int = 24, rc: float = 4.0, m: int = 64):
    """This file's own start from rest: ``(u, w) = s W(s)``, ``W`` a polynomial of degree
    ``n - 1`` whose coefficients make the Taylor coefficients 0..n-1 of ``m (u, w)' - m (du/dt,
    dw/dt)`` (eq 1, :func:`_rates`) vanish (fsolve from ``W0 = |W0| e(gamma*)``), those
    coefficients taken by an FFT on the circle ``|s| = rc``; returns ``(x, z, u, w)`` at
    ``s1`` (x by Gauss-Legendre quadrature of ``x' = u R/r``)."""
    v, mu, R = case.vehicle, *_earth(case.environment)[:2]
    z0 = case.launch.z0
    sc = rc * np.exp(2j * np.pi * np.arange(m) / m)
    scale = rc ** np.arange(n)

    def fields(c, s):
        Wu, Ww = np.polyval(c[0][::-1], s), np.polyval(c[1][::-1], s)
        dWu = np.polyval((c[0][1:] * np.arange(1, n))[::-1], s)
        dWw = np.polyval((c[1][1:] * np.arange(1, n))[::-1], s)
        z = z0 + np.polyval(np.concatenate([[0.0, 0.0], c[1] / np.arange(2, n + 2)])[::-1], s)
        return Wu, Ww, Wu + s * dWu, Ww + s * dWw, z

    def eqs(d):
        c = d.reshape(2, n) / scale
        Wu, Ww, du, dw, z = fields(c, sc)
        mass = v.m0 - v.mass_flow * sc
        fu, fw = _rates(case, v, mass, z, sc * Wu, sc * Ww, sc * np.sqrt(Wu * Wu + Ww * Ww))
        out = [np.fft.fft(mass * (du - fu))[:n].real / m, np.fft.fft(mass * (dw - fw))[:n].real / m]
        return np.concatenate(out) / (v.m0 * 10.0)

    g = _gamma_star(case)
    a0 = 10.0
    d0 = np.zeros((2, n))
    d0[:, 0] = a0 * math.cos(g), a0 * math.sin(g)
    d, info, ok, msg = fsolve(eqs, d0.ravel(), xtol=1e-15, full_output=True)
    assert np.max(np.abs(eqs(d))) < 1e-13, msg  # (fsolve may say xtol is too small)
    c = d.reshape(2, n) / scale
    Wu, Ww, _, _, z = fields(c, s1)
    xs, ws = np.polynomial.legendre.leggauss(30)
    sq = 0.5 * s1 * (xs + 1.0)
    uq, zq = sq * fields(c, sq)[0], fields(c, sq)[4]
    x = case.launch.x0 + 0.5 * s1 * np.sum(ws * uq * ((R / (R + zq)) if mu else 1.0))
    return np.array([x, z, s1 * Wu, s1 * Ww])


def _inertial(case, v, thrusting: bool, m_start: float, t_start: float):
    """Eq (1) of vehicle ``v`` as a DOP853 right-hand side in time: Cartesian inertial
    position and velocity on a round earth (the air turning with it), ``(x, z, u, w)`` on the
    flat one; a coast (``thrusting`` False) without thrust, flow or exit area."""
    env = case.environment
    mu, R, om = _earth(env)
    flow = v.mass_flow if thrusting else 0.0

    def flat(t, y):
        du, dw = _rates(case, v, m_start - flow * (t - t_start), y[1], y[2], y[3],
                        on=thrusting)
        return [y[2], y[3], du, dw]

    def f(t, y):
        P, V = y[:2], y[2:]
        r = math.hypot(*P)
        ev = P / r
        eh = np.array([-ev[1], ev[0]])
        vrel = V - om * r * eh
        m = m_start - flow * (t - t_start)
        u, ww = vrel @ eh, vrel @ ev
        # the local rates less the frame's terms are the thrust and air forces per unit mass
        du, dw = _rates(dataclasses.replace(case, environment=_env(
            atmosphere=env.atmosphere, rho0=env.rho0, scale_height=env.scale_height, g=0.0)),
            v, m, r - R, u, ww, on=thrusting)
        return np.concatenate([V, du * eh + dw * ev - mu * P / r ** 3])
    return f if mu else flat


def _truth_from_rest(case, s1: float = 4.0) -> dict:
    """Burn-out ``x, z, speed, gamma_deg`` of ``case`` from :func:`_own_start` at ``s1``, then
    DOP853 (rtol 1e-13) stage by stage (coasts between)."""
    env, la = case.environment, case.launch
    mu, R, om = _earth(env)
    x, z, u, w = _own_start(case, s1)
    t = la.t0 + s1
    if mu:
        r, th = R + z, x / R + om * s1
        ev = np.array([math.cos(th), math.sin(th)])
        eh = np.array([-ev[1], ev[0]])
        y = np.concatenate([r * ev, (u + om * r) * eh + w * ev])
    else:
        y = np.array([x, z, u, w])
    for k, st in enumerate(case.stages):
        v = st.vehicle
        arcs = [(True, v.m0 - v.mass_flow * (t - la.t0) if k == 0 else v.m0,
                 v.propellant_mass / v.mass_flow - (t - la.t0 if k == 0 else 0.0))]
        if st.coast_time and k < len(case.stages) - 1:
            arcs.append((False, v.m1 - st.jettison_mass, st.coast_time))
        for thrusting, m_start, dur in arcs:
            sol = solve_ivp(_inertial(case, v, thrusting, m_start, t), (t, t + dur), y,
                            method="DOP853", rtol=1e-13, atol=1e-9)
            y, t = sol.y[:, -1], t + dur
    if not mu:
        return {"x": y[0], "z": y[1], "speed": math.hypot(y[2], y[3]),
                "gamma_deg": math.degrees(math.atan2(y[3], y[2]))}
    P, V = y[:2], y[2:]
    r = math.hypot(*P)
    ev = P / r
    eh = np.array([-ev[1], ev[0]])
    vrel = V - om * r * eh
    u, w = vrel @ eh, vrel @ ev
    return {"x": R * (math.atan2(P[1], P[0]) - om * (t - la.t0)), "z": r - R,
            "speed": math.hypot(u, w), "gamma_deg": math.degrees(math.atan2(w, u))}


@pytest.mark.parametrize("method", ["III", "numeric"])
@pytest.mark.parametrize("name", list(CASES))
def test_burnout_from_rest_against_an_independent_flight(name, method):
    """(b) Burn-out x, z, speed and gamma to 1e-9 relative (floors 1 m, 1 m/s, 1e-6 deg)."""
    case = CASES[name]()
    want = _truth_from_rest(case)
    b = gt.simulate(case, method, tol=1e-12).burnout
    for key, floor in (("x", 1.0), ("z", 1.0), ("speed", 1.0), ("gamma_deg", 1e-6)):
        got = getattr(b, key)
        assert abs(got - want[key]) <= 1e-9 * max(abs(want[key]), floor), (key, got, want[key])


def test_a_large_still_earth_tends_to_the_flat_one():
    """(c) No rotation, ``mu = g R^2``: as R grows the round start from rest tends to the
    paper's flat one (its coefficients, and the burn-out), the differences falling as 1/R."""
    flat = _paper(_env())
    g = flat.environment.g
    C0 = rest_series(rest_prm(flat), 0.0, 0.0, 12)
    b0 = gt.simulate(flat, tol=1e-12).burnout
    diffs = []
    for R in (1e7, 1e8, 1e9):
        case = _paper(_env("round", mu=g * R * R, radius=R))
        C = round_rest_series(rest_prm(case), 0.0, 0.0, 12)
        dc = np.max(np.abs(C - C0)[:, 1:] / np.abs(C0[:, 1:]).max(axis=1, keepdims=True))
        b = gt.simulate(case, tol=1e-12).burnout
        diffs.append((dc, abs(b.z - b0.z) / b0.z, abs(b.x - b0.x) / abs(b0.x)))
    for (c1, z1, x1), (c2, z2, x2) in zip(diffs, diffs[1:]):
        for a, b in ((c1, c2), (z1, z2), (x1, x2)):
            assert 7.0 < a / b < 13.0, diffs
    assert max(diffs[-1]) < 1e-3, diffs


def test_a_start_from_rest_near_resonance_warns():
    """lambda within 1e-2 of an integer (the paper's vehicle on a round, rotating earth with
    a 4 m^2 exit area: 1.0002, by the balance written here) flies, but says that the start
    from rest hangs on the vehicle's numbers; the paper's own start (0.958) does not."""
    from pathlib import Path
    paper = gt.load_case(Path(__file__).resolve().parents[1] / "examples" / "paper.toml")
    near = paper.replace(environment=gt.Environment(earth="round", rotation_rate=7.2921159e-5),
                         vehicle=dataclasses.replace(paper.vehicle, exit_area=4.0))
    e, v = near.environment, near.vehicle
    g_eff = e.mu / e.radius ** 2 - e.rotation_rate ** 2 * e.radius
    acting = v.thrust - 101325.0 * v.exit_area  # (at the surface)
    ae = math.radians(v.alpha_deg + v.eps_deg)
    gs = math.acos(acting * math.sin(ae) / (v.m0 * g_eff))
    lam = g_eff * math.sin(gs) / (acting / v.m0 * math.cos(ae) - g_eff * math.sin(gs))
    assert abs(lam - 1.0) < 1e-3
    traj = gt.simulate(near)
    assert traj.info["lambda"] == pytest.approx(lam, rel=1e-12)
    assert any("near resonance" in w and f"{traj.info['lambda']:.9g}" in w
               for w in traj.warnings)
    assert not any("resonance" in w for w in gt.simulate(paper).warnings)
