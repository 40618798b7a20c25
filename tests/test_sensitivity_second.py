"""Second derivatives of the end of the flight (gt.sensitivity(..., order=2)) against truth
that shares none of their derivation: the independent variational integration of
test_sensitivity.py (eq (1) in sympy in the case keys, DOP853 at rtol 1e-13, the total first
derivatives by its own end formulas) differentiated once more by central differences in each
key, Richardson-extrapolated (error O(h^4)); and the result's API, document, re-run, CLI and
refusals."""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest

import gravturn as gt
from gravturn.cli import main
from gravturn.errors import InputError
from test_sensitivity import CLIMBER, LOB, QUANTITIES, _scale, reference


def _with(d: dict, key: str, value: float) -> dict:
    out = copy.deepcopy(d)
    section, name = key.split(".")
    out[section][name] = value
    return out


def _truth_hessian(d: dict, keys: tuple[str, ...], rel_h: float) -> np.ndarray:
    """``H[q, a, b] = d/dk_b (dq/dk_a)`` by Richardson-extrapolated central differences of
    the independent first derivatives."""
    n = len(keys)
    H = np.zeros((len(QUANTITIES), n, n))
    for b, kb in enumerate(keys):
        section, name = kb.split(".")
        x0 = float(d[section][name])
        h = rel_h * max(abs(x0), 1.0)

        def D(step):
            jp = reference(_with(d, kb, x0 + step), keys)[1]
            jm = reference(_with(d, kb, x0 - step), keys)[1]
            return (jp - jm) / (2.0 * step)
        H[:, :, b] = (4.0 * D(0.5 * h) - D(h)) / 3.0
    return H


def _check(res, H, values, d, keys, rtol):
    scale = _scale(values, d, keys)
    kscale = np.array([max(abs(float(d[k.split(".")[0]][k.split(".")[1]])), 1.0)
                       for k in keys])
    floor = 1e-7 * scale[:, :, None] / kscale[None, None, :]  # the size of each entry
    err = np.abs(res.hessian - H)
    bad = err > rtol * np.abs(H) + floor
    assert not bad.any(), [(QUANTITIES[i], keys[a], keys[b], res.hessian[i, a, b], H[i, a, b])
                           for i, a, b in zip(*np.nonzero(bad))]


@pytest.mark.parametrize("d, keys, rel_h", [
    (CLIMBER, ("launch.gamma_deg", "vehicle.thrust", "vehicle.mass_flow"), 1e-3),
    (LOB, ("launch.w0", "vehicle.alpha_deg", "environment.scale_height"), 1e-3),
], ids=["burnout", "ground"])
def test_second_derivatives_equal_differences_of_an_independent_integration(d, keys, rel_h):
    res = gt.sensitivity(gt.case_from_dict(d), list(keys), tol=1e-12, order=2)
    values, jac, hit = reference(d, keys)
    assert res.order == 2 and hit == (res.status is gt.Status.GROUND_IMPACT)
    np.testing.assert_allclose(res.jacobian, jac, rtol=1e-7,
                               atol=1e-9 * _scale(values, d, keys).max())
    _check(res, _truth_hessian(d, keys, rel_h), values, d, keys, 1e-5)


@pytest.mark.slow
@pytest.mark.parametrize("d, keys", [
    (CLIMBER, ("launch.speed", "launch.gamma_deg", "vehicle.cd", "vehicle.cl",
               "vehicle.alpha_deg", "vehicle.eps_deg", "vehicle.area", "environment.rho0",
               "vehicle.propellant_mass", "vehicle.m0")),
    (LOB, ("launch.u0", "vehicle.thrust", "vehicle.mass_flow", "environment.g",
           "vehicle.cd", "launch.z0")),
], ids=["burnout", "ground"])
def test_second_derivatives_of_every_kind_of_key(d, keys):
    res = gt.sensitivity(gt.case_from_dict(d), list(keys), tol=1e-12, order=2)
    values, _, _ = reference(d, keys)
    _check(res, _truth_hessian(d, keys, 1e-3), values, d, keys, 1e-5)


