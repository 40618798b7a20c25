"""gt.sensitivity (method III) in the 1976 standard atmosphere and with thrust against ambient
pressure (``exit_area``; the keys ``vehicle.exit_area``, ``stage.K.exit_area``,
``environment.p0``), against truth that shares nothing with gravturn: central differences,
Richardson-extrapolated, of the end state of tests/atmos_truth.py (its own us76, the
exponential atmosphere's pressure, the thrust ``T - p(z) Ae``, staging, a Cartesian inertial
integration on the round earth, DOP853 at rtol 1e-13 stopped at every layer boundary; read
from the raw case dict), within 1e-7 relative with a floor of 1e-9 of each row's scale (the
largest ``|dq/dk| |k|`` over the keys, per unit of this key: the keys on one footing whatever
their units, as tests/test_sensitivity_orbit.py); and the refusals that remain.

The differences are taken with relative steps h, h/2 and h/4 (two Richardson levels: an error
of order h^6), h = 5e-3 of the key's value (:data:`REL_H`: the steep launches' path angle,
whose truncation error is larger, and the flight above 86 km, whose exit area acts so little
that the integration's noise needs the longer step); each case's layer crossings are checked
to lie well away from its arcs' ends (:func:`_assert_separated`), so that no step of a
difference reorders a crossing and a staging (the end state is smooth in the keys only while
their order holds).  Measured: every derivative within 0.19 of its allowance; those above
1e-3 of their row's scale within 1e-7 relative of the truth's (most within 1e-8).
"""

from __future__ import annotations

import copy
import functools
import json
from typing import Any

import numpy as np
import pytest

import atmos_truth as at
import gravturn as gt
from gravturn.caseio import case_from_dict
from gravturn.errors import InputError
from refusals import assert_refused

OMEGA = 7.2921159e-5
PAPER = dict(m0=777000.0, thrust=15550000.0, mass_flow=2029.0, propellant_mass=284100.0,
             area=37.6, cd=0.15, cl=0.1, alpha_deg=2.0, exit_area=4.0)
STAGE1 = dict(m0=1.2e5, thrust=2.2e6, mass_flow=600.0, propellant_mass=6.6e4, area=4.9, cd=0.3,
              jettison_mass=8.0e3, coast_time=5.0, exit_area=1.2)
STAGE2 = dict(thrust=4.0e5, mass_flow=130.0, propellant_mass=2.6e4, area=4.9, cd=0.3,
              alpha_deg=1.0, cl=0.1, exit_area=2.0)
SOUNDER = dict(m0=1.0e4, thrust=3.0e4, mass_flow=10.0, propellant_mass=1.5e3, area=1.0, cd=0.4,
               cl=0.05, alpha_deg=-1.0)
US76 = {"atmosphere": "us76"}
TURNING = {"earth": "round", "rotation_rate": OMEGA, "atmosphere": "us76"}
REGULAR = {"speed": 50.0, "gamma_deg": 80.0}

#: The cases, raw case dicts (the TOML layout), every value the keys move written out.
CASES: dict[str, dict[str, Any]] = {
    # the paper's vehicle with a nozzle: five boundaries crossed, burn-out at 59 km
    "flat": {"environment": dict(US76, g=9.80665), "launch": dict(REGULAR),
             "vehicle": dict(PAPER)},
    "round": {"environment": dict(TURNING), "launch": dict(REGULAR), "vehicle": dict(PAPER)},
    "exponential": {"environment": {"g": 9.81, "rho0": 1.225, "scale_height": 2.6e4,
                                    "p0": 9.5e4},
                    "launch": dict(REGULAR), "vehicle": dict(PAPER, exit_area=6.0)},
    "exponential, two stages": {
        "environment": {"earth": "round", "rotation_rate": OMEGA, "rho0": 1.2,
                        "scale_height": 7500.0, "p0": 9.0e4},
        "launch": {"speed": 60.0, "gamma_deg": 86.0}, "stage": [dict(STAGE1), dict(STAGE2)]},
    # two stages and a coast at 55 km; seven boundaries, burn-out at 161 km
    "two stages": {"environment": dict(TURNING), "launch": {"speed": 60.0, "gamma_deg": 86.0},
                   "stage": [dict(STAGE1), dict(STAGE2)]},
    # the two stages from a vertical rise and a pitch-over kick (the orbital preset's launch)
    "kick": {"environment": dict(TURNING), "launch": {"kick_speed": 60.0, "kick_deg": 2.5},
             "stage": [dict(STAGE1), dict(STAGE2)]},
    # up through 51 and 71 km and back down through both, a westward earth
    "lofted": {"environment": {"earth": "round", "rotation_rate": -OMEGA, **US76},
               "launch": {"z0": 4.0e4, "speed": 800.0, "gamma_deg": 45.0},
               "vehicle": dict(SOUNDER, exit_area=0.5)},
    # from 60 km up through 71 and 86 km (the continuation above) and back through 86 km
    "above 86 km": {"environment": dict(US76, g=9.7),
                    "launch": {"z0": 6.0e4, "speed": 1500.0, "gamma_deg": 30.0},
                    "vehicle": dict(SOUNDER, exit_area=0.3, alpha_deg=0.0,
                                    propellant_mass=1.4e3)},
}

