"""What a continuation is asked to do and how it ends: the method codes, the ``job`` vector
(its layout, :func:`make_job`, the settings the step loops read from it), the series order for a
tolerance (Jorba and Zou), and the status codes of the step loops."""

from __future__ import annotations

from collections import namedtuple

import numpy as np

from .._jit import inline_kernel
from .._jit import kmath as math
from ..layout import (COLLAPSE, DONE, EVENT, J_FIRST, J_FLOOR, J_MAX_STEPS, J_ORDER, J_S0, J_S1,
                      J_SAMPLES, J_TOL, JOB_SIZE, MAX_STEPS, METHOD_I, METHOD_II, METHOD_III,
                      NONFINITE, RAIL, REST)

__all__ = ["DONE", "EVENT", "NONFINITE", "COLLAPSE", "MAX_STEPS", "METHOD_I", "METHOD_II",
           "METHOD_III", "RAIL", "REST", "LOCAL_FRACTION", "J_S0", "J_S1", "J_TOL", "J_ORDER",
           "J_MAX_STEPS", "J_SAMPLES", "J_FIRST", "J_FLOOR", "JOB_SIZE", "make_job",
           "order_for_tol", "StepSettings", "job_settings"]

# Local tolerance as a fraction of the requested one: the global error at burn-out is the sum of
# some tens of local errors, each smaller than its estimate (the last retained term bounds the
# neglected tail).  Calibrated so that the true burn-out error is close to, and not above, tol
# (see tests/test_error_estimate.py).
LOCAL_FRACTION = 1.0


def make_job(s0: float, s1: float, tol: float, order: int, max_steps: int, floors,
             n_samples: int = 8, first_arc: bool = True) -> np.ndarray:
    """The ``job`` vector of :func:`~gravturn.series.stepping.propagate` (its parameters
    tell what each entry is; ``order`` at least 4, the least :func:`order_for_tol` gives --
    the segments' meta row, four numbers, needs ``order + 1 >= 4`` columns)."""
    if order < 4:
        raise ValueError(f"a series order of at least 4, not {order}")
    job = np.empty(JOB_SIZE)
    job[J_S0], job[J_S1], job[J_TOL], job[J_ORDER] = s0, s1, tol, order
    job[J_MAX_STEPS], job[J_SAMPLES] = max_steps, n_samples
    job[J_FIRST] = 1.0 if first_arc else 0.0
    job[J_FLOOR:J_FLOOR + 4] = floors
    return job


def order_for_tol(tol: float) -> int:
    """Taylor order for a tolerance, Jorba-Zou: ``ceil(-ln(tol)/2 + 1)``, at least 4."""
    return max(4, int(math.ceil(-math.log(tol) / 2.0 + 1.0)))


#: The settings a step loop reads from its job vector (:func:`job_settings`): start and end,
#: order, step budget, event samples per step, first-arc flag, the 4 error floors (a tuple),
#: direction (+1 or -1), span, the logarithms of the tolerance roots of the step-size rule
#: (``log(tol_loc)/order``, ``log(tol_loc)/(order - 1)``) and the collapse threshold.  One
#: argument for the kernels instead of twelve; numbers only, so that passing it costs nothing
#: (an array in a tuple is reference-counted each time the tuple is passed or read).
StepSettings = namedtuple("StepSettings", ("s0", "s_end", "order", "max_steps", "n_samples",
                                           "first_arc", "floors", "direction", "span",
                                           "log_tol_root_0", "log_tol_root_1", "h_min"))


@inline_kernel
def job_settings(job):
    """The :class:`StepSettings` of the step loops (:func:`~gravturn.series.stepping.propagate`,
    :func:`~gravturn.series.lanes.propagate_lanes`) from a ``job`` vector."""
    s0 = job[J_S0]
    s_end = job[J_S1]
    order = int(job[J_ORDER])
    tol_loc = job[J_TOL] * LOCAL_FRACTION
    span = abs(s_end - s0)
    return StepSettings(s0, s_end, order, int(job[J_MAX_STEPS]), int(job[J_SAMPLES]),
                        job[J_FIRST] != 0.0,
                        (job[J_FLOOR], job[J_FLOOR + 1], job[J_FLOOR + 2], job[J_FLOOR + 3]),
                        1.0 if s_end >= s0 else -1.0, span, math.log(tol_loc) / order,
                        math.log(tol_loc) / (order - 1), 1e-13 * span)