def test_the_result_document_rerun_and_command(capsys):
    case = gt.case_from_dict(CLIMBER)
    res = gt.sensitivity(case, ["vehicle.thrust", "launch.gamma_deg"], order=2)
    assert res.d2("z", "vehicle.thrust", "launch.gamma_deg") == \
        res.d2("z", "launch.gamma_deg", "vehicle.thrust") == float(res.hessian[2, 0, 1])
    doc = res.to_dict()
    assert doc["settings"]["order"] == 2 and "hessian" in doc
    again = gt.rerun(doc)
    np.testing.assert_array_equal(again.hessian, res.hessian)
    first = gt.sensitivity(case, ["vehicle.thrust"])
    assert "order" not in first.to_dict()["settings"] and first.hessian is None
    with pytest.raises(InputError, match="order"):
        first.d2("z", "vehicle.thrust", "vehicle.thrust")
    with pytest.raises(InputError) as ei:
        gt.sensitivity(case, ["vehicle.thrust"], order=3)
    assert ei.value.field == "order"
    # (the numeric reference's second derivatives since, with events too:
    # tests/test_sensitivity_numeric_second.py)
    assert main(["sensitivity", "--preset", "paper-regular", "--wrt", "vehicle.thrust",
                 "--wrt", "launch.gamma_deg", "--order", "2"]) == 0
    out = capsys.readouterr().out
    assert "second derivatives" in out
    assert main(["sensitivity", "--preset", "paper-regular", "--wrt", "vehicle.thrust",
                 "--order", "2", "--json"]) == 0
    assert "hessian" in json.loads(capsys.readouterr().out)


def test_order_two_moves_the_mean_toward_the_monte_carlo_mean():
    """A dispersion wide enough to bend the flight (launch angle sigma 1.5 deg, thrust sigma
    2 %): the order-2 mean (the Hessian's bias term) is nearer a 10^5-sample Monte Carlo
    mean than the order-1 one, for every quantity whose linear mean misses the Monte Carlo
    one by more than five of its sampling errors.  (Its standard deviations are not held to
    be nearer: the covariance's terms of that order also take the third derivatives, which
    the second-order propagation leaves out.)"""
    case = gt.preset("paper-regular")
    disp = {"launch.gamma_deg": ("normal", 1.5), "vehicle.thrust": ("normal", 3.0e5)}
    lin, quad = gt.covariance(case, disp), gt.covariance(case, disp, order=2)
    mc = gt.monte_carlo(case, disp, samples=100_000, seed=11)
    n = len(mc.z)
    moved = 0
    for q in ("x", "z", "u", "w", "speed", "gamma_deg"):
        vals = np.asarray(getattr(mc, q))
        m, s = vals.mean(), vals.std()
        i = lin.quantities.index(q)
        if abs(lin.mean[i] - m) > 5.0 * s / np.sqrt(n):
            assert abs(quad.mean[i] - m) < abs(lin.mean[i] - m), q
            moved += 1
    assert moved >= 3
    assert quad.to_dict()["settings"]["order"] == 2
    np.testing.assert_allclose(gt.rerun(quad.to_dict()).mean, quad.mean, rtol=1e-14)


def test_the_second_derivatives_print_their_units():
    res = gt.sensitivity(gt.preset("paper-regular"), ["vehicle.thrust", "vehicle.cd",
                                                      "vehicle.mass_flow"], order=2, tol=1e-9)
    assert res.unit2("z", "vehicle.thrust", "vehicle.thrust") == "m per N^2"
    assert res.unit2("z", "vehicle.thrust", "vehicle.cd") == "m per N"
    assert res.unit2("z", "vehicle.cd", "vehicle.cd") == "m"
    assert res.unit2("u", "vehicle.mass_flow", "vehicle.thrust") == "m/s per (kg/s) per N"
    assert res.unit2("u", "vehicle.mass_flow", "vehicle.mass_flow") == "m/s per (kg/s)^2"
    assert "= " in res.table() and "[m per N^2]" in res.table()
    with pytest.raises(gt.InputError):
        res.unit2("z", "vehicle.area", "vehicle.cd")
