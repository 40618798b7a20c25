"""The numerical reference: eq (1) integrated by scipy's DOP853, behind one private facade.

Used as ``method="numeric"`` and as the check of the series methods by another integrator:
its right-hand side is generated from the same formulations as the series kernels (the order-1
coefficients of the arc's kernel, :func:`make_rhs`), so it checks the series and the step
control, not the equations (the tests hold those against eq (1) written by hand).  Events are
scipy event functions built by :mod:`gravturn.events` (ground impact, speed zero, the user's).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .layout import I_RCOS, I_RSIN, I_RX, I_RZ, I_T0

__all__ = ["integrate_arc", "ReferenceResult", "MIN_RTOL"]

#: The smallest rtol DOP853 takes (scipy refuses less than 100 machine epsilons): the floor of
#: every numeric run (simulate, the comparison's reference, the two-point shooting check).
MIN_RTOL = 2.3e-14


@dataclass(frozen=True)
class ReferenceResult:
    """Outcome of a reference integration (times in s, states (x, z, u, w) in SI)."""

    status: str           # "done" | "event" (a terminal event) | "failed"
    t_end: float
    y_end: np.ndarray
    sol: Any              # scipy OdeSolution (dense output), or None
    t_steps: np.ndarray
    message: str
    nfev: int
    t_events: list


def make_rhs(prm: np.ndarray, rail: bool = False):
    """Eq (1) as a scipy right-hand side ``f(s, y)`` of the arc with packed parameters
    ``prm`` in its local time ``s`` (since ``prm``'s ``t0``): free flight, or on a launch rail
    (``rail``: the motion along ``e(gamma0)``, the rate of the speed the component along it of
    eq (1)).  Generated from the one definition of the equations, as every kernel is: the
    order-1 coefficients of the arc's formulation
    (:func:`gravturn.series.kernels.rate_function`)."""
    from .series.job import METHOD_III, RAIL
    from .series.kernels import rate_function
    return rate_function(RAIL if rail else METHOD_III, prm)


def rail_event(etype: int, level: float, direction: float, prm: np.ndarray):
    """scipy event function for a rail release (speed or distance), a kick speed or an
    altitude (a layer boundary)."""
    from .series.continuation import EV_ALTITUDE, EV_SPEED
    cr, sr, x0, z0 = (float(prm[i]) for i in (I_RCOS, I_RSIN, I_RX, I_RZ))
    if etype == EV_SPEED:
        def f(t, y):
            return math.hypot(y[2], y[3]) - level
    elif etype == EV_ALTITUDE:  # (a boundary of the standard atmosphere's layers)
        def f(t, y):
            return y[1] - level
    else:
        def f(t, y):
            return (y[0] - x0) * cr + (y[1] - z0) * sr - level
    f.terminal = True
    f.direction = direction
    return f


def integrate_arc(prm: np.ndarray, *, t0: float, y0: np.ndarray, t_end: float, rtol: float,
                  atol: float, events: list | None = None, rail: bool = False) -> ReferenceResult:
    """Integrate one arc with packed parameters ``prm`` (free flight or on a rail)."""
    from scipy.integrate import solve_ivp

    # integrate in time local to the arc start prm[I_T0]: full precision at any epoch
    ta = float(prm[I_T0])
    loc = prm.copy()
    loc[I_T0] = 0.0
    f = make_rhs(loc, rail)
    ev = [_shifted(e, ta) for e in events] if events else None
    with np.errstate(all="ignore"):
        sol = solve_ivp(f, (t0 - ta, t_end - ta), np.asarray(y0, dtype=float), method="DOP853",
                        rtol=rtol, atol=atol, dense_output=True, events=ev)
    return _result(sol, ta)


def _shifted(fn, ta: float):
    def g(t, y):
        return fn(t + ta, y)
    g.terminal = getattr(fn, "terminal", False)
    g.direction = getattr(fn, "direction", 0.0)
    return g


class _ShiftedSolution:
    """Dense output of a local-time solution, called with absolute times."""

    def __init__(self, sol, ta: float):
        self.sol = sol
        self.ta = ta

    def __call__(self, t):
        return self.sol(np.asarray(t, dtype=float) - self.ta)


def _result(sol, ta: float = 0.0) -> ReferenceResult:
    y_end = sol.y[:, -1]
    t_events = [np.asarray(te) + ta for te in sol.t_events] if sol.t_events is not None else []
    # no interpolant without a completed step
    dense = None if sol.sol is None or len(sol.t) < 2 else \
        (sol.sol if ta == 0.0 else _ShiftedSolution(sol.sol, ta))
    ts = sol.t + ta
    if sol.status == -1 or not np.all(np.isfinite(y_end)):
        return ReferenceResult("failed", float(ts[-1]), y_end, dense, ts, sol.message,
                               sol.nfev, t_events)
    status = "event" if sol.status == 1 else "done"
    return ReferenceResult(status, float(ts[-1]), y_end, dense, ts, sol.message, sol.nfev,
                           t_events)


