"""gt.sensitivity of stages with schedules (step and linear) and pitch programs, against
truth that shares none of its derivation:

- central differences with Richardson extrapolation of an independent flight: eq (1) with the
  schedule's thrust, flow and attitude histories written out again (piecewise constant or
  linear through the knots, the propellant root, stages and coasts), integrated by scipy's
  DOP853 at rtol 1e-13 piece by piece between the knots (tests/schedule_truth.py); the keys
  perturbed in the case dict itself (a later stage's m0 following from the stage before);
- the refusals that remain (the numeric reference on a linear schedule, a value an entry does
  not give, an entry time a pitch row shares, pitch rows, a lift-off phase).
"""

from __future__ import annotations

import copy
import json
import math

import numpy as np
import pytest

import gravturn as gt
from gravturn.errors import InputError
from schedule_truth import fly_reference

ENV = dict(g=9.80665, rho0=1.2, scale_height=8000.0)
QUANTITIES = ("t", "x", "z", "u", "w", "speed", "gamma_deg", "mass")

#: Two stages of step schedules: stage 1 changes thrust and alpha at 20 s, flow and eps at 45 s
#: (a flow change moves every later mass and the exhaustion), thrust again at 70 s, then a
#: coast of its own drag; stage 2 a step pitch program of eps and a thrust change at 20 s.
STEP = dict(name="step", environment=ENV,
            launch=dict(t0=1.5, x0=50.0, z0=100.0, speed=90.0, gamma_deg=80.0),
            stage=[dict(m0=52000.0, thrust=1.0e6, mass_flow=300.0, propellant_mass=33000.0,
                        area=3.2, cd=0.3, cl=0.05, alpha_deg=1.0, eps_deg=0.5,
                        jettison_mass=4000.0, coast_time=4.0, coast_cd=0.5,
                        schedule=[dict(t=20.0, thrust=1.1e6, alpha_deg=0.5),
                                  dict(t=45.0, mass_flow=280.0, eps_deg=0.2),
                                  dict(t=70.0, thrust=0.95e6)]),
                   dict(thrust=2.2e5, mass_flow=70.0, propellant_mass=10500.0, area=2.2,
                        cd=0.27, cl=0.03, alpha_deg=-0.5, eps_deg=0.3, pitch_angle="eps_deg",
                        pitch=[[10.0, 1.0], [30.0, -0.5]],
                        schedule=[dict(t=20.0, thrust=2.4e5)])])
STEP_KEYS = ("launch.gamma_deg", "launch.speed", "launch.t0", "stage.1.m0", "stage.1.thrust",
             "stage.1.mass_flow", "stage.1.propellant_mass", "stage.1.alpha_deg",
             "stage.1.eps_deg", "stage.1.cd", "stage.1.schedule.1.t",
             "stage.1.schedule.1.thrust", "stage.1.schedule.1.alpha_deg",
             "stage.1.schedule.2.t", "stage.1.schedule.2.mass_flow",
             "stage.1.schedule.2.eps_deg", "stage.1.schedule.3.t",
             "stage.1.schedule.3.thrust", "stage.1.jettison_mass", "stage.1.coast_time",
             "stage.2.thrust", "stage.2.eps_deg", "stage.2.schedule.1.t",
             "stage.2.schedule.1.thrust", "environment.g", "environment.rho0")

