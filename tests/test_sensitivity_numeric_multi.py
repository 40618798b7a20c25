"""gt.sensitivity(method="numeric") on flights of several arcs (stages, coasts) and on a round,
rotating earth: each arc with its variational equations by DOP853, composed arc to arc by the
chain rule method III uses (gravturn.sensitivities.multiarc.compose_arcs).

Truth that shares none of its derivation:

- flat earth, several stages: the independent sympy variational integration of
  tests/test_sensitivity_stages.py (eq (1) written again in the case keys, absolute time, the
  saltation at every switching time, DOP853 at rtol 1e-13) -- three stages with two coasts, a
  ground impact in stage 2, a final coast;
- round, rotating earth, one stage and two with a coast: Richardson-extrapolated central
  differences of the Cartesian inertial integration of tests/test_round_earth.py (DOP853 at
  rtol 1e-13; none of the kernel's formulation or its variational equations);

and the cross-check of the two methods, numeric against method III, on the same cases (flat
and round, burn-out and the ground), each to 1e-7 relative with a floor of 1e-9 times the
derivative's scale (the quantity's size over the key's).  Then the refusals that still hold,
the saved document and the command.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import gravturn as gt
from gravturn.cli import main
from gravturn.errors import InputError
from gravturn.sensitivities.stage_keys import point_of
from test_round_earth import OMEGA, ROTATING, _two_stage, truth_jacobian
from test_sensitivity_round import _case as _round_one
from test_sensitivity_stages import STAGE_CASES, FALL, THREE, _misses, _scale, reference

TOL = 1e-12
MU, RADIUS = 3.986004418e14, 6.378137e6
ROUND_QUANTITIES = ("x", "z", "speed", "gamma_deg")  # the truth's (its report)


def _numeric(case: gt.Case, keys) -> gt.SensitivityResult:
    return gt.sensitivity(case, list(keys), method="numeric", tol=TOL)


# ---- the flat earth, several stages: the independent variational integration ---------------

@pytest.mark.parametrize("d, keys, ends", STAGE_CASES)
def test_numeric_on_stages_equals_the_independent_truth_and_method_iii(d, keys, ends):
    case = gt.case_from_dict(d)
    res = _numeric(case, keys)
    values, jac, hit = reference(d, keys)
    assert res.method == "numeric" and res.trajectory.method == "numeric"
    assert res.status is (gt.Status.GROUND_IMPACT if hit else gt.Status.BURNOUT)
    assert hit == (ends == "ground")
    assert np.allclose(res.values, values, rtol=1e-10, atol=1e-7)
    floor = 1e-9 * _scale(values, d, keys)
    assert _misses(res.jacobian, jac, floor, keys) == []
    iii = gt.sensitivity(case, list(keys), tol=TOL)
    assert _misses(res.jacobian, iii.jacobian, floor, keys) == []
    if hit:  # the ground holds at the moved end; the one event is the ground's
        assert np.all(np.abs(res.jacobian[2]) <= floor[2])
        assert [n for n, _ in res.events] == ["ground_impact"]
        assert np.array_equal(res.event_jacobians[0], res.jacobian)
    elif ends == "coast":  # the coast's length moves the end time one for one
        assert res.d("t", "stage.1.coast_time") == pytest.approx(1.0, abs=1e-12)
        assert res.d("mass", "stage.1.jettison_mass") == pytest.approx(-1.0, abs=1e-12)
    else:  # the last stage burns out at m1: only the stages' masses move it
        assert res.d("mass", "stage.3.propellant_mass") == pytest.approx(-1.0, abs=1e-12)


# ---- the round, rotating earth: differences of the independent inertial integration --------


def _scale_of(res: gt.SensitivityResult, values) -> np.ndarray:
    """The natural size of each derivative of ``res``: its quantity's size (at least one unit)
    over its key's ``values`` (none zero; the rotation rate's 7e-5 rad/s as it is)."""
    key = np.abs(np.asarray(values, dtype=float))
    assert np.all(key > 0.0)
    return np.maximum(np.abs(res.values), 1.0)[:, None] / key[None, :]


def _off(got: np.ndarray, want: np.ndarray, floor: np.ndarray) -> np.ndarray:
    """How far ``got`` is off ``want`` in units of the allowance 1e-7 relative plus ``floor``
    (at most 1 passes)."""
    return np.abs(got - want) / (1e-7 * np.abs(want) + floor)


#: Two stages with a coast on the rotating earth: stage, launch and earth keys with their
#: values (tests/test_round_earth.py's case).
TWO_KEYS = {"stage.2.thrust": 2.5e5, "stage.1.jettison_mass": 8.0e3, "stage.1.coast_time": 5.0,
            "stage.1.propellant_mass": 9.0e4, "stage.2.cl": 0.1, "launch.gamma_deg": 88.0,
            "environment.rotation_rate": OMEGA, "environment.mu": MU,
            "environment.radius": RADIUS}
#: The round one-stage case (tests/test_sensitivity_round.py's).
ONE_KEYS = {"vehicle.thrust": 1.555e7, "vehicle.mass_flow": 2029.0, "vehicle.cd": 0.15,
            "launch.gamma_deg": 80.0, "environment.rotation_rate": OMEGA,
            "environment.mu": MU, "environment.radius": RADIUS}


@pytest.mark.parametrize("make, table", [(lambda: _two_stage(**ROTATING), TWO_KEYS),
                                         (_round_one, ONE_KEYS)],
                         ids=["two-stages-coast", "one-stage"])
def test_numeric_on_a_round_earth_equals_differences_of_an_independent_integration(make,
                                                                                   table):
    case = make()
    keys, values = tuple(table), tuple(table.values())
    res = _numeric(case, keys)
    assert res.status is gt.Status.BURNOUT and res.method == "numeric"
    J = truth_jacobian(case, keys, values, ROUND_QUANTITIES, 3e-4, point=point_of)
    rows = [res.quantities.index(q) for q in ROUND_QUANTITIES]
    floor = 1e-9 * _scale_of(res, values)[rows]
    assert _off(res.jacobian[rows], J, floor).max() <= 1.0, _off(res.jacobian[rows], J, floor)


#: numeric against method III on the round earth: keys whose kernel quantities (T, m0, om and
#: the state) method III compiles once for both cases.
ROUND_CROSS = ("stage.2.thrust", "stage.1.jettison_mass", "stage.1.coast_time",
               "launch.gamma_deg", "environment.rotation_rate")


def _fall_round() -> gt.Case:
    """tests/test_sensitivity_stages.py's FALL on the rotating earth: back on the ground in
    stage 2's burn, after a coast."""
    d = json.loads(json.dumps(FALL))
    d["environment"] = dict(earth="round", rotation_rate=OMEGA, rho0=1.3, scale_height=7000.0)
    return gt.case_from_dict(d)


