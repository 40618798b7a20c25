"""The flight and its sensitivities -- the plain step loop's flight, the keys' tangents carried
over its segments (:mod:`.tangent_flight`) -- and the total derivatives of the end quantities: the sensitivities at the end time, plus
the motion of the end itself -- the burn time, or the ground-impact time
``dt_e/dp = -(dz/dp)/(dz/dt)`` or a terminal event's (:mod:`.event_sensitivity`) -- and of the
launch time; the same at every event the flight locates.

For the state ``y`` at the end ``tau`` (time since launch) of a flight,
``dy/dk = S_k + f(tau, y) dtau/dk`` (``S_k = dy/dk`` at fixed ``tau``, the key's tangent
column; ``f`` eq (1)), with ``dtau/dk`` the burn time's derivative at burn-out and
``-(S_k)_z/w`` at the ground.
"""

from __future__ import annotations

import functools
from typing import Sequence

import numpy as np

from ..errors import IntegrationError
from ..layout import I_C
from ..prepared import PreparedRun, fly_prepared
from ..series import continuation as cont
from ..series.formulations import method_iii
from ..series.kernels import rate
from ..series.tangents import end_rows as tangent_rows
from .event_sensitivity import (GROUND_ROW, SPEED_ZERO_ROW, EventPoint, crossing_motion,
                                crossings, event_table, on_surface, row_gradient,
                                row_names)
from .keys import KeyChain
from .tangent_flight import TangentPlan, seeds_of, split
from .orbit_rows import EARTH_PARAMS, with_orbit

__all__ = ["QUANTITIES", "QUANTITY_UNITS", "end_row", "end_rows", "flight_jacobians",
           "key_matrix", "key_motion", "on_ground", "plain_flight", "point_jacobian",
           "tangent_plan", "variational_of"]

#: The end quantities, in the rows of a Jacobian.
QUANTITIES = ("t", "x", "z", "u", "w", "speed", "gamma_deg", "mass")
#: Their units.
QUANTITY_UNITS = {"t": "s", "x": "m", "z": "m", "u": "m/s", "w": "m/s", "speed": "m/s",
                  "gamma_deg": "deg", "mass": "kg"}

_Z = np.array([0.0, 1.0, 0.0, 0.0])  # the gradient of the ground's z = 0


@functools.lru_cache(maxsize=64)
def variational_of(wrt: tuple[str, ...]):
    """Method III augmented with the variational equations of ``wrt`` (the layout of the
    compiled kernel's state)."""
    from ..engine.variational import variational
    # (the rows are the same on either earth; the round earth's formulation names mu, R, om)
    return variational(method_iii(round_earth=bool({"mu", "R", "om"} & set(wrt))), wrt)


def key_matrix(chains: Sequence[KeyChain], wrt: Sequence[str]) -> np.ndarray:
    """``Q[i, k] = d(wrt[i])/d(key k)``: the chain rule from the keys to the kernel's
    quantities."""
    Q = np.zeros((len(wrt), len(chains)))
    row = {q: i for i, q in enumerate(wrt)}
    for k, ch in enumerate(chains):
        for name, d in ch.internal:
            Q[row[name], k] += d
    return Q


def end_row(status: int, n: int, EVR: np.ndarray) -> int:
    """The event-table row of the terminal event that ended the step loop's flight (its
    status, step count and recorded events): the ground's, or an event of the case or the
    caller's; -1 at burn-out (the arc's end); an IntegrationError for any other end."""
    row = int(EVR[-1, 0]) if status == cont.EVENT and EVR.shape[0] > 0 else -1
    if (status != cont.DONE and row < 0) or row == SPEED_ZERO_ROW:
        raise IntegrationError(f"the flight ended with status code {int(status)} after "
                               f"{int(n)} steps, neither at burn-out nor on the ground nor at "
                               f"a terminal event: no derivatives of its end")
    return row


def on_ground(status: int, n: int, EVR: np.ndarray) -> bool:
    """Whether the step loop's flight (its status, step count and recorded events) ended on
    the ground (else at burn-out or a terminal event, :func:`end_row`); an IntegrationError
    for any other end."""
    return end_row(status, n, EVR) == GROUND_ROW


def plain_flight(run: PreparedRun, evt: np.ndarray, flown: tuple | None = None) -> tuple:
    """The plain flight of ``run`` with the event table ``evt`` (or its kernel call ``flown``,
    :func:`gravturn.prepared.fly_prepared`, made already): ``(status, n, BLOCK, tau, y,
    EVR)``, ``y`` the state at the end."""
    st, n, B, tau, x, z, u, w, EVR = fly_prepared(run, evt) if flown is None else flown
    return st, n, B, float(tau), np.array([x, z, u, w], dtype=float), EVR


