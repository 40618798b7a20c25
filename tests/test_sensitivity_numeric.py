"""gt.sensitivity(method="numeric"): the state and its variational equations integrated by
DOP853 (gravturn.sensitivities.reference), against the independent sympy truth of
tests/test_sensitivity.py (eq (1) written again as a function of the case keys), against
method III, its right-hand side against the engine's reference evaluator, the refusals, the
saved document and gt.rerun, the CLI.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import gravturn as gt
from gravturn.cli import main
from gravturn.errors import InputError
from test_sensitivity import (CLIMBER, CLIMBER_KEYS, LOB, LOB_KEYS, QUANTITIES, _round,
                              _scale, reference)


def _bad(a: np.ndarray, b: np.ndarray, floor: np.ndarray):
    """The entries where ``a`` and ``b`` differ by more than 1e-7 relative plus ``floor``."""
    return np.abs(a - b) > 1e-7 * np.abs(b) + floor


def _numeric(d: dict, keys) -> gt.SensitivityResult:
    return gt.sensitivity(gt.case_from_dict(d), list(keys), method="numeric", tol=1e-12)


@pytest.mark.parametrize("d, keys, ends", [(CLIMBER, CLIMBER_KEYS, "burnout"),
                                           (LOB, LOB_KEYS, "ground")], ids=["burnout", "ground"])
def test_numeric_derivatives_equal_the_truth_and_method_iii(d, keys, ends):
    res = _numeric(d, keys)
    values, jac, hit = reference(d, keys)
    assert hit == (ends == "ground") and res.method == "numeric"
    assert res.status is (gt.Status.GROUND_IMPACT if hit else gt.Status.BURNOUT)
    assert res.trajectory.method == "numeric"
    assert np.allclose(res.values, values, rtol=1e-10, atol=1e-7)
    floor = 1e-9 * _scale(values, d, keys)
    bad = _bad(res.jacobian, jac, floor)
    assert not bad.any(), [(QUANTITIES[i], keys[j], res.jacobian[i, j], jac[i, j])
                           for i, j in zip(*np.nonzero(bad))]
    iii = gt.sensitivity(gt.case_from_dict(d), list(keys), tol=1e-12)
    bad = _bad(res.jacobian, iii.jacobian, floor)
    assert not bad.any(), [(QUANTITIES[i], keys[j], res.jacobian[i, j], iii.jacobian[i, j])
                           for i, j in zip(*np.nonzero(bad))]
    if hit:  # the ground holds at the moved end
        assert np.all(np.abs(res.jacobian[2]) <= floor[2])


def test_keys_that_move_only_the_end_and_the_launch_time():
    # launch.t0 and propellant_mass move no kernel quantity: the plain state is integrated
    keys = ["launch.t0", "vehicle.propellant_mass"]
    res = _numeric(CLIMBER, keys)
    values, jac, _ = reference(CLIMBER, tuple(keys))
    floor = 1e-9 * _scale(values, CLIMBER, keys)
    assert not _bad(res.jacobian, jac, floor).any()
    assert res.d("t", "launch.t0") == 1.0


def test_the_right_hand_side_is_the_engines_variational_system():
    from gravturn.dynamics import pack
    from gravturn.engine.expr import evaluate
    from gravturn.engine.variational import variational
    from gravturn.sensitivities.reference import augmented_rhs
    from gravturn.series.formulations import method_iii
    case = gt.case_from_dict(CLIMBER)
    wrt = ("T", "kA", "ell", "z0", "u", "w")
    prm = pack(case)
    system = variational(method_iii(), wrt).system
    rng = np.random.default_rng(18)
    Y = np.concatenate([[310.0, 900.0, 60.0, 150.0], rng.normal(size=4 * len(wrt))])
    tau = 3.25
    values = dict(zip(system.state, Y))
    values.update({p: float(prm[i]) for p, i in zip(system.params, system.slots)})
    want = np.array([evaluate(e, values, tau) for e in system.rhs])
    got = augmented_rhs(prm, wrt)(tau, Y)
    assert np.allclose(got, want, rtol=1e-13, atol=1e-13 * np.max(np.abs(want)))


def test_the_sensitivity_rows_absolute_tolerance():
    from gravturn.dynamics import pack
    from gravturn.sensitivities.reference import sensitivity_atol
    case = gt.case_from_dict(CLIMBER)
    y_a = np.array([300.0, 450.0, 8.0, 79.6])
    atol = sensitivity_atol(1e-12, pack(case), y_a, ("T", "cae", "z"))
    assert atol.shape == (16,)
    assert np.array_equal(atol[:4], np.full(4, 1e-12))  # the state's, as the numeric flight
    assert np.allclose(atol[4:8], 1e-12 / 420000.0)     # per unit of thrust
    assert np.allclose(atol[8:12], 1e-12)               # a quantity below one unit
    assert np.allclose(atol[12:], 1e-12 / 450.0)        # the initial altitude


@pytest.mark.parametrize("method", ["I", "II"])
def test_methods_i_and_ii_are_still_refused(method):
    with pytest.raises(InputError) as e:
        gt.sensitivity(gt.case_from_dict(CLIMBER), "vehicle.cd", method=method)
    assert e.value.field == "method" and "\n" not in str(e.value)


def test_numeric_keeps_the_slice_of_method_iii():
    # (a round earth and several stages are covered since: test_sensitivity_numeric_multi.py;
    # the events too since: test_sensitivity_numeric_events.py, to second order too:
    # test_sensitivity_numeric_second.py)
    with pytest.raises(InputError) as e:
        gt.sensitivity(_round(CLIMBER), "vehicle.cd", method="numeric", events="apogee")
    assert e.value.field == "events"
    # (the start from rest is covered since, on the flat earth: test_sensitivity_rest.py; on a
    # round earth, as method III's, it stays refused)
    paper = gt.preset("paper")
    with pytest.raises(InputError) as e:
        gt.sensitivity(paper.replace(environment=gt.Environment(earth="round")), "vehicle.cd",
                       method="numeric")
    assert e.value.field == "launch"


def test_the_saved_document_reruns_with_method_numeric():
    res = _numeric(CLIMBER, ("vehicle.cd", "launch.gamma_deg"))
    d = res.to_dict()
    assert d["settings"] == {"wrt": ["vehicle.cd", "launch.gamma_deg"], "method": "numeric",
                             "tol": 1e-12}
    again = gt.rerun(json.dumps(d))
    assert again.method == "numeric" and again.wrt == res.wrt
    assert np.array_equal(again.jacobian, res.jacobian)
    assert np.array_equal(again.values, res.values)


def test_the_command_with_method_numeric(tmp_path, capsys):
    path = tmp_path / "lob.toml"
    path.write_text(gt.dumps_toml(gt.case_from_dict(LOB)))
    run = ["sensitivity", str(path), "--wrt", "vehicle.cd", "--method"]
    assert main(run + ["numeric"]) == 0
    table = capsys.readouterr().out
    assert main(run + ["numeric", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    res = gt.sensitivity(gt.case_from_dict(LOB), "vehicle.cd", method="numeric")
    assert "at ground impact" in table and "(method numeric, tol 1e-12)" in table
    assert d["settings"]["method"] == "numeric"
    assert d["jacobian"]["z"]["vehicle.cd"] == res.d("z", "vehicle.cd")
    assert gt.rerun(d).d("x", "vehicle.cd") == res.d("x", "vehicle.cd")
    assert main(run + ["II"]) == 2  # refused as before, on one line
    assert capsys.readouterr().err.count("\n") == 1
