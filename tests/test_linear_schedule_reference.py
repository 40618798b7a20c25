"""Linear (piecewise-linear) schedules against a reference written from the equations.

Why this file: ``Stage(interpolate="linear")`` makes thrust, flow, alpha and eps ramp between
their knots, so the mass falls quadratically within an interval of varying flow and the
series (method III) must carry time-varying coefficients.  The reference
(tests/schedule_truth.py, shared with tests/test_sensitivity_schedules.py) reuses none of
gravturn's dynamics, reference integrator, flight or series code: the right-hand side, the
schedule interpolation (``np.interp``), the propellant root and the stage/coast sequencing
are written out again there from the stated model, and integrated with scipy's DOP853 at
rtol 1e-13, piece by piece between the knots (the integrator never straddles a kink of a
schedule).

The equations: tests/schedule_truth.py's docstring (flat earth, uniform g, exponential
atmosphere, state (x, z, u, w, m)).

Every expected value below is computed by the tests' own code at test time (no stored
numbers): ``schedule_truth.fly_reference`` (DOP853) for checks 1-4, ``mpmath.quad`` at 30
digits for 5.
"""

from __future__ import annotations

import dataclasses
import math

import mpmath
import numpy as np
import pytest

import gravturn as gt
from schedule_truth import Schedule as _Schedule
from schedule_truth import fly_reference as _fly_reference

S = gt.ScheduleEntry

# Relative-error floors: 1e-3 m for x, z; 1e-6 m/s for u, w.
FLOORS = np.array([1e-3, 1e-3, 1e-6, 1e-6])


def _state(s):
    return np.array([s.x, s.z, s.u, s.w])


def _rel(got, ref):
    """Largest component error, relative with floors 1e-3 m and 1e-6 m/s."""
    return float(np.max(np.abs(got - ref) / np.maximum(np.abs(ref), FLOORS)))


# ----------------------------------------------------------------------------------------------
# Cases (designed for this file; not the paper's numbers)
# ----------------------------------------------------------------------------------------------

_BASE = gt.preset("paper-regular")   # environment, regular launch (50 m/s at 80 deg), vehicle
ENV, LAUNCH, VEH = _BASE.environment, _BASE.launch, _BASE.vehicle


def _single(vehicle, schedule, interpolate="linear", launch=LAUNCH):
    st = gt.Stage(vehicle=vehicle, schedule=tuple(schedule), interpolate=interpolate)
    return gt.Case(environment=ENV, launch=launch, stages=(st,))


# "ramps": thrust ramps up 0..20 s and down 20..70 s; flow ramps down 0..70 s and up 70..100 s;
# alpha ramps 2 -> 0.5 deg (0..20 s), then through 0 to -1.5 deg (20..50 s, an entry giving
# only alpha); t=100 gives only the flow.  Exhaustion (about 141 s) is after the last knot.
RAMPS = [S(t=20.0, thrust=1.70e7, alpha_deg=0.5),
         S(t=50.0, alpha_deg=-1.5),
         S(t=70.0, thrust=1.45e7, mass_flow=1900.0),
         S(t=100.0, mass_flow=2100.0)]

# "pitch": an eps-only pitch program (alpha 0, lift 0.1 still acts through cl): eps ramps
# 0 -> 2 deg (0..15 s), 2 -> -3 deg (15..60 s), -3 -> 0 deg (60..100 s).
# Launched at t0 = 12.5 s from (x0, z0) = (-300 m, 1500 m): the knots are times after ignition
# (t0), and the density is rho0 at z0.
PITCH_VEH = dataclasses.replace(VEH, alpha_deg=0.0)
PITCH = [S(t=15.0, eps_deg=2.0), S(t=60.0, eps_deg=-3.0), S(t=100.0, eps_deg=0.0)]
PITCH_LAUNCH = dataclasses.replace(LAUNCH, t0=12.5, x0=-300.0, z0=1500.0)

# Two stages: stage 1 is the preset vehicle with a step schedule (alpha 2 -> 1 deg at 60 s),
# jettison 60 t and a 10 s coast (flown with the vehicle table's alpha 2, not the schedule's 1);
# stage 2 is linear (thrust and alpha ramp, flow ramps, an eps-only entry) followed by an 8 s
# coast flown with its vehicle table's alpha (+1), not the schedule's last (-2).  The coast rule
# matters here: flying both coasts with the schedule's last alpha instead (gravturn's
# coast_alpha_deg = 1 and -2, measured once while writing this file) moves the end state by
# about 2e-2 relative, far beyond the 1e-10 of check 1.
STAGE1_JETTISON = 6.0e4
STAGE2_VEH = gt.Vehicle(m0=VEH.m0 - VEH.propellant_mass - STAGE1_JETTISON, thrust=6.0e6,
                        mass_flow=1800.0, propellant_mass=3.0e5, area=20.0, cd=0.2, cl=0.05,
                        alpha_deg=1.0, eps_deg=0.0)
