"""The numerical reference: eq (1) integrated by scipy's DOP853, behind one private facade.

Used as ``method="numeric"`` and as the check of the series methods by another integrator:
its right-hand side is generated from the same formulations as the series kernels (the order-1
coefficients of the arc's kernel, :func:`make_rhs`), so it checks the series and the step
control, not the equations (the tests hold those against eq (1) written by hand).  Events are
scipy event functions built by :mod:`gravturn.events` (ground impact, speed zero, the user's).
"""

from __future__ import annotations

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
    """Outcome of a reference integration (times in s, absolute; states (x, z, u, w) in m and
    m/s).

    Attributes
    ----------
    status : str
        ``"done"`` (``t_end`` reached), ``"event"`` (a terminal event) or ``"failed"``
        (scipy's failure, or a non-finite end state).
    t_end : float
        The time the integration stopped.
    y_end : ndarray, shape (4,)
        The state there.
    sol : callable or None
        The dense output ``sol(t) -> ndarray (4,)`` or ``(4, len(t))``, or None without a
        completed step.
    t_steps : ndarray
        The times of the accepted steps, the start included.
    message : str
        scipy's message.
    nfev : int
        The right-hand side's evaluations.
    t_events : list of ndarray
        The times of each event function's roots, in the order of the ``events`` given.
    """

    status: str           # "done" | "event" (a terminal event) | "failed"
    t_end: float
    y_end: np.ndarray
    sol: Any              # scipy OdeSolution (dense output), or None
    t_steps: np.ndarray
    message: str
    nfev: int
    t_events: list


def make_rhs(prm: np.ndarray, rail: bool = False):
    """Eq (1) as a scipy right-hand side of an arc, in its local time.

    Generated from the one definition of the equations, as every kernel is: the order-1
    coefficients of the arc's formulation (:func:`gravturn.series.kernels.rate_function`).

    Parameters
    ----------
    prm : ndarray, shape (N_PARAMS,)
        The arc's packed parameters (:func:`gravturn.dynamics.pack`); its earth, air and
        schedule are read from their slots.
    rail : bool
        On a launch rail: the motion along ``e(gamma0)``, the rate of the speed the component
        of eq (1) along it.  Default free flight (method III's formulation).

    Returns
    -------
    f : callable
        ``f(s, y) -> ndarray (4,)``: ``(x', z', u', w')`` (m/s, m/s^2) of the state ``y =
        (x, z, u, w)`` at the local time ``s = t - t0`` (s, ``t0`` the slot ``I_T0`` of
        ``prm``).
    """
    from .series.job import METHOD_III, RAIL
    from .series.kernels import rate_function
    return rate_function(RAIL if rail else METHOD_III, prm)


def rail_event(etype: int, level: float, direction: float, prm: np.ndarray):
    """A terminal scipy event function of the end of a constrained phase or of a layer.

    Parameters
    ----------
    etype : int
        ``EV_SPEED`` (:mod:`gravturn.series.continuation`): the speed ``|v| = level``
        (a release or kick speed); ``EV_ALTITUDE``: ``z = level`` (a boundary of the
        standard atmosphere's layers); any other: the distance along the rail from its
        foot, ``(x - x0, z - z0) . e(gamma0) = level`` (a release distance).
    level : float
        The level, m/s or m.
    direction : float
        scipy's crossing direction (``+1``: upward only, ``0``: either).
    prm : ndarray, shape (N_PARAMS,)
        Packed parameters with the rail's direction and foot (slots ``I_RCOS``, ``I_RSIN``,
        ``I_RX``, ``I_RZ``: :func:`gravturn.flight.launch.rail_prm`).

    Returns
    -------
    f : callable
        ``f(t, y) -> float``, zero at the event, with ``terminal = True`` and ``direction``
        set.
    """
    from .events import scipy_function
    from .series.continuation import EV_ALTITUDE, EV_RAIL_DISTANCE, EV_SPEED
    rail = tuple(float(prm[i]) for i in (I_RCOS, I_RSIN, I_RX, I_RZ))
    # (the altitude: a boundary of the standard atmosphere's layers; the speed: the norm of
    # the velocity, which on the constrained rail is along it -- the series rail's
    # along-rail speed, event_functions.ON_RAIL, while that is not negative)
    etype = etype if etype in (EV_SPEED, EV_ALTITUDE) else EV_RAIL_DISTANCE
    return scipy_function(etype, level, True, direction, rail)


def integrate_arc(prm: np.ndarray, *, t0: float, y0: np.ndarray, t_end: float, rtol: float,
                  atol: float, events: list | None = None, rail: bool = False) -> ReferenceResult:
    """Integrate one arc by DOP853 from ``t0`` to ``t_end`` or a terminal event.

    The integration runs in the arc's local time (since its start, the slot ``I_T0`` of
    ``prm``), for full precision at any epoch; the times given and returned are absolute.

    Parameters
    ----------
    prm : ndarray, shape (N_PARAMS,)
        The arc's packed parameters (:func:`gravturn.dynamics.pack`).
    t0, t_end : float
        The start and end times, s (absolute).
    y0 : array_like, shape (4,)
        The state ``(x, z, u, w)`` at ``t0``, m and m/s.
    rtol, atol : float
        DOP853's tolerances (``rtol`` not below :data:`MIN_RTOL`, which scipy refuses).
    events : list of callable, optional
        scipy event functions ``e(t, y)`` of the absolute time (their ``terminal`` and
        ``direction`` attributes kept), e.g. :func:`gravturn.events.scipy_functions`'s.
    rail : bool
        The motion on a launch rail (:func:`make_rhs`).

    Returns
    -------
    ReferenceResult
        A failure is its status ``"failed"``, not an exception.
    """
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


