"""Second derivatives on a round, rotating earth (``order=2``, method III, one stage): the
state's and the orbit quantities' (the inertial speed, apsides, energy), against mixed central
differences, Richardson-extrapolated, of the independent Cartesian inertial integration of
tests/test_round_earth.py (DOP853, rtol 1e-13), to 1e-5 relative (the issue's bound for
second derivatives; floor: 1e-7 of the row's scale over the pair).
"""

from __future__ import annotations

import numpy as np
import pytest

import gravturn as gt
from gravturn.sweeps.points import point_case
from test_round_earth import OMEGA, _truth
from test_sensitivity_round import _case
from mixed_differences import mixed_difference

ROWS = ("x", "z", "speed", "gamma_deg", "speed_inertial", "gamma_inertial_deg", "apoapsis_alt",
        "periapsis_alt", "energy")


def _mixed(case: gt.Case, a: tuple, b: tuple, rel_h: float) -> np.ndarray:
    """``d2(row)/da db`` of the truth by the four-point mixed difference at steps ``h`` and
    ``h/2``, Richardson-extrapolated (``a``, ``b``: ``(key, value)``; the second difference
    of one key by the three-point rule)."""
    (ka, va), (kb, vb) = a, b
    ha, hb = rel_h * abs(va), rel_h * abs(vb)

    def end(da, db):
        keys, vals = ([ka], [va + da + db]) if ka == kb else ([ka, kb], [va + da, vb + db])
        t = _truth(point_case(case, keys, vals))
        return np.array([t[q] for q in ROWS])

    return mixed_difference(end, ha, hb, ka == kb)


@pytest.mark.parametrize("a, b", [
    (("vehicle.thrust", 1.555e7), ("launch.gamma_deg", 80.0)),
    (("environment.mu", 3.986004418e14), ("vehicle.thrust", 1.555e7)),
    pytest.param(("launch.gamma_deg", 80.0), ("launch.gamma_deg", 80.0), marks=pytest.mark.slow),
    pytest.param(("environment.rotation_rate", OMEGA), ("vehicle.cd", 0.15),
                 marks=pytest.mark.slow),
    # (the radius and the rotation enter the inertial velocity u + om (R + z) directly)
    (("environment.radius", 6.378137e6), ("environment.rotation_rate", OMEGA)),
])
def test_second_derivatives_on_a_round_earth_equal_differences_of_an_independent_flight(a, b):
    case = _case()
    keys = [a[0]] if a[0] == b[0] else [a[0], b[0]]
    res = gt.sensitivity(case, keys, order=2, tol=1e-12)
    got = np.array([res.d2(q, a[0], b[0]) for q in ROWS])
    want = _mixed(case, a, b, 2e-3)
    floor = 1e-7 * np.abs(np.array([res.value(q) for q in ROWS])) / (abs(a[1]) * abs(b[1]))
    assert np.all(np.abs(got - want) <= 1e-5 * np.abs(want) + floor), (got, want)