STAGE2_SCHED = [S(t=40.0, thrust=7.0e6, alpha_deg=-2.0),
                S(t=120.0, mass_flow=2000.0),
                S(t=150.0, eps_deg=1.5)]


def _two_stage(interpolate2="linear"):
    s1 = gt.Stage(vehicle=VEH, schedule=(S(t=60.0, alpha_deg=1.0),), interpolate="step",
                  jettison_mass=STAGE1_JETTISON, coast_time=10.0)
    s2 = gt.Stage(vehicle=STAGE2_VEH, schedule=tuple(STAGE2_SCHED), interpolate=interpolate2,
                  coast_time=8.0)
    return gt.Case(environment=ENV, launch=LAUNCH, stages=(s1, s2))


CASES = {
    "ramps": lambda: _single(VEH, RAMPS),
    "pitch": lambda: _single(PITCH_VEH, PITCH, launch=PITCH_LAUNCH),
    "two-stage": _two_stage,
}

_REF_CACHE: dict = {}


def _reference(name, alt_levels=()):
    key = (name, tuple(alt_levels))
    if key not in _REF_CACHE:
        _REF_CACHE[key] = _fly_reference(CASES[name](), alt_levels)
    return _REF_CACHE[key]


# ----------------------------------------------------------------------------------------------
# Tests
# ----------------------------------------------------------------------------------------------

@pytest.mark.parametrize("name", list(CASES))
def test_reference_self_check(name):
    """The reference's own consistency: the integrated mass equals m0 - propellant at its
    propellant root (the quadratic mass of a flow ramp), and gravturn's Stage.exhaust_time
    equals that root."""
    case = CASES[name]()
    for st in case.stages:
        sch = _Schedule(st.vehicle, st.schedule, st.interpolate)
        t_exh = sch.exhaust_time(st.vehicle.propellant_mass)
        # Exhaust time from this file's quadratic root vs gravturn's.
        assert st.exhaust_time == pytest.approx(t_exh, rel=1e-13, abs=0.0)
        # The integral of the interpolated flow to that root, by mpmath at 30 digits, is the
        # propellant (checks the root, not gravturn).
        with mpmath.workdps(30):
            pts = [0.0] + [b for b in sch.breaks if b < t_exh] + [t_exh]
            used = sum(mpmath.quad(lambda s, a=a: sch.value("mass_flow", float(s), left_of=a),
                                   [a, b]) for a, b in zip(pts[:-1], pts[1:]))
        assert float(used) == pytest.approx(st.vehicle.propellant_mass, rel=1e-13)
    # The mass integrated as a state by DOP853 (dm/dt = -c(t) from m0) agrees with the
    # exact burn-out mass m0 - propellant at that root.
    for st, m_int in zip(case.stages, _reference(name)["m_integrated"]):
        assert m_int == pytest.approx(st.vehicle.m0 - st.vehicle.propellant_mass, rel=1e-12)


@pytest.mark.parametrize("method", ["III", "numeric"])
@pytest.mark.parametrize("name", list(CASES))
def test_burnout_matches_reference(name, method):
    """Check 1: every stage's burn-out (and the end after the last coast) at tol 1e-12."""
    case = CASES[name]()
    ref = _reference(name)
    traj = gt.simulate(case, method, tol=1e-12)
    assert traj.status is gt.Status.BURNOUT, traj.message
    got = traj.info["stage_burnouts"]
    assert len(got) == len(ref["burnouts"])
    for st, s_got, (t_ref, y_ref) in zip(case.stages, got, ref["burnouts"]):
        assert s_got.t == pytest.approx(t_ref, rel=1e-13)
        assert _rel(_state(s_got), y_ref[:4]) <= 1e-10
        assert s_got.mass == pytest.approx(st.vehicle.m0 - st.vehicle.propellant_mass, rel=1e-9)
    t_end, y_end = ref["end"]
    assert traj.end.t == pytest.approx(t_end, rel=1e-13)
    assert _rel(_state(traj.end), y_end[:4]) <= 1e-10
    assert traj.end.mass == pytest.approx(y_end[4], rel=1e-9)