@pytest.mark.parametrize("make, values, ends", [
    (lambda: _two_stage(**ROTATING), (2.5e5, 8.0e3, 5.0, 88.0, OMEGA), gt.Status.BURNOUT),
    (_fall_round, (1.6e5, 2500.0, 8.0, 95.0, OMEGA), gt.Status.GROUND_IMPACT),
], ids=["burnout", "ground-in-stage-2"])
def test_numeric_and_method_iii_agree_on_a_round_earth(make, values, ends):
    case = make()
    keys = ROUND_CROSS if ends is gt.Status.BURNOUT else \
        tuple(k if k != "launch.gamma_deg" else "launch.w0" for k in ROUND_CROSS)
    res, iii = _numeric(case, keys), gt.sensitivity(case, list(keys), tol=TOL)
    assert res.status is iii.status is ends
    floor = 1e-9 * _scale_of(res, values)
    assert _off(res.jacobian, iii.jacobian, floor).max() <= 1.0, \
        _off(res.jacobian, iii.jacobian, floor)
    if ends is gt.Status.GROUND_IMPACT:  # the ground holds at the moved end
        assert np.all(np.abs(res.jacobian[2]) <= floor[2])


@pytest.mark.slow
def test_numeric_and_method_iii_agree_on_every_key_of_the_round_two_stages():
    case = _two_stage(**ROTATING)
    keys, values = tuple(TWO_KEYS), tuple(TWO_KEYS.values())
    res, iii = _numeric(case, keys), gt.sensitivity(case, list(keys), tol=TOL)
    floor = 1e-9 * _scale_of(res, values)
    assert _off(res.jacobian, iii.jacobian, floor).max() <= 1.0


# ---- what numeric still refuses, the document, the command ----------------------------------

@pytest.mark.parametrize("make", [lambda: gt.case_from_dict(THREE), _fall_round],
                         ids=["flat-stages", "round-stages"])
def test_events_and_second_derivatives_stay_method_iii(make):
    case = make()
    # (events are covered since: test_sensitivity_numeric_events.py; a non-event is refused;
    # second derivatives since, with events too, test_sensitivity_numeric_second.py)
    for kw, field in ((dict(events="apogee"), "events"),):
        with pytest.raises(InputError) as e:
            gt.sensitivity(case, "stage.2.thrust", method="numeric", **kw)
        assert e.value.field == field and "\n" not in str(e.value)
    with pytest.raises(InputError) as e:  # a later stage's m0 is no key, by either method
        gt.sensitivity(case, "stage.2.m0", method="numeric")
    assert e.value.field == "wrt" and "\n" not in str(e.value)


def test_the_saved_document_and_the_command_of_stages_by_numeric(tmp_path, capsys):
    keys = ["stage.2.thrust", "stage.1.coast_time"]
    res = _numeric(gt.case_from_dict(THREE), keys)
    again = gt.rerun(json.dumps(res.to_dict()))
    assert again.method == "numeric" and np.array_equal(again.jacobian, res.jacobian)
    path = tmp_path / "three.toml"
    path.write_text(gt.dumps_toml(gt.case_from_dict(THREE)))
    assert main(["sensitivity", str(path), "--wrt", keys[0], "--wrt", keys[1], "--method",
                 "numeric", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["settings"]["method"] == "numeric"
    assert d["jacobian"]["z"]["stage.2.thrust"] == res.d("z", "stage.2.thrust")
