"""Closed forms: the vacuum vertical climb (CD = CL = alpha = eps = 0, gamma = 90 deg).

    w(t) = w0 + (T/c) ln(m0/m(t)) - g (t - t0)
    z(t) = z0 + w0 (t - t0) + (T/c) [(t - t0) - (m(t)/c) ln(m0/m(t))] - g (t - t0)^2 / 2
"""


import numpy as np
import pytest
from scipy.optimize import brentq

import gravturn as gt

import truth


def closed_form(d, t):
    v, e, la = d["vehicle"], d["environment"], d["launch"]
    T, c, m0, g = v["thrust"], v["mass_flow"], v["m0"], e["g"]
    dt = t - la["t0"]
    m = m0 - c * dt
    w0 = la["speed"]
    w = w0 + (T / c) * np.log(m0 / m) - g * dt
    z = la["z0"] + w0 * dt + (T / c) * (dt - (m / c) * np.log(m0 / m)) - 0.5 * g * dt ** 2
    return z, w


@pytest.mark.parametrize("method", ["III", "I", "II", "numeric"])
@pytest.mark.parametrize("speed,z0,t0", [(50.0, 0.0, 0.0), (1.0, 0.0, 0.0), (900.0, 3.0e4, 12.5)])
def test_vacuum_vertical_climb(method, speed, z0, t0):
    d = truth.case_dict(cd=0.0, cl=0.0, alpha_deg=0.0, eps_deg=0.0, gamma_deg=90.0, speed=speed,
                        z0=z0, t0=t0)
    traj = gt.simulate(gt.case_from_dict(d), method, tol=1e-12)
    assert traj.status is gt.Status.BURNOUT
    ts = np.linspace(t0, traj.t_end, 23)
    s = traj(ts)
    z, w = closed_form(d, ts)
    assert np.all(np.abs(s.w - w) <= 1e-10 * np.maximum(np.abs(w), 1.0))
    assert np.all(np.abs(s.z - z) <= 1e-10 * np.maximum(np.abs(z), 1.0))
    assert np.all(s.x == 0.0) and np.all(s.u == 0.0)


@pytest.mark.parametrize("method", ["III", "I", "II"])
def test_vertical_stall_located_at_zero_speed(method):
    """Thrust below weight: w falls to 0 at the time the closed form gives; the model is
    singular there and the flight ends with SPEED_ZERO (never silently through it)."""
    d = truth.case_dict(cd=0.0, cl=0.0, alpha_deg=0.0, eps_deg=0.0, gamma_deg=90.0, speed=50.0,
                        thrust=5.0e6)
    t_stop = brentq(lambda t: closed_form(d, t)[1], 1e-6, truth.burn_time(d))
    traj = gt.simulate(gt.case_from_dict(d), method, tol=1e-12)
    assert traj.status is gt.Status.SPEED_ZERO
    assert traj.end.t == pytest.approx(t_stop, rel=1e-9)
    assert traj.end.z == pytest.approx(closed_form(d, t_stop)[0], rel=1e-9)
