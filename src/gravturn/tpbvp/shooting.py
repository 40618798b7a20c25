"""Shooting: the targets met by the burn-out map alone, by Brent on one free parameter or damped
Newton on several; with the numerical integrator it is the reference every root is checked by.
"""

from __future__ import annotations

import math
from typing import Callable, Sequence

import numpy as np

from .burnout_map import BurnoutMap
from .problem import Target, target_residual

__all__ = ["brent", "shoot", "reference_1d", "agrees"]


def brent(f: Callable[[float], float], a: float, b: float) -> float:
    """The root of ``f`` in ``[a, b]`` (scipy ``brentq``, to 1e-13 of the bracket's size);
    ValueError without a sign change."""
    from scipy.optimize import brentq
    return float(brentq(f, a, b, xtol=1e-13 * max(abs(a), abs(b), 1.0), rtol=1e-15,
                        maxiter=200))


def _shoot_1d(bmap: BurnoutMap, target: Target, a: float, b: float) -> float | None:
    """The root in ``[a, b]``, or None (no sign change, or a flight that does not reach the end)."""
    def f(p):
        v = bmap.value([p], target.quantity)
        if not math.isfinite(v):
            raise ValueError
        return target.miss(v)
    try:
        fa, fb = f(a), f(b)
        if fa == 0.0:
            return a
        if fb == 0.0:
            return b
        if (fa > 0) == (fb > 0):
            return None
        return brent(f, a, b)
    except ValueError:
        return None


def _refine_tangent(bmap: BurnoutMap, target: Target, p0: float, lo: float,
                    hi: float) -> float | None:
    """A double root (target at an extremum): the extremum of the map near p0."""
    from scipy.optimize import minimize_scalar
    v0 = bmap.value([p0], target.quantity)
    if not math.isfinite(v0):
        return None
    sense = 1.0 if v0 >= target.value else -1.0
    r = minimize_scalar(lambda p: sense * bmap.value([p], target.quantity), bounds=(lo, hi),
                        method="bounded", options={"xatol": 1e-13 * max(abs(p0), 1.0)})
    if abs(sense * r.fun - target.value) <= 1e-9 * max(abs(target.value), 1.0):
        return float(r.x)
    return None


def reference_1d(bmap: BurnoutMap, target: Target, bracket: tuple[float, float],
                 p: float) -> float | None:
    """The root of one free parameter by shooting with ``bmap`` in ``bracket`` (for a
    tangential root ``(a, a)``, the extremum within 1e-6 of the range around ``p``); None if it
    finds none."""
    a, b = bracket
    if a != b:
        return _shoot_1d(bmap, target, a, b)
    fp = bmap.free[0]
    lo, hi = max(fp.lo, a - 1e-6 * fp.width), min(fp.hi, a + 1e-6 * fp.width)
    return _refine_tangent(bmap, target, p, lo, hi)


def shoot(bmap: BurnoutMap, targets: Sequence[Target], p0, max_iter=50
          ) -> tuple[np.ndarray | None, float]:
    """Damped Newton on the targets alone (k targets, k parameters) with FD Jacobian."""
    free = bmap.free
    k = len(free)
    lo = np.array([f.lo for f in free])
    hi = np.array([f.hi for f in free])

    def F(p):
        s = bmap.state(p)
        return None if s is None else target_residual(targets, s)
    p = np.array(p0, float)
    r = F(p)
    if r is None:
        return None, math.inf
    for _ in range(max_iter):
        if np.max(np.abs(r)) < 1e-13:
            break
        J = np.empty((k, k))
        for j in range(k):
            h = 1e-7 * max(free[j].width, 1e-3)
            pj = p.copy()
            pj[j] = pj[j] + h if pj[j] + h <= hi[j] else pj[j] - h
            rj = F(pj)
            if rj is None:
                return None, math.inf
            J[:, j] = (rj - r) / (pj[j] - p[j])
        try:
            d = np.linalg.solve(J, -r)
        except np.linalg.LinAlgError:
            return None, math.inf
        lam, ok = 1.0, False
        for _ in range(30):
            pn = np.clip(p + lam * d, lo, hi)
            rn = F(pn)
            if rn is not None and np.max(np.abs(rn)) < np.max(np.abs(r)):
                ok = True
                break
            lam *= 0.5
        if not ok:
            break
        p, r = pn, rn
    return p, float(np.max(np.abs(r)))


def agrees(p: Sequence[float], ref: Sequence[float]) -> bool:
    """Whether two solutions agree to 1e-8 (relative, absolute below 1)."""
    return all(abs(a - b) <= 1e-8 * max(abs(a), 1.0) for a, b in zip(p, ref))