FLAT_ROWS = ("t", "x", "z", "speed", "gamma_deg")
ROUND_ROWS = FLAT_ROWS + ("speed_inertial", "apoapsis_alt", "periapsis_alt")
#: The relative step h of the differences where 5e-3 is not the best: by key, and by case.
REL_H = {"launch.gamma_deg": 3e-3, "above 86 km": 1e-2}


def _case(d: dict) -> gt.Case:
    return case_from_dict(copy.deepcopy(d))


def _where(d: dict, key: str) -> tuple[dict, str]:
    """The table of the raw case dict ``d`` that holds ``key``, and the name in it."""
    section, _, name = key.rpartition(".")
    if section.startswith("stage."):
        return d["stage"][int(section.split(".")[1]) - 1], name
    return d[section], name


def _with(d: dict, key: str, value: float) -> dict:
    out = copy.deepcopy(d)
    table, name = _where(out, key)
    table[name] = value
    return out


@functools.lru_cache(maxsize=None)
def _truth(text: str, level: float | None = None) -> dict[str, float]:
    """The truth's end (its burn-out), or where it first rises through the altitude
    ``level``, of the case dict in the JSON ``text``."""
    d = json.loads(text)
    if level is None:
        return at.burnout(d)
    earth = at.earth_of(d)
    air = at.Air.of(d.get("environment", {}), d.get("launch", {}).get("z0", 0.0))

    def rising(t, y, k):
        return earth.altitude(y) - level
    rising.terminal, rising.direction = True, 1
    arcs = at.arcs_of(d)
    t, y = at.start(d, earth, air, arcs[0])
    for arc in arcs:
        t, y, hit = at.fly_pieces(earth.rhs(air, arc), t, y, arc.t_end, air, earth.altitude,
                                  rising)
        if hit:
            return earth.report(t, y)
    raise AssertionError(f"the truth's flight does not rise through {level}")


def _truth_jacobian(name: str, keys, rows, level: float | None = None) -> np.ndarray:
    """``d(row)/d(key)`` of the truth for case ``name``: central differences at the steps
    ``h, h/2, h/4`` (module docstring), Richardson-extrapolated twice."""
    d = CASES[name]
    J = np.zeros((len(rows), len(keys)))
    for j, key in enumerate(keys):
        table, field = _where(d, key)
        v = table[field]

        def D(h):
            up = _truth(json.dumps(_with(d, key, v + h)), level)
            dn = _truth(json.dumps(_with(d, key, v - h)), level)
            return np.array([(up[q] - dn[q]) / (2.0 * h) for q in rows])
        h = REL_H.get(key, REL_H.get(name, 5e-3)) * abs(v)
        T = [D(h), D(h / 2.0), D(h / 4.0)]
        for m in (1, 2):
            T = [(4.0 ** m * T[i + 1] - T[i]) / (4.0 ** m - 1.0) for i in range(len(T) - 1)]
        J[:, j] = T[0]
    return J


def _assert_close(got: np.ndarray, want: np.ndarray, values, rel: float = 1e-7) -> float:
    """Each derivative within ``rel`` of the truth's, with a floor of 1e-9 of its row's scale
    (module docstring); returns the worst ratio of error to allowance."""
    v = np.abs(np.asarray(values, dtype=float))
    floor = 1e-9 * np.abs(want * v).max(axis=1, keepdims=True) / v
    err, allowed = np.abs(got - want), rel * np.abs(want) + floor
    assert np.all(err <= allowed), err / np.where(allowed > 0.0, allowed, 1.0)
    return float(np.max(err / np.where(allowed > 0.0, allowed, 1.0)))


