"""Second derivatives (``gt.sensitivity(..., order=2)``, method III) in the 1976 standard
atmosphere: each arc flown layer by layer by its layered formulation's second-order kernel,
the second-order saltation at every boundary (the density continuous, its slope not:
docs/theory.md, "Second derivatives"), against truth that shares nothing with gravturn: the
mixed central differences, Richardson-extrapolated, of test_sensitivity_second_air of the
burn-out of tests/atmos_truth.py (its own us76, the thrust ``T - p(z) Ae``, staging, DOP853
stopped at every layer boundary), to 1e-5 relative (floor 1e-7 of each entry's natural size);
the first derivatives of order 2 equal to order 1's to 1e-9; what still refuses.
"""

from __future__ import annotations

import functools
import json

import numpy as np
import pytest

import atmos_truth as at
import gravturn as gt
import test_sensitivity_second_air as air
from refusals import assert_refused
from test_sensitivity_second_air import FLAT_ROWS, _moved, _value
from test_sensitivity_us76 import CASES, US76
from mixed_differences import mixed_difference


#: The relative step h where 1e-2 is not the best: the path angle's and the thrust's truncation errors
#: are larger (test_sensitivity_us76's REL_H), the exit area's and cd's effects are small beside the
#: truth's noise.
REL_H = {"launch.gamma_deg": 3e-3, "vehicle.exit_area": 4e-2, "vehicle.cd": 4e-2,
         "stage.1.exit_area": 4e-2, "vehicle.thrust": 5e-3, "stage.2.thrust": 5e-3}


@functools.lru_cache(maxsize=None)
def _mixed(text: str, ka: str, kb: str, rows: tuple) -> np.ndarray:
    """``d2(row)/dka dkb`` of the independent burn-out of case dict ``text``: the four-point
    mixed difference (one key twice: the three-point one) at relative steps h, h/2 and h/4
    (h = 1e-2, or :data:`REL_H`), two Richardson levels."""
    d = json.loads(text)
    va, vb = _value(d, ka), _value(d, kb)
    ha, hb = REL_H.get(ka, 1e-2) * abs(va), REL_H.get(kb, 1e-2) * abs(vb)

    def end(da, db):
        moved = _moved(d, ka, va + da)
        r = at.burnout(_moved(moved, kb, _value(moved, kb) + db))
        return np.array([r[q] for q in rows])

    return mixed_difference(end, ha, hb, ka == kb, levels=3)


def _check(name: str, keys: tuple, pairs: list, rows: tuple,
           method: str = "III") -> gt.SensitivityResult:
    """test_sensitivity_second_air's check with the differences above."""
    saved, air._mixed = air._mixed, _mixed
    try:
        return air._check(name, keys, pairs, rows, method)
    finally:
        air._mixed = saved


NOZZLE_KEYS = ("vehicle.exit_area", "vehicle.thrust", "vehicle.cd", "launch.gamma_deg")


def test_the_paper_vehicle_with_a_nozzle_through_five_layer_boundaries():
    _check("flat", NOZZLE_KEYS, [(a, b) for i, a in enumerate(NOZZLE_KEYS)
                                 for b in NOZZLE_KEYS[i:]], FLAT_ROWS)


def test_the_numeric_reference_through_the_same_five_boundaries():
    """The numeric reference layer by layer (DOP853 to each boundary, the same saltation):
    the same differences, and within 1e-8 relative of method III's."""
    pairs = [(a, b) for i, a in enumerate(NOZZLE_KEYS) for b in NOZZLE_KEYS[i:]]
    res = _check("flat", NOZZLE_KEYS, pairs, FLAT_ROWS, method="numeric")
    assert res.method == "numeric" and res.order == 2
    iii = gt.sensitivity(gt.case_from_dict(CASES["flat"]), list(NOZZLE_KEYS), order=2)
    scale = np.abs(iii.hessian).reshape(len(iii.hessian), -1).max(axis=1)[:, None, None]
    assert np.all(np.abs(res.hessian - iii.hessian) <= 1e-7 * np.abs(iii.hessian)
                  + 1e-8 * scale)


@pytest.mark.slow
def test_two_stages_and_a_coast_on_a_round_rotating_earth_through_seven_boundaries():
    keys = ("stage.1.exit_area", "stage.2.thrust", "stage.1.coast_time", "launch.speed",
            "stage.1.mass_flow")
    _check("two stages", keys, [(keys[0], keys[1]), (keys[1], keys[1]), (keys[2], keys[0]),
                                (keys[3], keys[3]), (keys[4], keys[1]), (keys[4], keys[4])],
           FLAT_ROWS + ("speed_inertial", "apoapsis_alt"))


@pytest.mark.slow
def test_up_and_back_down_through_two_boundaries():
    keys = ("vehicle.exit_area", "launch.gamma_deg", "vehicle.mass_flow")
    _check("lofted", keys, [(a, b) for i, a in enumerate(keys) for b in keys[i:]],
           FLAT_ROWS + ("speed_inertial",))


#: One stage with a nozzle rising vertically from rest to a 3 deg kick at 40 m/s in the launch
#: layer, then through the boundaries at 11, 20 and 32 km on a flat earth.
KICK = {"environment": dict(US76, g=9.80665), "launch": {"kick_speed": 40.0, "kick_deg": 3.0},
        "vehicle": dict(m0=1.2e5, thrust=2.2e6, mass_flow=600.0, propellant_mass=6.6e4,
                        area=4.9, cd=0.3, exit_area=1.2)}


@pytest.mark.parametrize("method", ["III", "numeric"])
def test_a_vertical_rise_and_kick_then_the_layers(monkeypatch, method):
    """The rise by the rail's kernel in the launch layer (the numeric reference: DOP853 on
    its second-order equations), the kick's turn and saltation, then the free flight layer
    by layer as from a regular start."""
    monkeypatch.setitem(CASES, "one kick", KICK)
    keys = ("vehicle.exit_area", "launch.kick_deg", "vehicle.thrust")
    _check("one kick", keys, [(keys[0], keys[1]), (keys[1], keys[1]), (keys[2], keys[1]),
                              (keys[2], keys[0])], FLAT_ROWS, method)


@pytest.mark.parametrize("method", ["III", "numeric"])
def test_a_rise_that_leaves_the_launch_layer_is_refused(method):
    # (a layer boundary crossed on the rise: its second-order saltation there is not composed;
    # method III's step loop ends the rise in the next layer, DOP853 flies it in the launch
    # layer's air, and either is refused)
    d = dict(KICK, launch={"z0": 11000.0, "kick_speed": 40.0, "kick_deg": 3.0})
    assert_refused(lambda: gt.sensitivity(gt.case_from_dict(d), "vehicle.thrust", order=2,
                                          method=method), "launch", "launch layer")
