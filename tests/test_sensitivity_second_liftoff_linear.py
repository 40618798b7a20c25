"""Second derivatives (``gt.sensitivity(..., order=2)``, method III and the numeric
reference) of a vertical rise and kick followed by a linear schedule and pitch program (the
free flight's intervals flown by the ``VARYING`` formulation as from a regular start), against truth that shares none of their
derivation: the vertical rise integrated in the speed (so the kick at its speed is exact),
the kick's turn, then tests/schedule_truth.py's own linear interpolation, propellant root and
right-hand side, DOP853 knot to knot; the mixed Richardson differences of
test_sensitivity_second_liftoff to 1e-5 relative (floor 1e-7); the shipped example from the
command line.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import gravturn as gt
import schedule_truth as sch
import test_sensitivity_second_liftoff as second
from gravturn.cli import main
from refusals import assert_refused
from test_sensitivity_liftoff import _row

#: A small launcher rising vertically to a 3 deg kick at 30 m/s (about 3 s), its thrust and
#: flow held to 6 s and ramped down to 14 s, its thrust angle ramped from 8 s to 20 s (the
#: burn-out at about 23 s).
KICK_LINEAR = dict(
    name="kick then linear", environment=dict(g=9.81, rho0=1.225, scale_height=8400.0),
    launch=dict(z0=15.0, kick_speed=30.0, kick_deg=3.0),
    stage=[dict(m0=20000.0, thrust=4.0e5, mass_flow=120.0, propellant_mass=2400.0, area=2.0,
                cd=0.35, interpolate="linear", pitch_angle="eps_deg",
                pitch=[[8.0, 0.0], [20.0, 1.0]],
                schedule=[dict(t=6.0, thrust=4.0e5, mass_flow=120.0),
                          dict(t=14.0, thrust=3.0e5, mass_flow=90.0)])])


def _truth(case: gt.Case) -> dict:
    """``{"end": row}`` at burn-out (module docstring; t0 = 0, x0 = 0, from rest)."""
    env, la, st = case.environment, case.launch, case.stages[0]
    v = st.vehicle
    def rho(z):
        return env.rho0 * math.exp(-(z - la.z0) / env.scale_height)

    def rise(speed, Y):  # (t, z) in the speed: the constant engine's vertical motion
        a = (v.thrust - 0.5 * rho(Y[1]) * speed ** 2 * v.area * v.cd) \
            / (v.m0 - v.mass_flow * Y[0]) - env.g
        return [1.0 / a, speed / a]
    t, z = solve_ivp(rise, (0.0, la.kick_speed), [0.0, la.z0], method="DOP853",
                     rtol=1e-13, atol=1e-13).y[:, -1]
    d = math.radians(90.0 - la.kick_deg)
    y = np.array([la.x0, z, la.kick_speed * math.cos(d), la.kick_speed * math.sin(d),
                  v.m0 - v.mass_flow * t])
    s = sch.Schedule(v, st.schedule, "linear", st.pitch, st.pitch_angle)
    t_end = s.exhaust_time(v.propellant_mass)
    f = sch.rhs(env, la.z0, (v.area, v.cd, v.cl), *(lambda tt, q=q: s.value(q, tt)
                                                    for q in sch.QUANTITIES))
    for b in [b for b in s.breaks if t < b < t_end] + [t_end]:
        y, t = sch.solve(f, t, y, b).y[:, -1], b
    return {"end": _row(t, *y)}


@pytest.mark.parametrize("method", ["III", "numeric"])
def test_a_kick_then_a_linear_schedule_equals_mixed_differences(monkeypatch, method):
    monkeypatch.setattr(second, "_truth", _truth)
    second._check(gt.case_from_dict(KICK_LINEAR),
                  {"stage.1.schedule.2.thrust": 3.0e5, "stage.1.schedule.1.t": 6.0,
                   "launch.kick_deg": 3.0, "stage.1.cd": 0.35}, method=method)


@pytest.mark.parametrize("method", ["III", "numeric"])
def test_a_key_that_would_ramp_the_engine_under_the_rise_is_refused(method):
    # (stage.1.thrust moves the thrust's knot at ignition, ramping it towards the next)
    assert_refused(lambda: gt.sensitivity(gt.case_from_dict(KICK_LINEAR), "stage.1.thrust",
                                          order=2, method=method), "wrt")


@pytest.mark.parametrize("example,key", [("throttle_and_pitch", "stage.1.m0"),
                                         ("circular_orbit", "stage.1.thrust")])
def test_the_examples_with_a_kick_give_second_derivatives(example, key, capsys):
    assert main(["sensitivity", f"examples/{example}.toml", "--wrt", key, "--order",
                 "2"]) == 0
    out = capsys.readouterr().out
    assert f"d/d {key}" in out and "second derivatives" in out
