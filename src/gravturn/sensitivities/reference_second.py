"""Second derivatives by the numeric reference (``gt.sensitivity(..., method="numeric",
order=2)``): the second-order variational equations integrated by scipy's DOP853 arc by arc,
composed as method III's arcs are (:func:`.second_arcs.arcs_hessian`, its formulas).

The right-hand side is the engine's second-order augmented system -- the variational system
of the first-order variational system of the arc's formulation (method III on either earth,
an arc of a linear schedule, a thrust loss in the exponential air: :func:`.second_arcs.code_of`)
for the kernel quantities ``q`` the keys move
(:func:`gravturn.series.kernels.second_variational_kernel_address`) -- at order 1: its coefficients of order 1 are the derivative of ``Y = (y, S_i = dy/dq_i, dY/dq_j)``
whose ``S_i`` blocks of the ``j``-th are ``H_ij = d^2y/dq_i dq_j``.  Each arc is flown in its
local time from its start state to its planned end, to the ground ``z = 0`` or to a terminal
event (DOP853 events, the plain numeric flight's functions and crossings); :func:`fly_second` returns what method III's
:func:`.second.fly_second` does, so that :func:`.second_arcs.arcs_hessian` composes either.

Tolerances: rtol as the first-order reference's (``max(tol, MIN_RTOL)``); atol
:func:`.reference.sensitivity_atol`'s on ``y`` and the ``S_i`` (``tol``, ``tol / max(|q_i|,
1)``) and, on the block of ``d/dq_j``, that divided by ``max(|q_j|, 1)`` (``H_ij`` held to
``tol / (max(|q_i|, 1) max(|q_j|, 1))``: the state's displacement ``q_i q_j H_ij`` under a
change of both by their own size within the state's tolerance).
"""

from __future__ import annotations

from typing import Callable, Sequence

import numpy as np

from .._reference import MIN_RTOL
from ..errors import IntegrationError
from ..layout import I_ATM
from ..engine.taylor import System
from ..series.formulations import FORMULATIONS
from ..series.kernels import second_variational_kernel_address
from .event_sensitivity import GROUND_ROW, SPEED_ZERO_ROW
from .reference import kernel_rhs, sensitivity_atol
from .reference_events import event_crossings, on_rail, scipy_events
from .second import second_blocks, second_system
from .second_layers import fly_layered

__all__ = ["second_atol", "fly_second", "fly_rail_second", "RELEASED", "numeric_piece",
           "reference_second_flyer"]


def second_atol(tol: float, prm: np.ndarray, y_a: np.ndarray, wrt: tuple[str, ...],
                base: System | None = None) -> np.ndarray:
    """The absolute tolerance of each row of the second-order augmented state (module
    docstring).

    Parameters
    ----------
    tol : float
        The state's tolerance.
    prm : ndarray, shape (N_PARAMS,)
        The arc's packed parameters (the sizes ``|q_i|`` of the parameters of ``wrt``).
    y_a : ndarray, shape (4,)
        The arc's start state (the sizes of the initial values of ``wrt``).
    wrt : tuple of str
        The ``n`` kernel quantities (:func:`.second.second_system`).
    base : System, optional
        The arc's formulation, whose parameter slots give the sizes (default method III's
        on the earth of ``prm``).

    Returns
    -------
    ndarray, shape (4 (1 + n) (1 + n),)
        :func:`.reference.sensitivity_atol`'s rows, then for each ``wrt[j]`` those divided
        by ``max(|q_j|, 1)``.
    """
    first = sensitivity_atol(tol, prm, y_a, wrt, base)
    scale = tol / first[4::4]  # (max(|q_j|, 1) of each quantity)
    return np.concatenate([first] + [first / s for s in scale])


def fly_second(code: int, start: tuple, wrt: tuple[str, ...], tol: float,
               events: Sequence = (), s0: float = 0.0) -> tuple:
    """An arc by DOP853 on the second-order variational kernel, to its planned end, the
    ground or a terminal event of ``events`` (what :func:`.second.fly_second` returns for
    method III).

    Parameters
    ----------
    code : int
        The formulation: method III's on either earth, of an arc of a linear schedule
        (``VARYING``), with a thrust loss (:func:`~.second_arcs.code_of`).
    start : tuple
        ``(y0, prm, length, fresh)``: the start state (4,), the packed parameters, the arc's
        local length (s) and whether it starts the flight.
    wrt : tuple of str
        The ``n`` kernel quantities (:func:`.second.second_system`).
    tol : float
        The tolerance (module docstring).
    events : sequence of Event
        The case's and the caller's events, located as the plain numeric flight locates them
        (:func:`.reference_events.scipy_events`, :func:`.reference_events.event_crossings`).
    s0 : float
        The local time of ``y0`` (a free flight after a lift-off, :mod:`.second_liftoff`).

    Returns
    -------
    ground : bool
        Whether the ground ended the arc.
    s : float
        The local time at its end, s.
    Y1 : ndarray, shape (4 (1 + n),)
        The first-order augmented state there (``y``, then each ``S_i``).
    S : ndarray, shape (4, n)
        ``S[:, i] = dy/dq_i``.
    H : ndarray, shape (4, n, n)
        ``H[:, i, j] = d^2y/dq_i dq_j``, symmetric in ``i, j``.
    steps : int
        DOP853's steps.
    row : int
        The event-table row of the terminal event that ended the arc (the ground's
        :data:`~.event_sensitivity.GROUND_ROW`, an event's), else -1.

    Raises
    ------
    IntegrationError
        DOP853 failed, the state became non-finite or the speed reached zero.
    """
    y_a, prm, length, fresh = start
    v1, v2 = second_system(code, wrt)
    Y0 = v2.initial_state(v1.initial_state(y_a))
    row, s, y, steps = numeric_piece(code, wrt, tol, y_a)(Y0, prm, (s0, length), events,
                                                          (0, fresh))
    return (row == GROUND_ROW, float(s)) + second_blocks((v1, v2), np.asarray(y), len(wrt)) \
        + (steps, row)


