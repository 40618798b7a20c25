"""The flight augmented with its sensitivities, flown to its end by the one-trajectory step
loop, and the total derivatives of the end quantities: the sensitivities at the end time, plus
the motion of the end itself -- the burn time, or the ground-impact time
``dt_e/dp = -(dz/dp)/(dz/dt)`` or a terminal event's (:mod:`.event_sensitivity`) -- and of the
launch time; the same at every event the flight locates.

For the state ``y`` at the end ``tau`` (time since launch) of a flight of parameters ``q``,
``dy/dk = S dq/dk + f(tau, y) dtau/dk`` (``S = dy/dq`` at fixed ``tau``, ``f`` eq (1)), with
``dtau/dk`` the burn time's derivative at burn-out and ``-(S_z dq/dk)/w`` at the ground.
"""

from __future__ import annotations

import functools
import math
from typing import Sequence

import numpy as np

from ..dynamics import rhs
from ..errors import IntegrationError
from ..layout import I_C, I_MU
from ..prepared import PreparedRun
from ..series import continuation as cont
from ..series import warmup
from ..series.formulations import method_iii
from ..series.formulations import ROUND
from ..series.kernels import variational_kernel_address
from .event_sensitivity import (GROUND_ROW, SPEED_ZERO_ROW, EventPoint, crossing_motion,
                                crossings, event_table, row_gradient)
from .keys import KeyChain
from .orbit_rows import EARTH_PARAMS, with_orbit

__all__ = ["QUANTITIES", "QUANTITY_UNITS", "columns_of", "end_jacobian", "end_row", "end_rows",
           "flight_jacobians", "key_matrix", "on_ground", "point_jacobian", "total_jacobian",
           "variational_of"]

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


def columns_of(var, Y: np.ndarray) -> np.ndarray:
    """``S[:, i] = dy/d(var.wrt[i])``, shape (4, len(var.wrt)), from the augmented state
    ``Y`` of the variational system ``var``."""
    return np.column_stack([Y[list(var.rows(j))] for j in range(len(var.wrt))])


def _fly(run: PreparedRun, wrt: tuple[str, ...], evt: np.ndarray):
    """The augmented flight of ``run`` with the event table ``evt``: ``(status, n, BLOCK, tau,
    Y, EVR)`` of the step loop, ``Y`` the augmented state at the end (the plain state's
    rows only, and its plain loop, when ``wrt`` names nothing)."""
    if not wrt:
        st, n, B, tau, x, z, u, w, EVR = cont.propagate(run.kernel, run.code, run.ys, run.prm,
                                                        run.job, evt)
        return st, n, B, float(tau), np.array([x, z, u, w], dtype=float), EVR
    var = variational_of(wrt)
    # (method III's kernel on the earth of the arc: the same state rows either way)
    kernel = variational_kernel_address(ROUND if run.prm[I_MU] else cont.METHOD_III,
                                        run.order, wrt)
    warmup.state_loop(run.order)
    st, n, B, tau, Y, EVR = cont.propagate_state(kernel, run.code, var.initial_state(run.y_a),
                                                 run.prm, run.job, evt)
    return st, n, B, float(tau), Y, EVR


