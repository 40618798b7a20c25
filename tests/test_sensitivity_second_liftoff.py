"""Second derivatives (``gt.sensitivity(..., order=2)``, method III) of flights that lift off
from a launch rail or rise vertically to a pitch-over kick, against truth that shares none of
their derivation: the four-point mixed central differences (the three-point second one for a
key twice) of the end of the flight integrated by tests/test_sensitivity_liftoff.py's own
physics (the motion along the rail, its release or the kick's turn, the free flight: DOP853 at
rtol 1e-13, the release polished by Newton steps), at steps h and h/2, Richardson-extrapolated
(error O(h^4)) -- to 1e-5 relative (the issue's bound; floor: 1e-7 of the entry's natural
size, the quantity's over the two keys'); the first derivatives of order 2 equal to order 1's
to 1e-9; the command on a shipped example with a kick.  The numeric reference's second
derivatives (``method="numeric"``: every piece by DOP853 on the second-order variational
equations, the rail's too) against the same truth, and against method III's.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import gravturn as gt
import test_sensitivity_liftoff as liftoff
from gravturn.cli import main
from gravturn.sweeps.points import point_case
from refusals import assert_refused
from test_sensitivity_liftoff import (OMEGA, QUANTITIES, RISER, ROCKET, TOWER, _case, _round,
                                     _truth)
from mixed_differences import mixed_difference

#: Relative steps of the differences where the default (2e-3 of the key's value) is not the
#: best compromise of the truncation (O(h^4)) and the integration's noise (over h^2).
STEPS = {"launch.kick_deg": 2e-2, "vehicle.cd": 5e-2, "vehicle.alpha_deg": 2e-2,
         "launch.x0": 2e-1, "launch.t0": 2e-1}


def _end(case: gt.Case, keys: list, values: list, at: str = "end") -> np.ndarray:
    """The independent end (:data:`QUANTITIES`) of ``case`` with ``keys`` at ``values`` (or
    its record ``at``: the lift-off's)."""
    moved = point_case(case, keys, values)
    _LOSS["pa"] = moved.vehicle.exit_area * moved.environment.p0  # (test_..._exit_area's)
    return _truth(moved)[at]


#: ``Ae p0`` of the case the truth flies (:func:`test_a_kick_with_an_exit_area_equals_mixed_
#: differences` makes its thrust ``T - Ae p0 rho/rho0``).
_LOSS = {"pa": 0.0}


def _mixed(case: gt.Case, a: tuple, b: tuple, at: str = "end") -> np.ndarray:
    """``d2(end)/da db`` by the mixed central differences at steps ``h``, ``h/2`` (``h``:
    :data:`STEPS` or 2e-3 of the key's value, of 1 for a key at 0), Richardson-extrapolated; ``a``, ``b``:
    ``(key, value)``."""
    (ka, va), (kb, vb) = a, b
    ha, hb = STEPS.get(ka, 2e-3) * (abs(va) or 1.0), STEPS.get(kb, 2e-3) * (abs(vb) or 1.0)

    def end(da, db):
        if ka == kb:
            return _end(case, [ka], [va + da + db], at)
        return _end(case, [ka, kb], [va + da, vb + db], at)

    return mixed_difference(end, ha, hb, ka == kb)


def _check(case: gt.Case, keys: dict, status=gt.Status.BURNOUT, events=(), at="end",
           method="III") -> float:
    """order 2 of ``case`` by ``method`` along ``keys`` (``{key: value}``, with ``events``)
    against the differences of the truth's end (or its record ``at``) for every pair; the
    worst error in units of the allowance."""
    names = list(keys)
    res = gt.sensitivity(case, names, tol=1e-12, order=2, events=events, method=method)
    assert res.status is status
    np.testing.assert_array_equal(res.hessian, res.hessian.transpose(0, 2, 1))
    rows = [res.quantities.index(q) for q in QUANTITIES]
    values = np.maximum(np.abs(np.asarray(res.values)[rows]), 1.0)
    kscale = np.array([abs(v) or 1.0 for v in keys.values()])
    one = gt.sensitivity(case, names, tol=1e-12, events=events, method=method)
    first = one.jacobian
    # (the events' points, the lift-off's among them, are the first-order flight's)
    assert res.events == one.events
    np.testing.assert_array_equal(res.event_jacobians, one.event_jacobians)
    assert np.all(np.abs(res.jacobian - first) <= 1e-9 * np.abs(first)
                  + 1e-9 * np.maximum(np.abs(np.asarray(res.values)), 1.0)[:, None] / kscale)
    worst = 0.0
    for ka, kb in [(p, q) for i, p in enumerate(names) for q in names[i:]]:
        a, b = names.index(ka), names.index(kb)
        got = res.hessian[rows, a, b]
        want = _mixed(case, (ka, keys[ka]), (kb, keys[kb]), at)
        allow = 1e-5 * np.abs(want) + 1e-7 * values / (kscale[a] * kscale[b])
        units = np.abs(got - want) / allow
        if status is gt.Status.GROUND_IMPACT:  # (the altitude stays 0: the truth's is noise)
            assert got[QUANTITIES.index("z")] == 0.0
            units[QUANTITIES.index("z")] = 0.0
        assert np.all(units <= 1.0), (ka, kb, got, want, units)
        worst = max(worst, float(units.max()))
    return worst


@pytest.mark.parametrize("method", ["III", "numeric"])
def test_a_rail_from_rest_equals_mixed_differences_of_the_independent_flight(method):
    _check(gt.case_from_dict(ROCKET), {"launch.rail_length": 12.0, "launch.gamma_deg": 84.0,
                                       "vehicle.thrust": 40.0e3}, method=method)


@pytest.mark.parametrize("method", ["III", "numeric"])
def test_a_vertical_rise_to_a_kick_at_a_speed_equals_mixed_differences(method):
    _check(gt.case_from_dict(RISER), {"launch.kick_speed": 30.0, "launch.kick_deg": 3.0,
                                      "vehicle.mass_flow": 120.0}, method=method)


@pytest.mark.parametrize("method", ["III", "numeric"])
def test_a_terminal_event_the_kicks_turn_crosses_ends_the_flight_at_the_kick(method):
    """A kick at a time whose turn crosses a terminal path angle: the end is the state after
    the kick, moving with the kick's time (linear) and the turn (its closed form)."""
    case = _case(RISER, kick_speed=None, kick_time=4.0)
    stop = gt.Event(kind="path_angle", value=88.0, terminal=True)
    _check(case, {"launch.kick_time": 4.0, "launch.kick_deg": 3.0, "vehicle.thrust": 4.0e5},
           gt.Status.EVENT, [stop], "pitch-over kick", method)


def test_a_kick_with_an_exit_area_equals_mixed_differences(monkeypatch):
    """An exit area (the thrust against ambient pressure, ``T - Ae p0 rho/rho0`` in the
    exponential air): the truth's thrust made so (on the rise and in free flight)."""
    ae, p0, rho0 = 0.5, 101325.0, RISER["environment"]["rho0"]
    force = liftoff._force

    def with_loss(T, body, rho, v, vh):
        return force(T - _LOSS["pa"] * rho / rho0 if T > 0.0 else T, body, rho, v, vh)
    d = json.loads(json.dumps(RISER))
    d["vehicle"]["exit_area"] = ae
    case = gt.case_from_dict(d)
    assert case.environment.p0 == p0
    monkeypatch.setattr(liftoff, "_force", with_loss)
    _check(case, {"vehicle.exit_area": ae, "launch.kick_deg": 3.0, "environment.p0": p0})


def _two_stages() -> gt.Case:
    d = json.loads(json.dumps(RISER))
    v = d.pop("vehicle")
    d["stage"] = [dict(v, jettison_mass=3000.0, coast_time=4.0),
                  dict(thrust=1.0e5, mass_flow=30.0, propellant_mass=900.0, area=2.0,
                       cd=0.3, alpha_deg=0.5)]
    return gt.case_from_dict(d)


def _low() -> gt.Case:
    return gt.case_from_dict(dict(ROCKET, launch=dict(ROCKET["launch"], gamma_deg=25.0),
                                  vehicle=dict(ROCKET["vehicle"], thrust=13.0e3)))


@pytest.mark.slow
@pytest.mark.parametrize("method", ["III", "numeric"])
@pytest.mark.parametrize("make, keys, status", [
    (lambda: _case(ROCKET, rail_length=None, rail_release_speed=35.0, speed=4.0),
     {"launch.rail_release_speed": 35.0, "launch.speed": 4.0, "launch.gamma_deg": 84.0,
      "vehicle.m0": 1000.0}, gt.Status.BURNOUT),
    (lambda: gt.case_from_dict(ROCKET), {"launch.x0": 50.0, "launch.z0": 120.0,
                                         "launch.t0": 3.0, "launch.gamma_deg": 84.0},
     gt.Status.BURNOUT),
    (lambda: gt.case_from_dict(TOWER), {"vehicle.cd": 0.4, "vehicle.alpha_deg": -10.0,
                                        "environment.rho0": 1.225, "launch.gamma_deg": 80.0},
     gt.Status.BURNOUT),
    (lambda: _case(RISER, kick_speed=None, kick_time=4.0),
     {"launch.kick_time": 4.0, "launch.kick_deg": 3.0, "launch.t0": 0.0,
      "vehicle.thrust": 4.0e5}, gt.Status.BURNOUT),
    (_two_stages, {"launch.kick_speed": 30.0, "launch.kick_deg": 3.0,
                   "stage.1.coast_time": 4.0, "stage.2.thrust": 1.0e5}, gt.Status.BURNOUT),
    (_low, {"launch.rail_length": 12.0, "launch.gamma_deg": 25.0, "vehicle.thrust": 13.0e3},
     gt.Status.GROUND_IMPACT),
    (lambda: _case(ROCKET, rail_length=1.0e4), {"vehicle.thrust": 40.0e3,
                                                "launch.gamma_deg": 84.0,
                                                "launch.rail_length": 1.0e4},
     gt.Status.BURNOUT),
    (lambda: _round(gt.case_from_dict(ROCKET)),
     {"launch.rail_length": 12.0, "launch.gamma_deg": 84.0,
      "environment.rotation_rate": OMEGA}, gt.Status.BURNOUT),
    (lambda: _round(gt.case_from_dict(RISER)),
     {"launch.kick_speed": 30.0, "launch.kick_deg": 3.0, "environment.mu": 3.986004418e14,
      "vehicle.thrust": 4.0e5}, gt.Status.BURNOUT),
], ids=["release-speed", "translations", "tower-air", "kick-time", "two-stages-and-a-coast",
        "ground", "rail-never-left", "round-rail", "round-kick"])
def test_second_derivatives_of_liftoffs(make, keys, status, method):
    _check(make(), keys, status, method=method)


def test_the_command_on_the_shipped_two_stage_example(capsys):
    """examples/two_stage.toml (a rise to a kick, two stages and a coast) at --order 2."""
    path = "examples/two_stage.toml"
    keys = ["launch.kick_deg", "stage.2.thrust"]
    args = ["sensitivity", path, "--wrt", keys[0], "--wrt", keys[1], "--order", "2"]
    assert main(args + ["--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    case = gt.load_case(path)
    res = gt.sensitivity(case, keys, order=2)
    assert doc["hessian"]["z"][keys[0]][keys[1]] == res.d2("z", keys[0], keys[1])
    first = gt.sensitivity(case, keys).jacobian
    assert np.all(np.abs(res.jacobian - first) <= 1e-9 * np.abs(first) + 1e-12)
    assert main(args) == 0
    assert "second derivatives" in capsys.readouterr().out


@pytest.mark.parametrize("case, keys, events", [
    (gt.case_from_dict(ROCKET), ["vehicle.cd", "launch.rail_length"], ()),
    (_two_stages(), ["launch.kick_speed", "stage.2.thrust"],
     (gt.Event(kind="apogee", terminal=False), gt.Event(kind="altitude", value=200.0))),
    (_low(), ["launch.gamma_deg", "vehicle.thrust"], ()),
], ids=["rail", "two-stages-events", "ground"])
def test_the_numeric_reference_and_method_iii_agree_on_liftoffs(case, keys, events):
    """The two methods' second derivatives of a lift-off, each computed its own way (DOP853
    on the second-order variational equations piece by piece, the series kernels), to 1e-8
    of each quantity's largest entry; the located events the same."""
    a = gt.sensitivity(case, keys, order=2, events=events)
    b = gt.sensitivity(case, keys, order=2, events=events, method="numeric")
    assert a.status is b.status and [e[0] for e in a.events] == [e[0] for e in b.events]
    scale = np.abs(a.hessian).max(axis=(1, 2), keepdims=True) + 1e-300
    assert np.all(np.abs(b.hessian - a.hessian) <= 1e-8 * scale)
    assert np.max(np.abs(b.hessian - a.hessian) / scale) > 0.0  # (two computations)
