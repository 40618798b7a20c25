"""The derivatives of the round-earth orbit quantities (speed_inertial, gamma_inertial_deg,
apoapsis_alt, periapsis_alt, energy) in gt.sensitivity, at the end and at events, one stage
and two with a coast: against Richardson-extrapolated central differences of the independent
integration of test_round_earth.py (Cartesian inertial coordinates, DOP853 at rtol 1e-13),
whose orbit comes from its own end state by the formulas written there (the energy
``V.V/2 - mu/r``, the apsides ``a (1 -+ e)`` from the eccentricity vector, the inertial path
angle from the inertial velocity); the escape orbit's rule (inf, nan, a warning), the
circular orbit's, the command's table and JSON, and the linear covariance of the periapsis."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import gravturn as gt
from gravturn.cli import main
from gravturn.sensitivities.orbit_rows import orbit_partials, orbit_warnings
from test_round_earth import OMEGA, ROTATING, _truth, _two_stage, truth_jacobian
from test_sensitivity_round import _case

ORBIT = ("speed_inertial", "gamma_inertial_deg", "apoapsis_alt", "periapsis_alt", "energy")
UNITS = {"speed_inertial": "m/s", "gamma_inertial_deg": "deg", "apoapsis_alt": "m",
         "periapsis_alt": "m", "energy": "J/kg"}
MU, RADIUS = 3.986004418e14, 6.378137e6


#: The relative steps of the differences where 1e-4 is not the best: the steep launch's angle
#: (a fourth-order truncation error of 3e-7 at 1e-4), the coast time (the integration's noise)
REL_H = {"launch.gamma_deg": 3e-5, "stage.1.coast_time": 1e-3}


def _truth_jacobian(case: gt.Case, keys, values, quantities=ORBIT, altitude=None
                    ) -> np.ndarray:
    """:func:`test_round_earth.truth_jacobian` with this file's steps (:data:`REL_H`)."""
    return truth_jacobian(case, keys, values, quantities, steps=REL_H, altitude=altitude)


def _assert_close(got: np.ndarray, want: np.ndarray, values, rel: float = 1e-7) -> None:
    """Each derivative within ``rel`` of the truth's, with a floor of 1e-9 of its row's scale:
    the largest change of the quantity per relative change of a key (``|dq/dk| |k|``, the keys
    on one footing whatever their units), per unit of this key."""
    v = np.abs(np.asarray(values, dtype=float))
    floor = 1e-9 * np.abs(want * v).max(axis=1, keepdims=True) / v
    err = np.abs(got - want)
    assert np.all(err <= rel * np.abs(want) + floor), err / (np.abs(want) + 1e-300)


def _assert_values(values: dict, want: dict, quantities=ORBIT) -> None:
    for q in quantities:
        assert values[q] == pytest.approx(want[q], rel=1e-9, abs=1e-6), q


def _check(case, keys, values, level):
    """The orbit rows at the end and at the recorded rise through ``level`` against the
    truth."""
    res = gt.sensitivity(case, list(keys), events=[gt.Event(kind="altitude", value=level)])
    assert res.quantities[-5:] == ORBIT and len(res.quantities) == 13
    _assert_values({q: res.value(q) for q in ORBIT}, _truth(case))
    got = np.array([[res.d(q, k) for k in keys] for q in ORBIT])
    _assert_close(got, _truth_jacobian(case, keys, values), values)
    name = f"altitude={level:g}"
    _assert_values({q: res.event_value(name, q) for q in ORBIT}, _truth(case, level))
    got = np.array([[res.event_d(name, q, k) for k in keys] for q in ORBIT + ("t",)])
    _assert_close(got, _truth_jacobian(case, keys, values, ORBIT + ("t",), altitude=level),
                  values)
    assert res.warnings == ()
    return res


@pytest.mark.parametrize("keys,values", [
    (("vehicle.thrust", "launch.gamma_deg", "environment.rotation_rate"),
     (1.555e7, 80.0, OMEGA)),
    pytest.param(("environment.mu", "environment.radius", "vehicle.mass_flow", "launch.speed",
                  "vehicle.cd"), (MU, RADIUS, 2029.0, 50.0, 0.15), marks=pytest.mark.slow),
])
def test_one_stage_orbit_derivatives_equal_differences_of_an_independent_integration(keys,
                                                                                    values):
    _check(_case(), keys, values, 3.0e4)


def test_the_earth_keys_enter_the_orbit_formulas_directly():
    """mu and the radius move the orbit through the formulas as well as through the flight:
    against the independent integration's differences."""
    case = _case()
    keys, values = ("environment.mu", "environment.radius"), (MU, RADIUS)
    res = gt.sensitivity(case, list(keys))
    got = np.array([[res.d(q, k) for k in keys] for q in ORBIT])
    _assert_close(got, _truth_jacobian(case, keys, values), values)