#: A linear schedule: thrust ramps to 1.15e6 N over 15 s, holds it to 60 s (an entry of the
#: same value: the interval 40..60 s is constant, yet its knots move its rates), then ramps
#: down to 80 s; alpha ramps to its 15 s knot, flow and eps to their 40 s knots; a coast, then
#: a constant second stage.
LINEAR = dict(name="linear", environment=ENV,
              launch=dict(t0=0.0, x0=0.0, z0=10.0, speed=90.0, gamma_deg=80.0),
              stage=[dict(m0=52000.0, thrust=1.0e6, mass_flow=300.0, propellant_mass=33000.0,
                          area=3.2, cd=0.3, cl=0.05, alpha_deg=1.0, eps_deg=0.5,
                          jettison_mass=4000.0, coast_time=4.0, interpolate="linear",
                          schedule=[dict(t=15.0, thrust=1.15e6, alpha_deg=0.3),
                                    dict(t=40.0, mass_flow=330.0, eps_deg=0.1),
                                    dict(t=60.0, thrust=1.15e6),
                                    dict(t=80.0, thrust=0.9e6)]),
                     dict(thrust=2.2e5, mass_flow=70.0, propellant_mass=10500.0, area=2.2,
                          cd=0.27, cl=0.03, alpha_deg=-0.5, eps_deg=0.3)])
LINEAR_KEYS = ("launch.gamma_deg", "launch.z0", "stage.1.m0", "stage.1.thrust",
               "stage.1.mass_flow", "stage.1.propellant_mass", "stage.1.alpha_deg",
               "stage.1.eps_deg", "stage.1.area", "stage.1.schedule.1.t",
               "stage.1.schedule.1.thrust", "stage.1.schedule.1.alpha_deg",
               "stage.1.schedule.2.t", "stage.1.schedule.2.mass_flow",
               "stage.1.schedule.2.eps_deg", "stage.1.schedule.3.t",
               "stage.1.schedule.3.thrust", "stage.1.schedule.4.t",
               "stage.1.schedule.4.thrust", "stage.1.jettison_mass", "stage.2.thrust",
               "environment.scale_height")

#: A linear pitch program of alpha (its knot at ignition is stage.1.alpha_deg) with a thrust
#: and a flow entry between its rows.
PITCH = dict(name="pitch", environment=ENV,
             launch=dict(t0=2.0, x0=0.0, z0=100.0, speed=80.0, gamma_deg=82.0),
             stage=[dict(m0=52000.0, thrust=1.0e6, mass_flow=300.0, propellant_mass=33000.0,
                         area=3.2, cd=0.3, cl=0.08, alpha_deg=1.0, eps_deg=0.5,
                         interpolate="linear", pitch=[[10.0, 2.0], [35.0, -1.0], [60.0, 0.3]],
                         schedule=[dict(t=25.0, thrust=1.05e6),
                                   dict(t=50.0, mass_flow=290.0)])])
PITCH_KEYS = ("launch.speed", "launch.z0", "launch.x0", "stage.1.alpha_deg", "stage.1.eps_deg",
              "stage.1.thrust", "stage.1.mass_flow", "stage.1.propellant_mass", "stage.1.cl",
              "stage.1.schedule.1.t", "stage.1.schedule.1.thrust", "stage.1.schedule.2.t",
              "stage.1.schedule.2.mass_flow", "environment.scale_height")

CASES = {"step": (STEP, STEP_KEYS), "linear": (LINEAR, LINEAR_KEYS),
         "pitch": (PITCH, PITCH_KEYS)}

# ---- the independent truth --------------------------------------------------------------------

def _table(d: dict, key: str) -> dict:
    """The table of case dict ``d`` that ``key`` names a value of."""
    parts = key.split(".")
    if parts[0] != "stage":
        return d[parts[0]]
    st = d["stage"][int(parts[1]) - 1]
    return st["schedule"][int(parts[3]) - 1] if parts[2] == "schedule" else st


def _value(d: dict, key: str) -> float:
    return float(_table(d, key).get(key.rsplit(".", 1)[1], 0.0))


def _perturbed(d: dict, key: str, value: float) -> dict:
    """``d`` with ``key = value`` (the dicts give no later stage's m0: it follows)."""
    out = copy.deepcopy(d)
    _table(out, key)[key.rsplit(".", 1)[1]] = value
    return out


def _end(d: dict) -> np.ndarray:
    """The end quantities of the independent flight of case dict ``d``."""
    t, y = fly_reference(gt.case_from_dict(d))["end"]
    x, z, u, w, m = y
    return np.array([t, x, z, u, w, math.hypot(u, w), math.degrees(math.atan2(w, u)), m])