def fly_rail_second(code: int, start: tuple, wrt: tuple[str, ...], tol: float,
                    events: Sequence, stops: tuple) -> tuple:
    """The constrained piece of a lift-off (a launch rail, a vertical rise: the rail's
    formulation ``code``) by DOP853 on its second-order variational kernel, as the plain
    numeric flight flies it (:func:`gravturn.flight.arcs.run_arc` on a rail): from ``start =
    (y0, prm, (s0, s_stop))`` (local times) to ``s_stop``, the ground, a terminal event of
    ``events`` (no path angle and no speed-zero guard on a rail) or the first of its own
    ``stops`` (the release's or the kick speed's function,
    :func:`gravturn._reference.rail_event`).  Returns :func:`fly_second`'s tuple, its row
    :data:`RELEASED` where a stop ended it; ``prm`` in one layer of the standard atmosphere
    (the caller refuses a piece that leaves it, as method III's)."""
    y_a, prm, span = start
    v1, v2 = second_system(code, wrt)
    Y0 = v2.initial_state(v1.initial_state(y_a))
    row, s, y, steps = numeric_piece(code, wrt, tol, y_a, rail=stops)(Y0, prm, span, events,
                                                                       (0, True))
    return (row == GROUND_ROW, float(s)) + second_blocks((v1, v2), np.asarray(y), len(wrt)) \
        + (steps, row)


#: The row of :func:`fly_rail_second`'s end at one of its own stops (a release, a kick speed).
RELEASED = -2


def numeric_piece(code: int, wrt: tuple[str, ...], tol: float, y_a: np.ndarray,
                  rail: tuple | None = None) -> Callable:
    """A piece of an arc by DOP853 on the second-order variational kernel of ``code`` at
    ``tol`` (the arc's start state ``y_a`` sizes its initial values' tolerances):
    ``piece(Y, prm, (s, length), events, (steps left, fresh)) -> (row, s, Y, steps)`` from
    local time ``s`` to ``length`` or the first terminal crossing of ``events`` (the ground
    first, then ``events``, located as the plain numeric flight locates them), ``row`` its
    event-table row (-1: the piece's end); the piece flyer of
    :func:`.second_layers.fly_layered` too (``events`` the flight's then a layer's
    boundaries).  The budget is method III's piece's (:func:`.second_layers.series_piece`):
    DOP853 has no step budget here, and an event that holds at any piece's start is no
    crossing there (:func:`.reference_events.scipy_events`), fresh or not.  ``rail``: a
    constrained piece's own stop functions (:func:`fly_rail_second`; row :data:`RELEASED`
    where one ends it), without the path angles and the speed-zero guard."""
    from scipy.integrate import solve_ivp
    _, v2 = second_system(code, wrt)
    address = second_variational_kernel_address(code, 1, wrt)
    base = FORMULATIONS[code]()

    def piece(Y, prm, span, events, _budget):
        s0, length = span
        events = tuple(events)
        fns, held = scipy_events(events, np.asarray(Y[:4], dtype=float))
        if rail is not None:
            fns = on_rail(fns, events) + list(rail)
        with np.errstate(all="ignore"):
            sol = solve_ivp(kernel_rhs(address, v2.system, prm), (s0, length), Y,
                            method="DOP853", rtol=max(tol, MIN_RTOL),
                            atol=second_atol(tol, prm, y_a, wrt, base), events=fns)
        if sol.status not in (0, 1) or not np.all(np.isfinite(sol.y[:, -1])):
            raise IntegrationError(f"the flight with its second derivatives failed "
                                   f"({sol.message}): no derivatives of its end")
        found = event_crossings(sol, events, held, length, s0, extra=len(rail or ()),
                                rail=rail is not None)
        row, s, y = found[-1][:3] if found and found[-1][3] else (-1, length, sol.y[:, -1])
        if row < 0 and found and found[-1][3]:  # (an own stop: rows -1, -2, ...)
            row = RELEASED
        if row == SPEED_ZERO_ROW:
            raise IntegrationError(f"the speed reached zero at t = {s:.6g} s (local): no "
                                   f"derivatives of the flight's end")
        return row, float(s), np.array(y), len(sol.t) - 1
    return piece


def reference_second_flyer(tol: float, events: Sequence = ()) -> Callable:
    """The arc flyer of :func:`.second_arcs.arcs_hessian` by the numeric reference.

    Parameters
    ----------
    tol : float
        The tolerance of every arc.
    events : sequence of Event
        The flight's events (the case's and the caller's).

    Returns
    -------
    fly : callable
        ``fly(code, (y0, prm, length, fresh), wrt, s0=0.0) -> (flown, prm)`` from local time
        ``s0``: :func:`fly_second` at
        ``tol`` with ``events``, or in the standard atmosphere
        :func:`.second_layers.fly_layered` with :func:`numeric_piece` (layer by layer, the
        saltation at each boundary); ``prm`` the packed parameters in the end's layer.
    """
    def fly(code: int, start: tuple, wrt: tuple[str, ...], s0: float = 0.0) -> tuple:
        y_a, prm, length, fresh = start
        if prm[I_ATM] != 2.0:
            return fly_second(code, start, wrt, tol, events, s0), prm
        # (the order is method III's: none here, the pieces are DOP853's)
        return fly_layered(code, 1, (y_a, prm, length, (tol, 0, fresh)), wrt, events, s0,
                           piece=numeric_piece(code, wrt, tol, y_a))
    return fly
