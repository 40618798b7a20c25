"""An independent flight of stages with schedules (step and linear) and pitch programs, for the
tests (never gravturn's own output).

Nothing here reuses gravturn's dynamics, reference integrator, flight or series code: the
right-hand side, the schedule interpolation (``np.interp``), the propellant root and the
stage/coast sequencing are written out again from the stated model, and integrated with
scipy's DOP853 at rtol 1e-13, piece by piece between the knots (the integrator never straddles
a kink or a step of a schedule).  Only the case's *inputs* are read from the gravturn.Case
(its stages, entries, pitch rows, launch and environment values).

Equations (flat earth, uniform g, exponential atmosphere), state (x, z, u, w, m) in SI:
    m du/dt = T [cos(ae) u - sin(ae) w]/V - q (A u + B w)
    m dw/dt = T [sin(ae) u + cos(ae) w]/V - q (A w - B u) - m g
    dm/dt   = -c(t)
with V = |(u, w)|, ae = alpha + eps, q = rho0 exp(-(z - z0)/ell) V S / 2,
A = cd cos(alpha) + cl sin(alpha), B = cl cos(alpha) - cd sin(alpha).

The model of a stage's schedule (docs of gravturn.Stage): each of thrust, flow, alpha, eps has
the knots (0, the vehicle's value), every entry that gives it and, for the pitch program's
angle (``pitch_angle``), every pitch row; "step": the value of the latest knot at or before
the piece's start; "linear": interpolated through the knots, the last held.  A coast flies
with thrust and flow zero, the mass after jettison and the stage's ``coast_*`` aerodynamics
where given, else the vehicle table's area, cd, cl, alpha_deg (and its eps).

Used by tests/test_linear_schedule_reference.py (the flights themselves) and
tests/test_sensitivity_schedules.py (central differences of its end).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp

__all__ = ["QUANTITIES", "REF_RTOL", "REF_ATOL", "knots", "Schedule", "rhs", "solve",
           "altitude_event", "Stop", "fly_reference"]

QUANTITIES = ("thrust", "mass_flow", "alpha_deg", "eps_deg")

# Reference integrator settings (rtol 1e-13, atol tiny).
REF_RTOL = 1e-13
REF_ATOL = 1e-12


def knots(vehicle, schedule, name, pitch=()):
    """Knots of one quantity: (0, the vehicle's value), every entry that gives it, and the
    rows of ``pitch`` (the pitch program, if it gives this quantity)."""
    ts, vs = [0.0], [float(getattr(vehicle, name))]
    for e in schedule:
        v = getattr(e, name)
        if v is not None:
            ts.append(float(e.t))
            vs.append(float(v))
    for t, v in pitch:
        ts.append(float(t))
        vs.append(float(v))
    return np.array(ts), np.array(vs)


class Schedule:
    """Thrust, flow, alpha, eps as functions of the time after ignition.

    "linear": np.interp through the knots (holds the last knot's value after it).
    "step": the value of the latest knot at or before t (piecewise-constant).
    ``pitch``: the pitch program's rows, knots of ``pitch_angle``.
    """

    def __init__(self, vehicle, schedule, interpolate, pitch=(), pitch_angle="alpha_deg"):
        self.mode = interpolate
        self.knots = {q: knots(vehicle, schedule, q, pitch if q == pitch_angle else ())
                      for q in QUANTITIES}
        self.breaks = sorted({float(e.t) for e in schedule} | {float(t) for t, _ in pitch})

    def value(self, name, t, left_of=None):
        ts, vs = self.knots[name]
        if self.mode == "linear":
            return float(np.interp(t, ts, vs))
        # Step: ``left_of`` is the start of the piece (values hold from an entry's t on).
        tt = t if left_of is None else left_of
        return float(vs[np.searchsorted(ts, tt, side="right") - 1])

    def exhaust_time(self, propellant):
        """Root of  int_0^t c(s) ds = propellant, piece by piece (c linear in each piece)."""
        edges = [0.0] + self.breaks
        used = 0.0
        for k, a in enumerate(edges):
            c_a = self.value("mass_flow", a, left_of=a)
            if k + 1 < len(edges):
                b = edges[k + 1]
                c_b = self.value("mass_flow", b, left_of=a) if self.mode == "linear" else c_a
                h = b - a
                piece = 0.5 * (c_a + c_b) * h
                if used + piece < propellant:
                    used += piece
                    continue
                slope = (c_b - c_a) / h
            else:
                slope = 0.0
            rem = propellant - used
            # slope h^2/2 + c_a h - rem = 0, the root without cancellation.
            return a + 2.0 * rem / (c_a + math.sqrt(c_a * c_a + 2.0 * slope * rem))
        raise AssertionError("unreachable")


def rhs(env, z0, aero, thrust, flow, alpha_deg, eps_deg):
    """dy/dt for y = (x, z, u, w, m); thrust, flow, alpha_deg, eps_deg are functions of t."""
    g, rho0, ell = env.g, env.rho0, env.scale_height
    area, cd, cl = aero

    def f(t, y):
        x, z, u, w, m = y
        V = math.hypot(u, w)
        T = thrust(t)
        al = math.radians(alpha_deg(t))
        ae = al + math.radians(eps_deg(t))
        A = cd * math.cos(al) + cl * math.sin(al)
        B = cl * math.cos(al) - cd * math.sin(al)
        q = 0.5 * rho0 * math.exp(-(z - z0) / ell) * V * area
        du = (T * (math.cos(ae) * u - math.sin(ae) * w) / V - q * (A * u + B * w)) / m
        dw = (T * (math.sin(ae) * u + math.cos(ae) * w) / V - q * (A * w - B * u)) / m - g
        return [u, w, du, dw, -flow(t)]
    return f


def solve(f, t_a, y, t_b, events=None):
    sol = solve_ivp(f, (t_a, t_b), y, method="DOP853", rtol=REF_RTOL, atol=REF_ATOL,
                    events=events)
    assert sol.success, sol.message
    return sol


def altitude_event(level):
    def ev(t, y):
        return y[1] - level
    return ev


class Stop(Exception):
    """Raised by the reference when it reaches ``t_stop``; carries the state there."""

    def __init__(self, y):
        super().__init__()
        self.y = y


def _coast_aero(st):
    """``(area, cd, cl), alpha_deg`` of the coast after stage ``st``: its coast_* values
    where given, else the vehicle table's."""
    v = st.vehicle
    pick = (lambda own, coast: own if coast is None else coast)
    return ((pick(v.area, st.coast_area), pick(v.cd, st.coast_cd), pick(v.cl, st.coast_cl)),
            pick(v.alpha_deg, st.coast_alpha_deg))


def fly_reference(case, alt_levels=(), t_stop=None):
    """Fly ``case`` stage by stage, knot to knot; returns burn-outs, end and event times
    (with ``t_stop``: only the state y = (x, z, u, w, m) at that time).

    * Powered arc of a stage: pieces between its schedule and pitch times and the burn-out
      (this file's root of the propellant integral), each with the interpolated schedule.
    * At burn-out: the stage's jettison_mass is dropped; then its coast (thrust 0, flow 0,
      the coast's aerodynamics).  The next stage ignites with its own m0.
    """
    env, la = case.environment, case.launch
    z0 = la.z0
    burnouts, exhausts, m_integrated = [], [], []
    event_times = {lv: [] for lv in alt_levels}

    def run(f, t_a, y_a, t_b):
        stop = t_stop is not None and t_stop <= t_b
        evs = [altitude_event(lv) for lv in alt_levels] or None
        sol = solve(f, t_a, y_a, t_stop if stop else t_b, events=evs)
        if stop:
            raise Stop(sol.y[:, -1].copy())
        if evs:
            for lv, te in zip(alt_levels, sol.t_events):
                # A crossing exactly at a piece boundary would be found twice; none is here.
                event_times[lv].extend(float(x) for x in te)
        return sol.y[:, -1].copy()

    t = la.t0
    y = np.array([la.x0, la.z0, la.u0, la.w0, case.stages[0].vehicle.m0])
    try:
        for st in case.stages:
            veh = st.vehicle
            y[4] = veh.m0                       # the stage ignites with its own vehicle mass
            sch = Schedule(veh, st.schedule, st.interpolate, st.pitch, st.pitch_angle)
            t_exh = sch.exhaust_time(veh.propellant_mass)
            exhausts.append(t_exh)
            t_ign = t
            edges = [0.0] + [b for b in sch.breaks if b < t_exh] + [t_exh]
            for a, b in zip(edges[:-1], edges[1:]):
                def fn(name, a=a, sch=sch, t_ign=t_ign):
                    return lambda tt: sch.value(name, tt - t_ign, left_of=a)
                f = rhs(env, z0, (veh.area, veh.cd, veh.cl), fn("thrust"), fn("mass_flow"),
                        fn("alpha_deg"), fn("eps_deg"))
                y = run(f, t_ign + a, y, t_ign + b)
            t = t_ign + t_exh
            # The exact burn-out mass (the integrated one agrees: test_reference_self_check).
            m_integrated.append(float(y[4]))
            y[4] = veh.m0 - veh.propellant_mass
            burnouts.append((t, y.copy()))
            y[4] -= st.jettison_mass
            if st.coast_time > 0.0:
                zero = (lambda tt: 0.0)
                aero, alpha = _coast_aero(st)
                f = rhs(env, z0, aero, zero, zero, (lambda tt, a=alpha: a),
                        (lambda tt, e=veh.eps_deg: e))
                y = run(f, t, y, t + st.coast_time)
                t += st.coast_time
    except Stop as stop:
        return stop.y
    assert t_stop is None, "t_stop after the end of the flight"
    return dict(burnouts=burnouts, end=(t, y), exhausts=exhausts, m_integrated=m_integrated,
                events=event_times)
