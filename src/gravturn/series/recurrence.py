"""The coefficient recurrence of the method a code names (I, II, III, the rail, the start from
rest), and the size of the workspace every one of them fits in."""

from __future__ import annotations

from .._jit import kernel
from . import liftoff, method1, method2, method3
from .job import METHOD_I, METHOD_II, METHOD_III, RAIL

__all__ = ["NWORK", "method_coefficients"]

#: Rows of the workspace ``W`` of :func:`method_coefficients` (the largest any method needs).
NWORK = max(method1.NWORK, method2.NWORK, method3.NWORK, liftoff.NWORK_REST, liftoff.NWORK_RAIL)


@kernel
def method_coefficients(method, s, y, order, prm, C, W):
    """The Taylor coefficients ``C[0..3, 0..order]`` at ``s`` of the state ``y`` by the
    recurrence of ``method`` (a code of :mod:`gravturn.series.job`), with the workspace ``W``
    (``NWORK`` rows; row 2 the speed series)."""
    if method == METHOD_III:
        method3.coefficients(s, y, order, prm, C, W)
    elif method == METHOD_I:
        method1.coefficients(s, y, order, prm, C, W)
    elif method == METHOD_II:
        method2.coefficients(s, y, order, prm, C, W)
    elif method == RAIL:
        liftoff.rail_coefficients(s, y, order, prm, C, W)
    else:
        liftoff.rest_coefficients(s, y, order, prm, C, W)
