"""The tangent sweep (gravturn.series.tangents) at its edges, and the arguments gt.sensitivity
remembers: what the end-to-end sensitivity tests (against independent truths) do not reach."""

from __future__ import annotations

import numpy as np
import pytest

import gravturn as gt
from gravturn.errors import InputError
from gravturn.prepared import fly_prepared, prepare
from gravturn.sensitivities.tangent_flight import params_of, with_tangents
from gravturn.series.kernels import arc_code, column_kernel_address
from gravturn.series.tangents import tangent_sweep


def _setup(ncol):
    run = prepare(gt.preset("paper-regular"), "III", 1e-9, 10_000)
    code = arc_code(run.code, run.prm)
    seeds = np.zeros((ncol, len(params_of(code))))
    seeds[:, params_of(code)["T"]] = 1.0
    return run, column_kernel_address(code, run.order), with_tangents(run.prm, seeds)


def test_no_segment_leaves_the_start_tangents():
    run, k, prm = _setup(2)
    y0 = np.concatenate((run.y_a, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]))
    B = fly_prepared(run)[2]
    TB, yT = tangent_sweep(k, B, 0, y0, prm, run.order)
    assert TB.shape[0] == 0
    np.testing.assert_array_equal(yT, y0[4:])


def test_a_state_of_another_column_count_is_refused():
    run, k, prm = _setup(2)  # the table says 2 columns: 12 rows
    flown = fly_prepared(run)
    with pytest.raises(ValueError, match="4 per tangent column"):
        tangent_sweep(k, flown[2], flown[1], np.zeros(8), prm, run.order)
    with pytest.raises(ValueError, match="4 per tangent column"):  # no table at all
        tangent_sweep(k, flown[2], flown[1], np.zeros(4), run.prm, run.order)


def test_a_remembered_argument_check_still_refuses_what_it_refused():
    case = gt.preset("paper-regular")
    gt.sensitivity(case, "vehicle.thrust", order=1, tol=1e-9)
    for bad in (dict(order=True), dict(tol=True)):  # (refused when new: refused after 1)
        with pytest.raises(InputError):
            gt.sensitivity(case, "vehicle.thrust", **{"tol": 1e-9, "order": 1, **bad})
    with pytest.raises(InputError):
        gt.sensitivity(case, "vehicle.thrust", events=np.zeros(2))