def _richardson(d: dict, key: str) -> np.ndarray:
    """``d(end quantities)/d(key)``: central differences of the independent flight at steps
    h and 2h (h a thousandth of the key's size), Richardson-extrapolated."""
    v0 = _value(d, key)
    h = 1e-3 * max(abs(v0), 1.0)
    ends = {s: _end(_perturbed(d, key, v0 + s * h)) for s in (1, -1, 2, -2)}
    d1 = (ends[1] - ends[-1]) / (2 * h)
    d2 = (ends[2] - ends[-2]) / (4 * h)
    return (4 * d1 - d2) / 3


def _check(name: str, keys, method: str = "III") -> float:
    """gt.sensitivity of case ``name`` along ``keys`` against the differences of the
    independent flight: 1e-7 relative plus 1e-9 of each derivative's scale (the quantity's
    size over the key's, each at least one unit); the worst error in units of that allowance."""
    d = CASES[name][0]
    res = gt.sensitivity(gt.case_from_dict(d), list(keys), method=method, tol=1e-12)
    values = _end(d)
    assert res.status is gt.Status.BURNOUT
    assert np.allclose(res.values, values, rtol=1e-10, atol=1e-6)
    worst, misses = 0.0, []
    for j, key in enumerate(keys):
        want = _richardson(d, key)
        scale = np.maximum(np.abs(values), 1.0) / max(abs(_value(d, key)), 1.0)
        allowed = 1e-7 * np.abs(want) + 1e-9 * scale
        off = np.abs(res.jacobian[:, j] - want) / allowed
        worst = max(worst, float(off.max()))
        misses += [(QUANTITIES[i], key, res.jacobian[i, j], want[i]) for i in np.flatnonzero(
            off > 1.0)]
    assert misses == []
    return worst


@pytest.mark.parametrize("name", list(CASES))
def test_first_derivatives_equal_differences_of_an_independent_flight(name):
    _check(name, CASES[name][1])


def _event_time(d: dict, level: float) -> float:
    """The time the independent flight of case dict ``d`` first crosses ``level``."""
    return fly_reference(gt.case_from_dict(d), (level,))["events"][level][0]


def test_an_event_within_a_ramp_moves_as_the_independent_flight_s():
    """The altitude 2 km is crossed about 15 s after launch, on the first ramps: its time's
    derivatives against the Richardson differences of the independent flight's crossing; the
    altitude there does not move."""
    d, level = LINEAR, 2000.0
    keys = ("stage.1.schedule.1.t", "stage.1.schedule.1.thrust", "stage.1.alpha_deg",
            "stage.1.schedule.2.mass_flow", "launch.gamma_deg")
    res = gt.sensitivity(gt.case_from_dict(d), keys,
                         events=gt.Event(kind="altitude", value=level, name="2 km"))
    t_e = _event_time(d, level)
    assert res.event_value("2 km", "t") == pytest.approx(t_e, rel=1e-12) and 10.0 < t_e < 15.0
    for key in keys:
        v0 = _value(d, key)
        h = 1e-3 * max(abs(v0), 1.0)
        t = {s: _event_time(_perturbed(d, key, v0 + s * h), level) for s in (1, -1, 2, -2)}
        want = (4 * (t[1] - t[-1]) / (2 * h) - (t[2] - t[-2]) / (4 * h)) / 3
        assert res.event_d("2 km", "t", key) == pytest.approx(
            want, rel=1e-7, abs=1e-9 * t_e / max(abs(v0), 1.0)), key
        assert abs(res.event_d("2 km", "z", key)) <= 1e-9 * level / max(abs(v0), 1.0)


def test_the_numeric_reference_on_step_schedules():
    # (its arcs are constant ones: the schedule's sensitivities fall out of the arcs' chain)
    _check("step", ("stage.1.schedule.2.t", "stage.1.schedule.2.mass_flow", "stage.2.eps_deg",
                    "stage.1.thrust"), method="numeric")