def _split(wrt: tuple[str, ...], Y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The state and ``S`` (4 x len(wrt)) of an augmented state ``Y`` (:func:`_fly`)."""
    S = columns_of(variational_of(wrt), Y) if wrt else np.zeros((4, 0))
    return np.array(Y[:4]), S


def end_jacobian(run: PreparedRun, chains: Sequence[KeyChain], wrt: tuple[str, ...]
                 ) -> tuple[bool, np.ndarray]:
    """The end of the flight of ``run`` (method III, one stage, a regular start; no event
    besides the ground) and the total derivatives of :data:`QUANTITIES` with respect to the
    keys of ``chains``.

    Returns
    -------
    ground : bool
        The flight ended on the ground (else at burn-out).
    jacobian : ndarray, shape (8, len(chains))
        ``d(quantity)/d(key)``.
    """
    row, jac, _ = flight_jacobians(run, chains, wrt, ())
    return row == GROUND_ROW, jac


def flight_jacobians(run: PreparedRun, chains: Sequence[KeyChain], wrt: tuple[str, ...],
                     events: Sequence) -> tuple[int, np.ndarray, list[EventPoint]]:
    """:func:`end_jacobian` of the flight of ``run`` with ``events`` (the case's and the
    caller's :class:`gravturn.Event`): ``(end, jacobian, points)`` -- the event-table row of
    the terminal event that ended it (-1: burn-out), the total derivatives of the end, and
    those at every located event (:mod:`.event_sensitivity`; the terminal one last)."""
    # (the run's own table where it holds the always-on events only: the same rows, built once)
    evt = run.events if not events and run.events.shape[0] == SPEED_ZERO_ROW + 1 else \
        event_table(events, run.prm)
    st, n, B, tau, Y, EVR = _fly(run, wrt, evt)
    row = end_row(st, n, EVR)
    y, S = _split(wrt, Y)
    grad = None if row < 0 else row_gradient(events, row, y)
    jac = point_jacobian(run.t0, run.prm, chains, wrt, (tau, y, S), grad)
    points = []
    for c in crossings(B, EVR):
        yc, Sc = _split(wrt, c.Y)
        points.append(EventPoint(c.row, point_jacobian(run.t0, run.prm, chains, wrt,
                                                       (c.s, yc, Sc),
                                                       row_gradient(events, c.row, yc))))
    return row, jac, points


def total_jacobian(t0: float, prm: np.ndarray, chains: Sequence[KeyChain],
                   wrt: tuple[str, ...], end: tuple) -> np.ndarray:
    """The total derivatives, shape (8, len(chains)), of :data:`QUANTITIES` at the ``end =
    (ground, tau, y, S)`` of a one-stage flight launched at ``t0`` with the packed parameters
    ``prm`` (``S[:, i] = dy/d(wrt[i])`` at the fixed end time ``tau`` since launch): the
    sensitivities plus the motion of the end and of the launch (module docstring)."""
    ground, tau, y, S = end
    return point_jacobian(t0, prm, chains, wrt, (tau, y, S), _Z if ground else None)


def point_jacobian(t0: float, prm: np.ndarray, chains: Sequence[KeyChain],
                   wrt: tuple[str, ...], at: tuple, grad: np.ndarray | None) -> np.ndarray:
    """:func:`total_jacobian` at ``at = (tau, y, S)``: the end of the burn (``grad`` None: the
    burn time moves it) or the crossing of an event function of gradient ``grad`` (its time
    moves by :func:`~.event_sensitivity.crossing_motion`); on a round earth the rows of
    :data:`~.orbit_rows.ORBIT_ROWS` below (:func:`~.orbit_rows.with_orbit`)."""
    tau, y, S = at
    Q = key_matrix(chains, wrt)
    dy = S @ Q  # at the fixed time
    f = np.empty(4)
    rhs(t0 + tau, y, prm, f)
    dtau = np.array([ch.burn for ch in chains]) if grad is None else crossing_motion(grad, dy, f)
    dy = dy + np.outer(f, dtau)
    row = {q: i for i, q in enumerate(wrt)}
    d_m0 = Q[row["m0"]] if "m0" in row else 0.0
    d_c = Q[row["c"]] if "c" in row else 0.0
    c = float(prm[I_C])
    rows = end_rows(np.array([ch.start for ch in chains]) + dtau, y, dy,
                    d_m0 - tau * d_c - c * dtau)
    # (on a round earth the orbit rows below: the earth keys move mu, R, om directly too)
    d_earth = np.array([Q[row[p]] if p in row else np.zeros(len(chains)) for p in EARTH_PARAMS])
    return with_orbit(rows, y, dy, prm, d_earth)


def end_rows(dt: np.ndarray, y: np.ndarray, dy: np.ndarray, dmass) -> np.ndarray:
    """The rows of :data:`QUANTITIES` of a Jacobian: the end time's ``dt``, the state's
    ``dy`` (4 rows), the speed's and the path angle's from them at the end state ``y``, the
    mass's ``dmass``."""
    u, w = y[2], y[3]
    v2 = u * u + w * w
    return np.vstack([dt, dy, (u * dy[2] + w * dy[3]) / math.sqrt(v2),
                      (u * dy[3] - w * dy[2]) / v2 * (180.0 / math.pi), dmass])
