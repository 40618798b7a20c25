"""Trajectory.__call__ argument checks (issue 13): a scalar or a 1-D array of finite times,
anything else an InputError naming ``t``."""

import math

import numpy as np
import pytest

import gravturn as gt
from gravturn.errors import InputError


@pytest.fixture(scope="module")
def traj():
    return gt.simulate(gt.preset("paper-regular"))


@pytest.mark.parametrize("t", [
    None, np.ones((2, 2)), np.ones((1, 1, 1)), "10", b"10", True, np.bool_(False), 1 + 2j,
    np.array([1 + 0j]), [1.0, None], [[1.0], [2.0, 3.0]], object(), np.array(["1"]),
    10 ** 400, [10 ** 400], np.datetime64("2020-01-01"),
])
def test_wrong_types_and_shapes_are_input_errors(traj, t):
    with pytest.raises(InputError) as ei:
        traj(t)
    msg = str(ei.value)
    assert ei.value.field == "t" and "1-D array" in msg and "\n" not in msg
    assert "nan" not in msg


@pytest.mark.parametrize("t", [math.nan, math.inf, -1.0, 1e9, [1.0, math.nan]])
def test_times_outside_the_span_are_input_errors(traj, t):
    with pytest.raises(InputError, match="the span of this trajectory"):
        traj(t)


@pytest.mark.parametrize("t", [10, 10.0, np.int64(10), np.float32(10.0), np.float64(10.0)])
def test_scalar_times(traj, t):
    s = traj(t)
    assert isinstance(s.x, float) and s.t == 10.0
    assert s.x == traj(10.0).x


@pytest.mark.parametrize("t", [[5.0, 10.0], (5, 10), np.array([5.0, 10.0]),
                               np.array([5, 10], dtype=np.int32), np.array([], dtype=float)])
def test_one_dimensional_times(traj, t):
    s = traj(t)
    assert s.x.shape == (len(t),)
    if len(t):
        assert s.x[1] == traj(10.0).x