def test_exact_motions_of_the_end():
    """Burn-out of the last stage: its mass is m1 whatever the schedules (only the stages'
    masses move it), and the end time moves with the exhaustion: a flow entry's time moves
    it by 1 - c_before/c_after (the propellant burned at the old flow over the moved time
    is missing at the new one), the new flow by -(propellant left)/c_after^2."""
    d = STEP
    res = gt.sensitivity(gt.case_from_dict(d), ["stage.1.schedule.2.t",
                                                "stage.1.schedule.2.mass_flow",
                                                "stage.2.propellant_mass"])
    assert res.d("mass", "stage.1.schedule.2.t") == 0.0
    assert res.d("mass", "stage.1.schedule.2.mass_flow") == 0.0
    assert res.d("mass", "stage.2.propellant_mass") == pytest.approx(-1.0, abs=1e-12)
    assert res.d("t", "stage.1.schedule.2.t") == pytest.approx(1.0 - 300.0 / 280.0, rel=1e-13)
    left = 33000.0 - 300.0 * 45.0  # burned at 280 kg/s after 45 s
    assert res.d("t", "stage.1.schedule.2.mass_flow") == pytest.approx(-left / 280.0 ** 2,
                                                                        rel=1e-13)


# ---- the refusals that remain -----------------------------------------------------------------

def _linear_pitch_with_shared_time() -> dict:
    d = copy.deepcopy(PITCH)
    d["stage"][0]["schedule"][0]["t"] = 35.0  # the time of the second pitch row
    return d


REFUSED = [
    # (the numeric reference on a linear schedule or pitch program was refused, naming
    # stage.1.interpolate: it differentiates them since, test_sensitivity_numeric_schedules.py,
    # to second order too, test_sensitivity_numeric_second.py, after a rail too; one that
    # ramps the thrust on the rail is refused by both methods, naming the knot)
    (dict(LINEAR, launch=dict(LINEAR["launch"], rail_length=20.0)), "stage.1.cd",
     dict(method="numeric", order=2), "stage.1.schedule.1.thrust",
     "leaves thrust constant during the launch rail"),
    (STEP, "stage.1.schedule.1.mass_flow", {}, "wrt", "a value the entry gives"),
    (STEP, "stage.1.schedule.4.t", {}, "wrt", "a numeric key"),
    (STEP, "stage.2.pitch", {}, "wrt", "a numeric key"),
    (_linear_pitch_with_shared_time(), "stage.1.schedule.1.t", {}, "wrt",
     "no pitch row shares"),
    # (a rail with a step schedule is differentiated now, .liftoff_arcs, and so is the start
    # from rest, .rest_arcs: its second derivatives are not)
    (dict(STEP, launch=dict(speed=0.0, gamma_deg=90.0)), "stage.1.cd", dict(order=2), "order",
     "a regular start"),
]


@pytest.mark.parametrize("d, key, kw, field, phrase", REFUSED,
                         ids=["numeric-linear-rail", "no-such-value", "no-entry",
                              "pitch-rows", "shared-time", "rest"])
def test_what_schedules_still_refuse(d, key, kw, field, phrase):
    with pytest.raises(InputError) as e:
        gt.sensitivity(gt.case_from_dict(d), key, **kw)
    text = str(e.value)
    assert (e.value.field, phrase in text, text.count("\n")) == (field, True, 0), text


def test_schedule_keys_have_their_units_and_rerun():
    res = gt.sensitivity(gt.case_from_dict(LINEAR), ("stage.1.schedule.2.t",
                                                     "stage.1.schedule.2.mass_flow"))
    assert res.unit("z", "stage.1.schedule.2.t") == "m/s"
    assert res.unit("x", "stage.1.schedule.2.mass_flow") == "m per kg/s"
    again = gt.rerun(json.dumps(res.to_dict()))
    assert np.array_equal(again.jacobian, res.jacobian)
