"""Second derivatives (``gt.sensitivity(..., order=2)``) of flights with step schedules and
pitch programs, against truth that shares none of their derivation: mixed central differences
of the end of the independent flight of tests/schedule_truth.py (its own right-hand side,
schedule interpolation, propellant root and sequencing, DOP853 at rtol 1e-13 knot to knot) at
relative steps 2e-3 and 1e-3, Richardson-extrapolated (error O(h^4)), to 1e-5 relative (floor
1e-7 of each entry's natural size: the quantity's over the two keys'); the closed-form burn
time of a flow schedule; the first derivatives of order 2 equal to order 1's to 1e-9 (linear
schedules: tests/test_sensitivity_second_linear.py).
"""

from __future__ import annotations

import functools
import json

import numpy as np
import pytest

import gravturn as gt
from test_sensitivity_schedules import ENV, QUANTITIES, STEP, _end, _perturbed, _value
from mixed_differences import mixed_difference

#: One stage: a flow and thrust change at 30 s, a step pitch program of alpha (2 deg at 15
#: s, 0.5 deg at 50 s), burn-out at 30 + (25000 - 250*30)/200 = 117.5 s.
ONE = dict(name="one step", environment=ENV,
           launch=dict(t0=0.5, x0=0.0, z0=50.0, speed=85.0, gamma_deg=81.0),
           stage=[dict(m0=40000.0, thrust=8.0e5, mass_flow=250.0, propellant_mass=25000.0,
                       area=3.0, cd=0.3, cl=0.05, alpha_deg=1.0, eps_deg=0.4,
                       pitch=[[15.0, 2.0], [50.0, 0.5]],
                       schedule=[dict(t=30.0, mass_flow=200.0, thrust=7.0e5)])])
ONE_KEYS = ("stage.1.mass_flow", "stage.1.schedule.1.t", "stage.1.schedule.1.mass_flow")


@functools.lru_cache(maxsize=None)
def _mixed(text: str, ka: str, kb: str) -> np.ndarray:
    """``d2(end)/dka dkb`` of the independent flight of case dict ``text`` by the four-point
    mixed difference (one key twice: the three-point second difference) at relative steps
    2e-3 and 1e-3, Richardson-extrapolated."""
    d = json.loads(text)
    va, vb = _value(d, ka), _value(d, kb)
    ha, hb = 2e-3 * max(abs(va), 1.0), 2e-3 * max(abs(vb), 1.0)

    def end(da, db):
        moved = _perturbed(d, ka, va + da)
        return _end(_perturbed(moved, kb, _value(moved, kb) + db))

    return mixed_difference(end, ha, hb, ka == kb)


def _check(d: dict, keys: tuple, pairs, method: str = "III") -> gt.SensitivityResult:
    case = gt.case_from_dict(d)
    res = gt.sensitivity(case, list(keys), order=2, method=method)
    first = gt.sensitivity(case, list(keys), method=method)
    assert res.status is gt.Status.BURNOUT
    values = _end(d)
    kv = np.array([max(abs(_value(d, k)), 1.0) for k in keys])
    size = np.maximum(np.abs(values), 1.0)[:, None] / kv[None, :]
    assert np.all(np.abs(res.jacobian - first.jacobian) <= 1e-9 * np.abs(first.jacobian)
                  + 1e-9 * size)
    np.testing.assert_array_equal(res.hessian, res.hessian.transpose(0, 2, 1))
    misses = []
    for a, b in pairs:
        got, want = res.hessian[:, a, b], _mixed(json.dumps(d), keys[a], keys[b])
        floor = 1e-7 * size[:, a] / kv[b]
        misses += [(QUANTITIES[i], keys[a], keys[b], got[i], want[i]) for i in
                   np.flatnonzero(np.abs(got - want) > 1e-5 * np.abs(want) + floor)]
    assert misses == []
    return res


def test_a_step_schedule_and_pitch_program_on_one_stage():
    res = _check(ONE, ONE_KEYS, [(a, b) for a in range(3) for b in range(a, 3)])
    # the burn time t1 + (m_p - c0 t1)/c1, exactly: its second derivatives in closed form
    c0, t1, c1, mp = 250.0, 30.0, 200.0, 25000.0
    exact = {(0, 0): 0.0, (0, 1): -1.0 / c1, (0, 2): t1 / c1 ** 2,
             (1, 1): 0.0, (1, 2): c0 / c1 ** 2, (2, 2): 2.0 * (mp - c0 * t1) / c1 ** 3}
    for (a, b), want in exact.items():
        assert res.hessian[0, a, b] == pytest.approx(want, rel=1e-12, abs=1e-15), (a, b)
    # the mass at burn-out is m0 - m_p: no key here moves it
    assert np.all(np.abs(res.hessian[QUANTITIES.index("mass")]) <= 1e-9)


STEP_KEYS = ("stage.1.schedule.1.t", "stage.1.schedule.2.mass_flow", "stage.1.mass_flow",
             "stage.1.schedule.1.alpha_deg", "stage.2.schedule.1.t",
             "stage.1.propellant_mass", "stage.2.eps_deg", "launch.gamma_deg")


@pytest.mark.slow
def test_two_stages_of_step_schedules_a_coast_and_a_pitch_program_of_eps():
    _check(STEP, STEP_KEYS, [(0, 1), (0, 0), (1, 2), (2, 2), (3, 0), (4, 5), (5, 2), (1, 1),
                             (6, 6), (6, 4), (7, 3), (7, 7)])
