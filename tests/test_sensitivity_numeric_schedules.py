"""gt.sensitivity(method="numeric") of stages with linear schedules and pitch programs: a
tangent column per key on the ``VARYING`` formulation's column kernel at order 1 by DOP853
(gravturn.sensitivities.reference_columns), against the truth of
tests/test_sensitivity_schedules.py -- Richardson-extrapolated central differences of the
independent flight of tests/schedule_truth.py (eq (1) written again with the schedule's
values interpolated through the knots, DOP853 at rtol 1e-13) -- within 1e-7 relative plus
1e-9 of each derivative's scale; then numeric against method III (1e-9 relative), and an
event within a ramp.
"""

from __future__ import annotations

import numpy as np
import pytest

import gravturn as gt
from test_sensitivity_schedules import CASES, LINEAR, _check, _event_time, _perturbed, _value


@pytest.mark.parametrize("name", ["linear", "pitch"])
def test_numeric_on_linear_schedules_equals_the_independent_flight_and_method_iii(name):
    d, keys = CASES[name]
    assert _check(name, keys, method="numeric") <= 1.0
    case = gt.case_from_dict(d)
    res = gt.sensitivity(case, list(keys), method="numeric", tol=1e-12)
    iii = gt.sensitivity(case, list(keys), tol=1e-12)
    scale = np.maximum(np.abs(res.values), 1.0)[:, None]
    assert np.all(np.abs(res.jacobian - iii.jacobian) <= 1e-9 * np.abs(iii.jacobian)
                  + 1e-11 * scale)


def test_an_event_within_a_ramp_by_numeric():
    """The altitude 2 km crossed on the first ramps: its time's derivatives against the
    Richardson differences of the independent flight's crossing."""
    d, level = LINEAR, 2000.0
    keys = ("stage.1.schedule.1.t", "stage.1.schedule.1.thrust", "launch.gamma_deg")
    res = gt.sensitivity(gt.case_from_dict(d), keys, method="numeric",
                         events=gt.Event(kind="altitude", value=level, name="2 km"))
    t_e = _event_time(d, level)
    assert res.event_value("2 km", "t") == pytest.approx(t_e, rel=1e-11)
    for key in keys:
        v0 = _value(d, key)
        h = 1e-3 * max(abs(v0), 1.0)
        t = {s: _event_time(_perturbed(d, key, v0 + s * h), level) for s in (1, -1, 2, -2)}
        want = (4 * (t[1] - t[-1]) / (2 * h) - (t[2] - t[-2]) / (4 * h)) / 3
        assert res.event_d("2 km", "t", key) == pytest.approx(
            want, rel=1e-7, abs=1e-9 * t_e / max(abs(v0), 1.0)), key