@pytest.mark.parametrize("tol", [1e-6, 1e-9])
@pytest.mark.parametrize("name", list(CASES))
def test_method3_error_follows_tol(name, tol):
    """Check 2: at a looser tol, method III's burn-out error is at most 20 tol."""
    ref = _reference(name)
    traj = gt.simulate(CASES[name](), "III", tol=tol)
    assert traj.status is gt.Status.BURNOUT, traj.message
    for s_got, (_, y_ref) in zip(traj.info["stage_burnouts"], ref["burnouts"]):
        assert _rel(_state(s_got), y_ref[:4]) <= 20 * tol
    assert _rel(_state(traj.end), ref["end"][1][:4]) <= 20 * tol


# Altitude levels crossed once while a schedule varies (times from the reference flight):
# "ramps" 5 km, about 27 s after ignition (thrust ramping down, alpha ramping through 0);
# "pitch" 4.5 km, about 21 s after ignition (within the 2 -> -3 deg eps ramp).
EVENT_LEVELS = {"ramps": 5000.0, "pitch": 4500.0}


@pytest.mark.parametrize("method", ["III", "numeric"])
@pytest.mark.parametrize("name", list(EVENT_LEVELS))
def test_altitude_event_in_varying_interval(name, method):
    """Check 3: a non-terminal altitude crossing during a ramp, to 1e-9 s."""
    level = EVENT_LEVELS[name]
    ref = _reference(name, (level,))
    t_ref = ref["events"][level]
    assert len(t_ref) == 1
    case = CASES[name]()
    knots = sorted({e.t for e in case.stages[0].schedule})
    # The crossing is inside a varying interval (strictly between two knots, first stage).
    t_after = t_ref[0] - case.launch.t0
    assert any(a < t_after < b for a, b in zip([0.0] + knots, knots))
    traj = gt.simulate(case, method, tol=1e-12,
                       events=[gt.Event(kind="altitude", value=level, terminal=False)])
    assert traj.status is gt.Status.BURNOUT, traj.message
    recs = [r for r in traj.events if not r.terminal]
    assert len(recs) == 1
    assert recs[0].t == pytest.approx(t_ref[0], abs=1e-9, rel=0.0)
    assert recs[0].state.z == pytest.approx(level, rel=1e-12)


# Stage 2 of "two-stage" (reference flight) ignites near 76.9 km, climbs to about 105 km and
# descends before its burn-out: 88 km is crossed rising about 19 s after its ignition (thrust,
# alpha and eps ramping) and falling about 140 s after it (eps still ramping to its 150 s knot).
STAGE2_LEVEL = 88000.0


@pytest.mark.parametrize("method", ["III", "numeric"])
def test_altitude_events_in_stage2_ramps(method):
    """Check 3 in the linear upper stage: both crossings of a level, rising and falling."""
    case = _two_stage()
    ref = _reference("two-stage", (STAGE2_LEVEL,))
    t_ign2 = ref["burnouts"][0][0] + case.stages[0].coast_time
    t_ref = ref["events"][STAGE2_LEVEL]
    assert len(t_ref) == 2
    # Both inside stage 2's varying schedule (eps ramps over its first 150 s).
    assert all(t_ign2 < t < t_ign2 + 150.0 for t in t_ref)
    traj = gt.simulate(case, method, tol=1e-12,
                       events=[gt.Event(kind="altitude", value=STAGE2_LEVEL, terminal=False)])
    assert traj.status is gt.Status.BURNOUT, traj.message
    recs = [r for r in traj.events if not r.terminal]
    assert len(recs) == 2
    for r, t in zip(recs, t_ref):
        assert r.t == pytest.approx(t, abs=1e-9, rel=0.0)
        assert r.state.z == pytest.approx(STAGE2_LEVEL, rel=1e-12)


