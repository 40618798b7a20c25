"""The second derivatives of an independent flight's end by central differences, for the
second-order sensitivity tests: one helper instead of a copy in each test file."""

import numpy as np


def mixed_difference(end, ha: float, hb: float, same: bool, levels: int = 2) -> np.ndarray:
    """``d2(end)/da db`` of ``end(da, db)`` (the end quantities with the keys moved by ``da``
    and ``db``) by the four-point mixed difference (``same``: one key twice, the three-point
    second difference in ``da``) at steps ``h``, ``h/2`` (and ``h/4`` with ``levels=3``),
    Richardson-extrapolated (error O(h^4), or O(h^6))."""
    def D(s):
        if same:
            return (end(s * ha, 0.0) - 2.0 * end(0.0, 0.0) + end(-s * ha, 0.0)) / (s * ha) ** 2
        return (end(s * ha, s * hb) - end(s * ha, -s * hb) - end(-s * ha, s * hb)
                + end(-s * ha, -s * hb)) / (4.0 * s * s * ha * hb)
    if levels == 2:
        return (4.0 * D(0.5) - D(1.0)) / 3.0
    d1, d2, d4 = D(1.0), D(0.5), D(0.25)
    return (16.0 * (4.0 * d4 - d2) / 3.0 - (4.0 * d2 - d1) / 3.0) / 15.0
