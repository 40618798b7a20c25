"""Second derivatives (``gt.sensitivity(..., order=2)``) with thrust against ambient pressure
in the exponential atmosphere (an exit area: the loss ``exit_area p0 rho/rho0``; keys
``vehicle.exit_area``, ``stage.K.exit_area``, ``environment.p0``), against truth that shares
nothing with gravturn: mixed central differences of the burn-out of tests/atmos_truth.py (the
atmosphere, the pressure, the thrust ``T - p(z) Ae`` and the equations of motion written out
again, DOP853 at rtol 1e-13) at relative steps 2e-3 and 1e-3, Richardson-extrapolated, to
1e-5 relative (floor 1e-7 of each entry's natural size); the first derivatives of order 2
equal to order 1's to 1e-9.  The standard atmosphere: tests/test_sensitivity_second_us76.py.
"""

from __future__ import annotations

import copy
import functools
import json

import numpy as np
import pytest

import atmos_truth as at
import gravturn as gt
from test_sensitivity_us76 import CASES
from mixed_differences import mixed_difference


def _value(d: dict, key: str) -> float:
    parts = key.split(".")
    if parts[0] == "stage":
        return float(d["stage"][int(parts[1]) - 1][parts[2]])
    return float(d[parts[0]][parts[1]])


def _moved(d: dict, key: str, value: float) -> dict:
    out = copy.deepcopy(d)
    parts = key.split(".")
    table = out["stage"][int(parts[1]) - 1] if parts[0] == "stage" else out[parts[0]]
    table[parts[-1]] = value
    return out


@functools.lru_cache(maxsize=None)
def _mixed(text: str, ka: str, kb: str, rows: tuple) -> np.ndarray:
    """``d2(row)/dka dkb`` of the independent burn-out of case dict ``text`` by the
    four-point mixed difference (one key twice: the three-point one) at relative steps 2e-3
    and 1e-3, Richardson-extrapolated."""
    d = json.loads(text)
    va, vb = _value(d, ka), _value(d, kb)
    ha, hb = 2e-3 * abs(va), 2e-3 * abs(vb)

    def end(da, db):
        moved = _moved(d, ka, va + da)
        r = at.burnout(_moved(moved, kb, _value(moved, kb) + db))
        return np.array([r[q] for q in rows])

    return mixed_difference(end, ha, hb, ka == kb)


def _check(name: str, keys: tuple, pairs: list, rows: tuple,
           method: str = "III") -> gt.SensitivityResult:
    d = CASES[name]
    case = gt.case_from_dict(d)
    res = gt.sensitivity(case, list(keys), order=2, method=method)
    first = gt.sensitivity(case, list(keys), method=method)
    assert res.status is gt.Status.BURNOUT
    size = np.maximum(np.abs(res.values), 1.0)[:, None] / np.array(
        [abs(_value(d, k)) for k in keys])[None, :]
    assert np.all(np.abs(res.jacobian - first.jacobian) <= 1e-9 * np.abs(first.jacobian)
                  + 1e-9 * size)
    np.testing.assert_array_equal(res.hessian, res.hessian.transpose(0, 2, 1))
    misses = []
    for ka, kb in pairs:
        got = np.array([res.d2(q, ka, kb) for q in rows])
        want = _mixed(json.dumps(d), ka, kb, rows)
        floor = 1e-7 * np.maximum(np.abs([res.value(q) for q in rows]), 1.0) / (
            abs(_value(d, ka)) * abs(_value(d, kb)))
        misses += [(rows[i], ka, kb, got[i], want[i]) for i in
                   np.flatnonzero(np.abs(got - want) > 1e-5 * np.abs(want) + floor)]
    assert misses == []
    return res


FLAT_ROWS = ("x", "z", "speed", "gamma_deg")


def test_an_exit_area_in_the_exponential_atmosphere_on_one_stage():
    keys = ("vehicle.exit_area", "environment.p0", "vehicle.thrust")
    res = _check("exponential", keys, [(a, b) for i, a in enumerate(keys) for b in keys[i:]],
                 FLAT_ROWS)
    # (the loss is exit_area p0 rho/rho0: its products move the flight; the end time is the
    # burn time m_p/c, which neither key moves)
    assert res.d2("t", "vehicle.exit_area", "environment.p0") == 0.0
    assert res.d2("z", "vehicle.exit_area", "environment.p0") != 0.0


@pytest.mark.slow
def test_two_stages_with_exit_areas_and_a_coast_on_a_round_rotating_earth():
    keys = ("stage.1.exit_area", "stage.2.exit_area", "environment.p0", "stage.1.coast_time")
    _check("exponential, two stages", keys,
           [(keys[0], keys[2]), (keys[1], keys[2]), (keys[0], keys[1]), (keys[2], keys[2]),
            (keys[0], keys[3])], FLAT_ROWS + ("speed_inertial", "apoapsis_alt"))