def flight_jacobians(run: PreparedRun, chains: Sequence[KeyChain], events: Sequence,
                     flight: tuple | None = None, plan: tuple | None = None
                     ) -> tuple[int, np.ndarray, list[EventPoint]]:
    """The end of the flight of ``run`` (method III, one stage, a regular start) with
    ``events`` (the case's and the caller's :class:`gravturn.Event`) and the total
    derivatives of its end quantities with respect to the keys of ``chains``: ``(end,
    jacobian, points)`` -- the event-table row of
    the terminal event that ended it (-1: burn-out), the total derivatives of the end, and
    those at every located event (:mod:`.event_sensitivity`; the terminal one last).
    ``flight``: the plain flight (:func:`plain_flight`) with these events, if flown already;
    the keys' tangents ride on its segments (:mod:`.tangent_flight`); ``plan``: their
    :func:`tangent_plan`, if made already."""
    if flight is None:
        # (the run's own table where it holds the always-on events only: the same rows)
        evt = run.events if not events and run.events.shape[0] == SPEED_ZERO_ROW + 1 else \
            event_table(events, run.prm)
        flight = plain_flight(run, evt)
    st, n, B, tau, y, EVR = flight
    row = end_row(st, n, EVR)
    tplan, motion = tangent_plan(run, chains) if plan is None else plan
    tg = tplan.sweep((B, n))
    grad = None if row < 0 else row_gradient(events, row, y)
    jac = point_jacobian(run.t0, run.prm, chains, (tau, y, tg.end), grad, motion)
    points = []
    for c in crossings(tg.block, EVR, row_names(events)):
        yc = c.Y[:4]
        points.append(EventPoint(c.row, point_jacobian(
            run.t0, run.prm, chains, (c.s, yc, split(c.Y[4:], len(chains))),
            row_gradient(events, c.row, yc), motion)))
    return row, jac, points


def tangent_plan(run: PreparedRun, chains: Sequence[KeyChain]) -> tuple:
    """``(TangentPlan, key_motion)`` of the keys of ``chains`` on the flight of ``run``: what
    :func:`flight_jacobians` makes before its sweep, to be made once for many flights."""
    return (TangentPlan(run.code, run.order, run.prm, run.y_a,
                        lambda index: seeds_of(chains, index)), key_motion(chains))


def point_jacobian(t0: float, prm: np.ndarray, chains: Sequence[KeyChain], at: tuple,
                   grad: np.ndarray | None, motion: tuple | None = None) -> np.ndarray:
    """The total derivatives of :data:`QUANTITIES` (on a round earth and the orbit rows) of a
    one-stage flight launched at ``t0`` with the packed parameters ``prm``, at ``at = (tau, y,
    dy)``, ``dy[:, k] = dy/d(key k)`` at the
    fixed time ``tau``: the end of the burn (``grad`` None: the burn time moves it) or the
    crossing of an event function of gradient ``grad`` (its time moves by
    :func:`~.event_sensitivity.crossing_motion`); on a round earth the rows of
    :data:`~.orbit_rows.ORBIT_ROWS` below (:func:`~.orbit_rows.with_orbit`); ``motion``:
    :func:`key_motion` of ``chains``, if made already."""
    tau, y, dy = at
    burn, start, d_m0, d_c, d_earth = key_motion(chains) if motion is None else motion
    f = rate(cont.METHOD_III, tau, y, prm)
    dtau = burn if grad is None else crossing_motion(grad, dy, f)
    dy = on_surface(grad, dy + f[:, None] * dtau)
    rows = tangent_rows(start + dtau, y, dy, d_m0 - tau * d_c - float(prm[I_C]) * dtau)
    # (on a round earth the orbit rows below: the earth keys move mu, R, om directly too)
    return with_orbit(rows, y, dy, prm, d_earth)


def key_motion(chains: Sequence[KeyChain]) -> tuple[np.ndarray, ...]:
    """``(burn, start, d_m0, d_c, d_earth)``: for each key of ``chains`` the motion of the
    burn time and of the launch time, its derivatives of the launch mass and of the mass
    flow, and (3 rows) of the earth's ``mu``, ``R``, ``om``
    (:data:`~.orbit_rows.EARTH_PARAMS`)."""
    return (np.array([ch.burn for ch in chains]), np.array([ch.start for ch in chains]),
            np.array([_moved(ch, "m0") for ch in chains]),
            np.array([_moved(ch, "c") for ch in chains]),
            np.array([[_moved(ch, p) for ch in chains] for p in EARTH_PARAMS]).reshape(
                len(EARTH_PARAMS), len(chains)))


def _moved(chain: KeyChain, name: str) -> float:
    """``d(name)/d(key)`` of the key of ``chain`` (0 where it does not move ``name``)."""
    return sum(d for q, d in chain.internal if q == name)


def end_rows(dt: np.ndarray, y: np.ndarray, dy: np.ndarray, dmass) -> np.ndarray:
    """The rows of :data:`QUANTITIES` of a Jacobian: the end time's ``dt``, the state's
    ``dy`` (4 rows), the speed's and the path angle's from them at the end state ``y``, the
    mass's ``dmass`` (:func:`gravturn.series.tangents.end_rows`, compiled)."""
    k = dy.shape[1]
    return tangent_rows(_vector(dt, k), np.asarray(y, dtype=np.float64),
                        np.ascontiguousarray(dy, dtype=np.float64), _vector(dmass, k))


def _vector(a, k: int) -> np.ndarray:
    """``a`` (a number or ``k`` numbers) as a float64 array of ``k``."""
    a = np.asarray(a, dtype=np.float64)
    return a if a.shape == (k,) else np.broadcast_to(a, (k,)).copy()