def _assert_separated(d: dict, margin: float = 2.0) -> None:
    """Every layer crossing of the truth's flight is ``margin`` seconds or more from every
    arc's end (module docstring), and the flight crosses some."""
    log: list = []
    at.burnout(d, log)
    ends = [a.t_end for a in at.arcs_of(d)]
    assert log and min(abs(t - e) for t, _, _ in log for e in ends) >= margin, (log, ends)


def _check(name: str, keys, level: float | None = None) -> gt.SensitivityResult:
    """The end's derivatives (and those at the rise through ``level``) of case ``name`` by
    gt.sensitivity against the truth's."""
    d = CASES[name]
    rows = ROUND_ROWS if d["environment"].get("earth") == "round" else FLAT_ROWS
    values = [_where(d, k)[0][_where(d, k)[1]] for k in keys]
    events = [gt.Event(kind="altitude", value=level)] if level is not None else []
    res = gt.sensitivity(_case(d), list(keys), events=events)
    want = _truth(json.dumps(d))
    for q in rows[1:]:
        assert res.value(q) == pytest.approx(want[q], rel=1e-9, abs=1e-6), q
    got = np.array([[res.d(q, k) for k in keys] for q in rows])
    _assert_close(got, _truth_jacobian(name, keys, rows), values)
    if level is not None:  # (the altitude is the event's: its derivatives zero)
        ev, rows = f"altitude={level:g}", tuple(q for q in rows if q != "z")
        for k, v in zip(keys, values):
            assert abs(res.event_d(ev, "z", k) * v) <= 1e-9 * level, k
        got = np.array([[res.event_d(ev, q, k) for k in keys] for q in rows])
        _assert_close(got, _truth_jacobian(name, keys, rows, level), values)
    return res


ONE_STAGE_KEYS = ("vehicle.thrust", "vehicle.exit_area", "vehicle.cd", "launch.gamma_deg",
                  "launch.speed", "vehicle.mass_flow")


def test_one_stage_on_a_flat_earth():
    _assert_separated(CASES["flat"])
    _check("flat", ONE_STAGE_KEYS)


@pytest.mark.parametrize("keys,level", [
    (("vehicle.exit_area", "vehicle.thrust", "vehicle.area"), 3.0e4),
    (ONE_STAGE_KEYS + ("vehicle.area", "vehicle.m0"), 3.0e4),
])
def test_one_stage_on_a_round_rotating_earth_and_at_an_event(keys, level):
    """The end and the rise through 30 km (in the third layer)."""
    _assert_separated(CASES["round"])
    _check("round", keys, level)


@pytest.mark.parametrize("name,keys", [
    ("exponential", ("vehicle.exit_area", "environment.p0", "vehicle.thrust")),
    ("exponential, two stages", ("stage.1.exit_area", "stage.2.exit_area", "environment.p0",
                                 "stage.1.coast_time", "environment.rho0")),
])
def test_the_exponential_atmosphere_with_an_exit_area(name, keys):
    """The loss ``exit_area p0 rho/rho0``: the exit area moves it by p0, p0 by the exit area
    (of each stage that burns; none on a coast)."""
    _check(name, keys)


@pytest.mark.parametrize("keys", [
    ("stage.1.exit_area", "stage.2.exit_area", "stage.2.thrust", "stage.1.coast_time"),
    ("stage.1.thrust", "stage.2.cd", "stage.1.jettison_mass", "environment.rotation_rate",
     "launch.gamma_deg"),
])
def test_two_stages_with_a_coast_and_different_exit_areas(keys):
    """Each stage's exit area acts on its own burn only (none on the coast between)."""
    _assert_separated(CASES["two stages"])
    _check("two stages", keys)


@pytest.mark.parametrize("keys", [
    ("launch.kick_deg", "launch.kick_speed", "stage.1.exit_area", "stage.2.thrust"),
])
def test_a_vertical_rise_and_kick_in_the_standard_atmosphere(keys):
    """The rise's right-hand side and the free flight's after the kick in their own layers."""
    _assert_separated(CASES["kick"])
    _check("kick", keys)


