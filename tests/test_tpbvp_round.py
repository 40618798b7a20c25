"""The two-point problem on a round, rotating earth (issue 17): the orbit targets, the shooting
pairing III, circular orbits (three conditions), and their refusals.  Every solution is checked
by re-flying the solved free values with gravturn's numeric reference (DOP853 at tol 1e-13):
the targets are met by a flight of the other integrator -- the same equations of motion, which
tests/test_round_earth.py and tests/test_atmosphere_reference.py check against integrations
written independently; not an independent truth of its own."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

import gravturn as gt
from gravturn.cli import main
from gravturn.errors import InputError
from gravturn.tpbvp import TPBVPStatus, physical_bound

OMEGA = 7.2921159e-5
FAST = dict(tol=1e-10, points=41)   # the ascending map where its accuracy does not matter


def _orbital(kick_deg: float = 3.0, propellant2: float = 1.8e4, **env) -> gt.Case:
    """A two-stage launcher (like tests/test_round_earth.py's, with a stronger upper stage)
    on a round earth turning eastwards, from a vertical rise with a pitch-over kick."""
    s1 = gt.Stage(vehicle=gt.Vehicle(m0=1.2e5, thrust=1.8e6, mass_flow=600.0,
                                     propellant_mass=9.0e4, area=4.9, cd=0.3),
                  jettison_mass=8.0e3, coast_time=5.0)
    s2 = gt.Stage(vehicle=gt.Vehicle(m0=2.2e4, thrust=3.0e5, mass_flow=90.0,
                                     propellant_mass=propellant2, area=4.9, cd=0.3, cl=0.1))
    environment = gt.Environment(rho0=1.225, scale_height=8.4e3,
                                 **(env or dict(earth="round", rotation_rate=OMEGA)))
    return gt.Case(environment=environment, stages=(s1, s2),
                   launch=gt.Launch(kick_speed=60.0, kick_deg=kick_deg))


def _reflown(case: gt.Case, sol):
    """The burn-out state of a solution's free values, set on ``case`` here, flown again by
    the numerical integrator (tol 1e-13): independent of the series, the shooting and the
    matching."""
    c = case
    if "kick_deg" in sol.free:
        c = c.replace(launch=dataclasses.replace(c.launch, kick_deg=sol.free["kick_deg"]))
    if "alpha_deg" in sol.free:
        c = c.replace(stages=tuple(dataclasses.replace(
            st, vehicle=dataclasses.replace(st.vehicle, alpha_deg=sol.free["alpha_deg"]))
            for st in c.stages))
    return gt.simulate(c, "numeric", tol=1e-13, t_end=sol.free.get("cutoff")).end


def test_a_single_orbit_target_is_met_by_the_reflown_flight():
    case = _orbital()
    for target, attr, tol in (("vi1=7800", "speed_inertial", 1e-3),
                              ("gammai1=5.5", "gamma_inertial_deg", 1e-7),
                              ("apoapsis1=400000", "apoapsis_alt", 1.0)):
        res = gt.solve(case, target, "cutoff=300:345", **FAST)
        assert res.status is TPBVPStatus.SOLVED and res.pairing == "III", res.message
        value = float(target.split("=")[1])
        for sol in res.solutions:
            assert sol.t2 is None and sol.pairing == "III" and sol.reference_free
            assert abs(getattr(_reflown(case, sol), attr) - value) <= tol


def test_ground_and_inertial_targets_together():
    case = _orbital()
    res = gt.solve(case, ["z1=150000", "gammai1=2"], ["kick_deg=3.0:3.5", "cutoff=320:355"],
                   **FAST)
    assert res.status is TPBVPStatus.SOLVED, res.message
    for sol in res.solutions:
        b = _reflown(case, sol)
        assert abs(b.z - 150000.0) <= 1.0 and abs(b.gamma_inertial_deg - 2.0) <= 1e-7


def test_an_elliptical_orbit_over_kick_and_cutoff():
    case = _orbital()
    res = gt.solve(case, ["periapsis1=100000", "apoapsis1=600000"],
                   ["kick_deg=3.2:3.5", "cutoff=330:345"], **FAST)
    assert res.status is TPBVPStatus.SOLVED and len(res.solutions) == 2, res.message
    for sol in res.solutions:
        b = _reflown(case, sol)
        assert abs(b.periapsis_alt - 1e5) <= 1.0 and abs(b.apoapsis_alt - 6e5) <= 1.0
        assert sol.burnout.periapsis_alt == pytest.approx(1e5, abs=1.0)


def test_a_circular_orbit_with_three_free_parameters():
    case = _orbital()
    res = gt.solve(case, ["periapsis1=120000", "apoapsis1=120000"],
                   ["kick_deg=2:2.5", "cutoff=325:340", "alpha_deg=-1:0"], **FAST)
    assert res.status is TPBVPStatus.SOLVED, res.message
    assert [t.quantity for t in res.targets] == ["periapsis1", "apoapsis1"]
    for sol in res.solutions:
        b = _reflown(case, sol)
        assert abs(b.periapsis_alt - 1.2e5) <= 1.0 and abs(b.apoapsis_alt - 1.2e5) <= 1.0
        assert abs(b.gamma_inertial_deg) <= 1e-6
        assert b.speed_inertial == pytest.approx(math.sqrt(3.986004418e14 / 6.498137e6),
                                                 abs=1e-3)


def test_a_circular_orbit_with_two_free_parameters_is_honestly_not_found():
    """A circular orbit at a given altitude is three conditions: two free parameters meet one
    only at isolated altitudes, and 120 km is not one of this vehicle's (the closest orbit
    found is named).  (The least-squares search's SOLVED branch, for an altitude that is
    one, is not exercised by a test.)"""
    case = _orbital()
    res = gt.solve(case, ["periapsis1=120000", "apoapsis1=120000"],
                   ["kick_deg=3.2:3.6", "cutoff=325:345"], **FAST)
    assert res.status is TPBVPStatus.NOT_FOUND
    m = res.message
    assert "three conditions" in m and "closest orbit" in m and "third free parameter" in m
    assert "periapsis" in m and "apoapsis" in m and "kick_deg =" in m and "cutoff =" in m
    assert not res.solutions


def test_a_target_beyond_reach_is_infeasible_over_a_complete_scan():
    res = gt.solve(_orbital(), "vi1=20000", "cutoff=300:345", **FAST)
    assert res.status is TPBVPStatus.INFEASIBLE and "exceeds the maximum" in res.message
    assert res.bound is None and not res.solutions


def test_escape_orbits_are_not_admissible_and_counted():
    case = _orbital(propellant2=2.0e4)
    env = gt.envelope(case, "cutoff=340:377", "apoapsis1", points=21, tol=1e-10)
    assert np.isnan(env.q).any() and math.isfinite(env.max)
    assert any("escape orbit" in n for n in env.notes)
    res = gt.solve(case, "apoapsis1=1e7", "cutoff=340:377", tol=1e-10, points=21)
    assert res.status is TPBVPStatus.SOLVED
    assert any("escape orbit" in n for n in res.notes)
    assert abs(_reflown(case, res.solutions[0]).apoapsis_alt - 1e7) <= 1.0


def test_no_physical_bound_on_a_round_earth():
    case = _orbital()
    for q in ("x1", "z1", "u1", "v1", "apoapsis1", "vi1"):
        assert physical_bound(case, q) is None


@pytest.mark.parametrize("target,free,field,text", [
    (["periapsis1=120000", "apoapsis1=120000"], ["cutoff=300:345"], "targets/free",
     "a circular orbit"),
    (["periapsis1=120000", "apoapsis1=120000", "z1=120000"],
     ["cutoff=300:345", "kick_deg=2:4", "alpha_deg=-1:1"], "target z1", "besides a circular"),
    (["periapsis1=300000", "apoapsis1=200000"], ["cutoff=300:345", "kick_deg=2:4"],
     "target periapsis1", "periapsis1 <= apoapsis1"),
])
def test_round_earth_problems_refused(target, free, field, text):
    with pytest.raises(InputError) as ei:
        gt.solve(_orbital(), target, free, **FAST)
    assert ei.value.field == field and text in str(ei.value)


def test_a_matching_pairing_is_refused_on_a_round_earth():
    with pytest.raises(InputError) as ei:
        gt.solve(_orbital(), "vi1=7800", "cutoff=300:345", pair="III+II")
    assert ei.value.field == "pair" and '"III"' in str(ei.value)


@pytest.mark.parametrize("q", ["vi1", "gammai1", "apoapsis1", "periapsis1"])
def test_orbit_targets_refused_on_a_flat_earth(q):
    case = gt.preset("paper-regular")
    with pytest.raises(InputError) as ei:
        gt.solve(case, f"{q}=10", "launch_angle=76:89")
    assert ei.value.field == f"target {q}" and 'environment.earth = "round"' in str(ei.value)
    with pytest.raises(InputError) as ei:
        gt.envelope(case, "launch_angle=76:89", q)
    assert ei.value.field == "quantity" and 'environment.earth = "round"' in str(ei.value)


def test_the_shooting_pairing_on_a_flat_earth_agrees_with_the_matching():
    case = gt.preset("paper-regular")
    matched = gt.solve(case, "u1=2000", "launch_angle=76:89", points=41)
    shot = gt.solve(case, "u1=2000", "launch_angle=76:89", pair="III", points=41)
    assert matched.pairing == "III+II" and shot.pairing == "III"
    assert len(shot.solutions) == len(matched.solutions) >= 1
    for a, b in zip(shot.solutions, matched.solutions):
        assert a.t2 is None and b.t2 is not None
        assert a.free["launch_angle"] == pytest.approx(b.free["launch_angle"], abs=1e-8)


def test_rerun_of_a_round_earth_solve():
    case = _orbital()
    res = gt.solve(case, ["periapsis1=100000", "apoapsis1=600000"],
                   ["kick_deg=3.2:3.5", "cutoff=330:345"], **FAST)
    doc = json.loads(json.dumps(res.to_dict()))
    assert doc["settings"]["pair"] == "III" and doc["pairing"] == "III"
    again = gt.rerun(doc)
    assert again.pairing == "III" and len(again.solutions) == len(res.solutions)
    for a, b in zip(again.solutions, res.solutions):
        for k, v in b.free.items():
            assert a.free[k] == pytest.approx(v, rel=1e-12, abs=1e-12)


def test_cli_solve_on_a_round_earth(tmp_path, capsys):
    from gravturn.caseio import dumps_toml
    p = tmp_path / "orbital.toml"
    p.write_text(dumps_toml(_orbital()))
    code = main(["solve", str(p), "--target", "vi1=7800", "--free", "cutoff=300:345",
                 "--tol", "1e-10", "--points", "41"])
    out = capsys.readouterr().out
    assert code == 0 and "pairing III" in out and "no matching" in out
    assert "apoapsis altitude" in out
    code = main(["solve", str(p), "--target", "vi1=7800", "--free", "cutoff=300:345",
                 "--pair", "III+II"])
    assert code != 0 and "pair" in capsys.readouterr().err


def test_a_flat_earth_default_is_still_iii_ii():
    res = gt.solve(dataclasses.replace(gt.preset("paper-regular")), "u1=2000",
                   "launch_angle=76:89", points=41, check=False)
    assert res.pairing == "III+II" and res.to_dict()["settings"]["pair"] == "III+II"