@pytest.mark.parametrize("keys,values", [
    (("stage.2.thrust", "stage.1.coast_time", "environment.mu", "launch.gamma_deg"),
     (2.5e5, 5.0, MU, 88.0)),
    pytest.param(("stage.1.mass_flow", "stage.2.propellant_mass", "environment.radius",
                  "environment.rotation_rate", "launch.speed"),
                 (600.0, 1.6e4, RADIUS, OMEGA, 60.0), marks=pytest.mark.slow),
])
def test_two_stages_with_a_coast(keys, values):
    """The rows of a flight of several arcs, at the end and at an event on the second stage
    (the earth keys' direct derivatives taken from that arc)."""
    _check(_two_stage(**ROTATING), keys, values, 2.0e5)


def _escape() -> gt.Case:
    v = gt.Vehicle(m0=1e4, thrust=2.0e5, mass_flow=80.0, propellant_mass=4e3, area=1.0)
    return gt.Case(environment=gt.Environment(earth="round", rho0=0.0, rotation_rate=OMEGA),
                   stages=(gt.Stage(vehicle=v),),
                   launch=gt.Launch.from_speed(speed=10500.0, gamma_deg=30.0), name="escape")


def test_an_escape_orbit_has_no_apoapsis_derivative_and_says_so(tmp_path, capsys):
    """Energy >= 0: apoapsis_alt is inf and its derivatives nan by rule, with a warning in
    the result, its table and document (null in JSON) and on the command's stderr; the other
    rows (the hyperbola's periapsis, the energy) still against the truth."""
    case = _escape()
    keys, values = ("vehicle.thrust", "environment.mu"), (2.0e5, MU)
    res = gt.sensitivity(case, list(keys))
    truth = _truth(case)
    assert truth["energy"] > 0.0 and res.value("energy") > 0.0
    assert res.value("apoapsis_alt") == math.inf
    assert all(math.isnan(res.d("apoapsis_alt", k)) for k in keys)
    rest = [q for q in ORBIT if q != "apoapsis_alt"]
    assert np.isfinite(np.delete(res.jacobian, res.quantities.index("apoapsis_alt"), 0)).all()
    _assert_values({q: res.value(q) for q in rest}, truth, rest)
    got = np.array([[res.d(q, k) for k in keys] for q in rest])
    _assert_close(got, _truth_jacobian(case, keys, values, rest), values)
    (w,) = res.warnings
    assert "escapes" in w and "apoapsis_alt" in w and "nan" in w
    assert f"warning: {w}" in res.table() and "warning" not in res.table(warnings=False)
    path = tmp_path / "escape.toml"
    path.write_text(gt.dumps_toml(case))
    assert main(["sensitivity", str(path), "--wrt", "vehicle.thrust", "--json"]) == 0
    out, err = capsys.readouterr()
    d = json.loads(out)
    assert d["values"]["apoapsis_alt"] is None
    assert d["jacobian"]["apoapsis_alt"]["vehicle.thrust"] is None
    assert d["warnings"] == [w]
    assert f"gravturn: warning: {w}" in err


def test_a_circular_orbit_has_no_apsis_derivatives_by_rule():
    """At a state whose eccentricity is 0 (to rounding: 1 + 2 E p/mu <= 0, written here) the
    apsides swap and have no derivative: nan, and the warning says why; the energy's
    partials stay those of E = (u + om r)^2/2 + w^2/2 - mu/r, by hand."""
    for z in np.linspace(2.0e5, 4.0e5, 201):
        r = RADIUS + z
        ui = math.sqrt(MU / r)
        energy = 0.5 * ui * ui - MU / r
        if 1.0 + 2.0 * energy * (r * ui) ** 2 / MU / MU <= 0.0:
            break
    else:  # pragma: no cover
        pytest.skip("no state circular to rounding on the grid")
    _, P = orbit_partials((MU, RADIUS, 0.0), np.array([0.0, z, ui, 0.0]))
    assert np.isnan(P[2:]).all()
    # dE/dz = mu/r^2, dE/du = u_i, dE/dw = 0, dE/dmu = -1/r, dE/dR = mu/r^2, dE/dom = u_i r
    assert P[1] == pytest.approx([MU / r ** 2, ui, 0.0, -1.0 / r, MU / r ** 2, ui * r],
                                 rel=1e-12, abs=1e-15)
    nan = np.full(2, np.nan)
    (w,) = orbit_warnings("the end", {"energy": energy},
                          {"apoapsis_alt": nan, "periapsis_alt": nan})
    assert "circular" in w and "nan" in w
    assert orbit_warnings("the end", {"energy": -1.0}, {"apoapsis_alt": np.zeros(2),
                                                        "periapsis_alt": np.zeros(2)}) == []


