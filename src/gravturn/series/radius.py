"""Radius-of-convergence estimates from a block of Taylor coefficients.

Two classical estimators:

* the root test, ``rho ~ |c_n|^(-1/n)`` on the last coefficients (robust, converges slowly);
* Domb-Sykes: the ratios ``r_n = c_n / c_{n-1}`` of a series whose nearest singularity is a real
  branch point behave as ``r_n = (1/s)(1 - (1 + beta)/n)``; a straight line through the last two
  ratios against ``1/n`` extrapolated to ``1/n = 0`` gives ``1/s``.  It converges fast and is used
  when the ratios have a consistent sign (a real nearest singularity); otherwise the root test.

The seed vehicle started at 50 m/s and 80 deg has its nearest singularity at t = -4.93 s (the
backward trajectory reaches v = 0); Domb-Sykes recovers it from order 15, the root test gives ~9.7 s.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["root_test", "domb_sykes", "estimate"]


def root_test(c: np.ndarray) -> float:
    """``min(|c_n|^(-1/n))`` over the last two nonzero coefficients (inf if all vanish)."""
    n = len(c) - 1
    best = math.inf
    for j in (n - 1, n):
        if j >= 1 and c[j] != 0.0 and math.isfinite(c[j]):
            best = min(best, abs(c[j]) ** (-1.0 / j))
    return best


def domb_sykes(c: np.ndarray) -> float | None:
    """Domb-Sykes extrapolation from the last three coefficients; None when not applicable."""
    n = len(c) - 1
    if n < 3 or c[n] == 0.0 or c[n - 1] == 0.0 or c[n - 2] == 0.0:
        return None
    ra, rb = c[n - 1] / c[n - 2], c[n] / c[n - 1]
    if not (math.isfinite(ra) and math.isfinite(rb)) or (ra > 0) != (rb > 0):
        return None
    slope = (ra - rb) / (1.0 / (n - 1) - 1.0 / n)
    r0 = rb - slope / n
    if r0 == 0.0 or (r0 > 0) != (rb > 0) or not math.isfinite(r0):
        return None
    return 1.0 / abs(r0)


def estimate(C: np.ndarray) -> float:
    """Radius estimate of a coefficient block ``C[i, n]`` (rows = components): the smallest
    Domb-Sykes value over the components where it applies, else the smallest root test."""
    ds = [d for d in (domb_sykes(row) for row in C) if d is not None]
    if ds:
        return min(ds)
    return min(root_test(row) for row in C)