@pytest.mark.parametrize("name,keys", [
    ("lofted", ("vehicle.exit_area", "vehicle.thrust", "launch.gamma_deg", "vehicle.cd")),
    ("above 86 km", ("vehicle.thrust", "vehicle.exit_area", "launch.z0", "launch.speed")),
])
def test_a_flight_through_several_boundaries_up_and_down(name, keys):
    """Boundaries crossed rising and falling (and the continuation above 86 km): the tangents
    pass each unchanged, the density being continuous there."""
    _assert_separated(CASES[name])
    _check(name, keys)


# --- refusals ---------------------------------------------------------------------------------

def test_the_numeric_reference_takes_the_kick_in_the_new_air_to_second_order():
    """(The numeric reference differentiates the new air since, a column per key:
    tests/test_sensitivity_numeric_us76.py; it refused it, naming environment.atmosphere or
    the exit_area; its second derivatives after a lift-off were refused, naming the order:
    taken since, checked against atmos_truth in tests/test_sensitivity_second_us76.py.)  The
    kick of this file, a round earth, by both methods' second derivatives: within 1e-8 of
    each quantity's largest entry."""
    case = _case(copy.deepcopy(CASES["kick"]))
    keys = ["launch.kick_speed", "stage.2.thrust"]
    iii = gt.sensitivity(case, keys, order=2)
    num = gt.sensitivity(case, keys, method="numeric", order=2)
    scale = np.abs(iii.hessian).max(axis=(1, 2), keepdims=True) + 1e-300
    assert np.all(np.abs(num.hessian - iii.hessian) <= 1e-8 * scale)


def test_a_stage_exit_area_is_differentiated_by_the_numeric_reference():
    # (it was refused, naming stage.2.exit_area: the numeric reference takes it since)
    d = copy.deepcopy(CASES["two stages"])
    d["environment"] = {"earth": "round", "rotation_rate": OMEGA}
    d["stage"][0]["exit_area"] = 0.0
    res = gt.sensitivity(_case(d), "stage.2.exit_area", method="numeric")
    assert res.d("z", "stage.2.exit_area") < 0.0  # (less thrust, a lower flight)


# (second derivatives in the new air: the exponential atmosphere with an exit area,
# test_sensitivity_second_air.py; the standard atmosphere, test_sensitivity_second_us76.py)


def _no_nozzle(name: str) -> dict:
    d = copy.deepcopy(CASES[name])
    for table in d.get("stage", [d.get("vehicle")]):
        table["exit_area"] = 0.0
    return d


@pytest.mark.parametrize("d,key,phrase", [
    (CASES["flat"], "environment.rho0", "exponential atmosphere's"),
    (CASES["flat"], "environment.scale_height", "exponential atmosphere's"),
    (CASES["flat"], "environment.p0", "exponential atmosphere's"),
    (CASES["two stages"], "environment.rho0", "exponential atmosphere's"),
    (_no_nozzle("exponential"), "environment.p0", "with an exit_area"),
    (_no_nozzle("flat"), "vehicle.exit_area", "exit_area = 0"),
    (_no_nozzle("exponential"), "stage.1.exit_area", "exit_area = 0"),
    (_no_nozzle("two stages"), "stage.2.exit_area", "stage 2 has exit_area = 0"),
])
def test_keys_the_air_has_not_are_refused(d, key, phrase):
    """A key the case's air has not (the standard atmosphere fixes rho0, scale_height and the
    pressure), or an exit area (or p0) where no loss term flies: a one-line error naming the
    key."""
    with pytest.raises(InputError) as e:
        gt.sensitivity(_case(d), key)
    text = str(e.value)
    assert e.value.field == "wrt" and key in text and phrase in text and "\n" not in text, text


def test_the_other_stage_keeps_its_exit_area_key():
    """A nozzle on one stage only: that stage's exit area is a key, the other's is refused."""
    d = copy.deepcopy(CASES["two stages"])
    d["stage"][1]["exit_area"] = 0.0
    case = _case(d)
    res = gt.sensitivity(case, ["stage.1.exit_area"])
    assert res.d("z", "stage.1.exit_area") < 0.0  # (less thrust, a lower flight)
    with pytest.raises(InputError):
        gt.sensitivity(case, ["stage.2.exit_area"])


def test_the_scope_check_takes_the_new_air():
    """check_case (the two-point solver's scope) takes us76 and exit areas by method III."""
    from gravturn.sensitivities import check_case
    for name in ("flat", "exponential", "two stages"):
        assert check_case(_case(CASES[name]), "III") == "III"