def test_the_command_shows_the_orbit_rows_with_units(tmp_path, capsys):
    case = _case()
    path = tmp_path / "round.toml"
    path.write_text(gt.dumps_toml(case))
    assert main(["sensitivity", str(path), "--wrt", "vehicle.thrust"]) == 0
    out = capsys.readouterr().out
    rows = {line.split()[0]: line.split() for line in out.splitlines() if line.strip()}
    for q in ORBIT:
        assert rows[q][2] == UNITS[q], rows[q]
    assert main(["sensitivity", str(path), "--wrt", "vehicle.thrust", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["quantities"][-5:] == list(ORBIT) and "warnings" not in d
    assert {q: d["units"][q] for q in ORBIT} == UNITS
    want = _truth(case)
    _assert_values(d["values"], want)
    res = gt.rerun(d)
    assert res.d("apoapsis_alt", "vehicle.thrust") == d["jacobian"]["apoapsis_alt"][
        "vehicle.thrust"]


def test_the_flat_earth_keeps_its_eight_quantities():
    res = gt.sensitivity(gt.preset("paper-regular"), ["vehicle.thrust"],
                         events=[gt.Event(kind="altitude", value=3.0e4)])
    q = ("t", "x", "z", "u", "w", "speed", "gamma_deg", "mass")
    assert res.quantities == q and res.jacobian.shape == (8, 1)
    assert res.event_jacobians.shape == (1, 8, 1) and res.warnings == ()
    assert "warnings" not in res.to_dict() and "apoapsis" not in res.table()


def test_the_covariance_of_the_periapsis():
    """gt.covariance on a round earth carries the orbit quantities: the periapsis' standard
    deviation is |dz_p/dk| sigma of the independent truth's derivative."""
    case = _case()
    sigma = 0.05
    cv = gt.covariance(case, {"launch.gamma_deg": ("normal", 80.0, sigma)})
    assert cv.quantities == gt.sensitivity(case, "launch.gamma_deg").quantities
    i = cv.quantities.index("periapsis_alt")
    (dzp,), = _truth_jacobian(case, ["launch.gamma_deg"], [80.0], ("periapsis_alt",))
    assert cv.std[i] == pytest.approx(abs(dzp) * sigma, rel=1e-7)
    assert cv.mean[i] == pytest.approx(_truth(case)["periapsis_alt"], rel=1e-9)
    d = cv.to_dict()
    assert d["units"]["energy"] == "J/kg" and d["quantities"] == list(cv.quantities)
    assert np.isfinite(cv.nonlinearity).all() and cv.warnings == ()
    assert "periapsis_alt" in cv.table()


@pytest.mark.parametrize("state,earth", [
    ((2.5e5, 6800.0, 800.0), (MU, RADIUS, OMEGA)),
    ((8.0e4, 2200.0, 950.0), (MU, RADIUS, -OMEGA)),
    ((3.0e5, 9500.0, 6000.0), (MU, RADIUS, OMEGA)),  # a hyperbola: no apoapsis
])
def test_the_partials_are_the_chain_rule_of_docs_theory(state, earth):
    """The engine's partials of (u_i, E, z_p, z_a) equal the closed forms of docs/theory.md,
    written here by hand, for each unit direction of (z, u, w, mu, R, om)."""
    z, u, w = state
    mu, R, om = earth
    _, P = orbit_partials(earth, np.array([0.0, z, u, w]))
    r = R + z
    ui = u + om * r
    E = 0.5 * (ui * ui + w * w) - mu / r
    p = (r * ui) ** 2 / mu
    e = math.sqrt(1.0 + 2.0 * E * p / mu)
    for j, (dz, du, dw, dmu, dR, dom) in enumerate(np.eye(6)):
        dr = dz + dR
        dui = du + om * dr + r * dom
        dE = ui * dui + w * dw + mu / r ** 2 * dr - dmu / r
        dp = p * (2.0 * dr / r + 2.0 * dui / ui - dmu / mu)
        de = (E * dp + p * dE) / (mu * e) - E * p * dmu / (mu ** 2 * e)
        drp = dp / (1.0 + e) - p * de / (1.0 + e) ** 2
        dza = -dmu / E + mu * dE / E ** 2 - drp - dR if E < 0.0 else math.nan
        assert P[:, j] == pytest.approx([dui, dE, drp - dR, dza], rel=1e-12, abs=1e-300,
                                        nan_ok=True), j