@pytest.mark.parametrize("name", ["ramps", "two-stage"])
def test_step_mode_is_the_piecewise_constant_reference(name):
    """Check 4: the same entries with interpolate="step" give the piecewise-constant
    reference, and differ from the linear flight by far more than the tolerance."""
    if name == "ramps":
        case = _single(VEH, RAMPS, interpolate="step")
    else:
        case = _two_stage(interpolate2="step")
    ref_step = _fly_reference(case)
    for st, t_exh in zip(case.stages, ref_step["exhausts"]):
        assert st.exhaust_time == pytest.approx(t_exh, rel=1e-13)   # step-mode root
    ref_lin = _reference(name)
    for method in ("III", "numeric"):
        traj = gt.simulate(case, method, tol=1e-12)
        assert traj.status is gt.Status.BURNOUT, traj.message
        for st, s_got, (t_ref, y_ref) in zip(case.stages, traj.info["stage_burnouts"],
                                            ref_step["burnouts"]):
            assert s_got.t == pytest.approx(t_ref, rel=1e-13)
            assert _rel(_state(s_got), y_ref[:4]) <= 1e-10
        assert _rel(_state(traj.end), ref_step["end"][1][:4]) <= 1e-10
    # Linear and step flights are far apart (1e-3 relative is 1e7 times the 1e-10 above).
    assert _rel(ref_step["end"][1][:4], ref_lin["end"][1][:4]) > 1e-3


# ----------------------------------------------------------------------------------------------
# Check 5: closed form without gravity and drag
# ----------------------------------------------------------------------------------------------

def test_closed_form_speed_gain_vacuum_zero_g():
    """g = 0, rho0 = 0, alpha = eps = 0: the thrust stays along the velocity, the path is a
    straight line and  V(t) = V0 + int_0^t T(s)/m(s) ds,  s(t) = V0 t + int_0^t (t - s) T/m ds,
    with T and c ramping linearly over 0..t_r and holding after; m = m0 - int c.  Expected
    values by mpmath.quad at 30 digits; the exhaust time in closed form at 30 digits (the
    quadratic mass of the ramp, then the constant flow to the propellant mass)."""
    env = gt.Environment(g=0.0, rho0=0.0, scale_height=ENV.scale_height)
    veh = dataclasses.replace(VEH, alpha_deg=0.0, eps_deg=0.0, cl=0.0)
    t_r, T_r, c_r = 60.0, 1.2e7, 2400.0          # thrust ramps down, flow ramps up
    st = gt.Stage(vehicle=veh, schedule=(S(t=t_r, thrust=T_r, mass_flow=c_r),),
                  interpolate="linear")
    case = gt.Case(environment=env, launch=LAUNCH, stages=(st,))

    mp = mpmath.mp
    with mpmath.workdps(30):
        m0, P = mp.mpf(veh.m0), mp.mpf(veh.propellant_mass)
        T0, c0 = mp.mpf(veh.thrust), mp.mpf(veh.mass_flow)
        tr, Tr, cr = mp.mpf(t_r), mp.mpf(T_r), mp.mpf(c_r)
        kT, kc = (Tr - T0) / tr, (cr - c0) / tr

        def used(t):
            if t <= tr:
                return c0 * t + kc * t * t / 2
            return c0 * tr + kc * tr * tr / 2 + cr * (t - tr)

        def T(t):
            return T0 + kT * t if t <= tr else Tr

        def acc(t):
            return T(t) / (m0 - used(t))

        assert used(tr) < P                       # exhaustion after the ramp
        tb = tr + (P - used(tr)) / cr
        V0 = mp.sqrt(mp.mpf(LAUNCH.u0) ** 2 + mp.mpf(LAUNCH.w0) ** 2)
        dV = mp.quad(acc, [0, tr, tb])
        dist = V0 * tb + mp.quad(lambda s: (tb - s) * acc(s), [0, tr, tb])
        V1, tb_f, dV_f = float(V0 + dV), float(tb), float(dV)
        gam = mp.atan2(mp.mpf(LAUNCH.w0), mp.mpf(LAUNCH.u0))
        x1 = float(LAUNCH.x0 + dist * mp.cos(gam))
        z1 = float(LAUNCH.z0 + dist * mp.sin(gam))

    assert st.exhaust_time == pytest.approx(tb_f, rel=1e-13)
    for method in ("III", "numeric"):
        traj = gt.simulate(case, method, tol=1e-12)
        assert traj.status is gt.Status.BURNOUT, traj.message
        b = traj.burnout
        assert b.t == pytest.approx(tb_f, rel=1e-13)
        V = math.hypot(b.u, b.w)
        assert (V - float(V0)) == pytest.approx(dV_f, rel=1e-11)
        assert V == pytest.approx(V1, rel=1e-11)
        assert b.x == pytest.approx(x1, rel=1e-11)
        assert b.z == pytest.approx(z1, rel=1e-11)
        assert b.mass == pytest.approx(veh.m0 - veh.propellant_mass, rel=1e-12)
