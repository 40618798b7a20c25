"""The numeric reference's arcs in the standard atmosphere, with an exit area or of a linear
schedule (:mod:`.reference`; the ``VARYING`` formulation where a key moves a rate,
:func:`.multiarc.tangent_prm`): the state and one tangent column per case key integrated by DOP853, the
right-hand side the column kernel of the arc's formulation at order 1
(:func:`gravturn.series.kernels.column_kernel_address`: its coefficients of order 1 are the
derivative, ``S_j' = f_y S_j + f_p dp_j`` along the key's parameter direction ``dp_j``), the
one definition of eq (1) with the arc's air (the layer's density and loss, or the exponential
atmosphere's loss ``p_a rho/rho0``) that method III's tangents ride on.

In the standard atmosphere an arc is flown layer by layer, as the plain numeric flight flies
it (:func:`gravturn.flight.arcs.run_layers`): each piece with the packed parameters of its
layer (:func:`gravturn.flight.layers.layer_stops`) to the first of its end, a terminal event
or a boundary of its layer (a DOP853 event ``z = level``); there the columns take the
saltation of the switching time ``dS = (f- - f+) ds_b``, ``ds_b = -S_z / f-_z`` (zero to
rounding: the density and pressure are continuous at the boundaries), and the next piece
starts in the layer crossed into.

Tolerances: rtol as the state's; atol of column ``j`` ``tol * sum_i |dp_ij| / max(|p_i|, 1)``
over the formulation's parameters and the initial state (``p_i`` its value, ``dp_ij`` the
key's seed or initial tangent): the error budget the per-quantity rows of :mod:`.reference`
give the same key (``tol`` for a column that moves nothing).
"""

from __future__ import annotations

import ctypes
from typing import Any, Callable, NamedTuple, Sequence

import numpy as np

from .._reference import MIN_RTOL
from ..dynamics import I_ATM, I_T0
from ..engine.llvm import SIGNATURE
from ..errors import IntegrationError
from ..flight.layers import LAYER_EVENTS, layer_stops, start_layer
from ..series.formulations import FORMULATIONS
from ..series.job import METHOD_III, RAIL
from ..series.kernels import arc_code, column_kernel_address, rate
from .multiarc import ArcEnd, ArcPoint, ArcStart, arc_seeds, tangent_prm
from .reference_events import event_crossings, on_rail, scipy_events
from .tangent_flight import params_of, split, with_tangents

__all__ = ["column_rhs", "column_atol", "fly_columns", "fly_after_liftoff", "fly_pieces",
           "Pieces"]

_P = ctypes.POINTER(ctypes.c_double)


def column_rhs(prm: np.ndarray, seeds: np.ndarray, method: int = METHOD_III) -> Callable:
    """The state and its tangent columns as a scipy right-hand side: the arc's formulation's
    column kernel at order 1 (module docstring).

    Parameters
    ----------
    prm : ndarray, shape (N_PARAMS,)
        The arc's packed parameters (its earth, air and schedule read from their slots).
    seeds : ndarray, shape (nk, np)
        ``d(parameter i)/d(key j)`` in row ``j``, the parameters in the formulation's order
        (:func:`~.tangent_flight.params_of`).
    method : int
        ``METHOD_III`` (free flight) or ``RAIL`` (on a launch rail).

    Returns
    -------
    f : callable
        ``f(s, Y) -> ndarray (4 (1 + nk),)``, ``Y'`` at the local time ``s``: ``Y`` the state
        ``(x, z, u, w)``, then each key's column of four rows, key after key.
    """
    code = arc_code(method, prm)
    addr = column_kernel_address(code, 1)
    p = with_tangents(prm, seeds)  # (the kernel's own copy: a pointer is held to it)
    n = 4 * (1 + seeds.shape[0])
    y, C = np.zeros(n), np.zeros((n, 2))
    W = np.zeros((max(FORMULATIONS[code]().output_rows, default=0) + 1, 2))
    if callable(addr):  # GRAVTURN_NO_JIT: the kernel's Python caller
        def f(s: float, Y: np.ndarray) -> np.ndarray:
            y[:] = Y
            addr(s, y, 1, p, C, W)
            return C[:, 1].copy()
        return f
    fn = SIGNATURE(addr)
    yp, pp, cp, wp = (a.ctypes.data_as(_P) for a in (y, p, C, W))

    def f(s: float, Y: np.ndarray) -> np.ndarray:
        y[:] = Y
        fn(s, yp, 1, pp, cp, 2, wp, 2)
        return C[:, 1].copy()
    f.buffers = (p, y, C, W)  # (kept alive with the pointers)
    return f


def column_atol(tol: float, prm: np.ndarray, y0: np.ndarray, seeds: np.ndarray,
                dy: np.ndarray, method: int = METHOD_III) -> np.ndarray:
    """The absolute tolerance of each row of :func:`column_rhs`'s ``Y`` (module docstring).

    Parameters
    ----------
    tol : float
        The state's tolerance.
    prm : ndarray, shape (N_PARAMS,)
        The arc's packed parameters (the sizes of the formulation's parameters).
    y0 : ndarray, shape (4,)
        The initial state (the sizes of the initial values).
    seeds : ndarray, shape (nk, np)
        As :func:`column_rhs`'s.
    dy : ndarray, shape (4, nk)
        The initial tangents, a column per key.
    method : int
        As :func:`column_rhs`'s.

    Returns
    -------
    ndarray, shape (4 (1 + nk),)
        ``tol`` on the state; on key ``j``'s column ``tol sum_i |dp_ij| / max(|p_i|, 1)``
        over its seeds and initial tangent (``tol`` where it moves nothing).
    """
    system = FORMULATIONS[arc_code(method, prm)]()
    slots = system.slots or range(len(system.params))
    q = np.maximum(np.abs(np.concatenate([[prm[i] for i in slots], y0])), 1.0)
    moved = (np.abs(np.hstack([seeds, dy.T])) / q).sum(axis=1)
    per = np.where(moved > 0.0, tol * moved, tol)
    return np.concatenate([np.full(4, tol)] + [np.full(4, a) for a in per])


class Pieces(NamedTuple):
    """How an arc's pieces are flown by :func:`fly_pieces`.

    Attributes
    ----------
    method : int
        The formulation, ``METHOD_III`` or ``RAIL``.
    prm : ndarray, shape (N_PARAMS,)
        Its packed parameters (before the layer's, in the standard atmosphere).
    seeds : ndarray, shape (nk, np)
        The keys' seeds (:func:`column_rhs`).
    tol : float
        The tolerance (rtol ``max(tol, MIN_RTOL)``, atol :func:`column_atol`).
    events : tuple of Event
        The case's and the caller's events.
    stops : tuple of callable
        The arc's own terminal scipy functions of the state (a rail's release).
    f_at : callable or None
        ``f_at(s, y) -> ndarray (4,)``, the right-hand side recorded at each point where it
        is not the free flight's (on a rail), or None.
    """

    method: int
    prm: np.ndarray
    seeds: np.ndarray
    tol: float
    events: tuple
    stops: tuple = ()
    f_at: Callable | None = None


def _piece(how: Pieces, prm: np.ndarray, span: tuple, fns: list, atol: np.ndarray) -> Any:
    """One piece of an arc by DOP853 over ``span = (s0, s1, Y0)`` with the packed
    parameters ``prm`` (its layer's) and the event functions ``fns``: the solve_ivp solution,
    or an IntegrationError."""
    from scipy.integrate import solve_ivp
    s0, s1, Y0 = span
    with np.errstate(all="ignore"):
        sol = solve_ivp(column_rhs(prm, how.seeds, how.method), (s0, s1), Y0,
                        method="DOP853", rtol=max(how.tol, MIN_RTOL), atol=atol, events=fns)
    if sol.status not in (0, 1) or not np.all(np.isfinite(sol.y[:, -1])):
        raise IntegrationError(f"the flight with its sensitivities failed ({sol.message}): no "
                               f"derivatives of its end")
    return sol


def _bound(level: float, direction: float) -> Callable:
    """The DOP853 event of a layer boundary at ``level`` crossed in ``direction``."""
    def g(s: float, Y: np.ndarray) -> float:
        return Y[1] - level
    g.terminal, g.direction = True, direction
    return g


def _saltation(method: int, prms: tuple, s: float, y: np.ndarray, S: np.ndarray
               ) -> np.ndarray:
    """The columns ``S`` (4 x keys) across a layer boundary at local time ``s`` and state
    ``y``, from the parameters ``prms = (before, after)`` (module docstring)."""
    f = [rate(method, s, y, p) for p in prms]
    return S + np.outer(f[0] - f[1], -S[1] / f[0][1])


def _functions(how: Pieces, y: np.ndarray, bounds: tuple) -> tuple[list, list]:
    """The scipy event functions of a piece from the state ``y`` and whether each of the
    events holds there (:func:`.reference_events.scipy_events`),
    the arc's own stops and the layer's ``bounds`` after them; on a rail no speed-zero guard
    and no path angle (the plain flight's, :mod:`gravturn.flight.arcs`)."""
    fns, held = scipy_events(how.events, y)
    if how.method == RAIL:
        fns = on_rail(fns, how.events)
    return fns + list(how.stops) + [_bound(b[2], b[3]) for b in bounds], held


def fly_pieces(how: Pieces, begin: tuple, length: float) -> tuple[ArcPoint, list, bool]:
    """An arc (or its constrained phase) by DOP853 with the keys' columns, layer by layer in
    the standard atmosphere, to its end, a terminal event or one of its own ``how.stops``.

    Parameters
    ----------
    how : Pieces
        The formulation, parameters, seeds, tolerance, events and stops.
    begin : tuple
        ``(s0, y0, dyT)``: the local start time (s), the state there, its tangents
        (shape (nk, 4), a row per key); an event that holds at a piece's start is no crossing
        there (:func:`.reference_events.scipy_events`).
    length : float
        The local end time, s.

    Returns
    -------
    end : ArcPoint
        The point that ended it: its row the terminal event's, or -1 (the end, or an own
        stop).
    points : list of ArcPoint
        Every event located, in time order (the terminal one last).
    stopped : bool
        Whether one of ``how.stops`` ended it.

    Raises
    ------
    IntegrationError
        DOP853 failed or the state became non-finite.
    """
    s, y0, dyT = begin
    nk = how.seeds.shape[0]
    layered = how.prm[I_ATM] == 2.0
    i = start_layer(y0, s, length) if layered else -1
    prm, bounds = layer_stops(how.prm, i) if layered else (how.prm, ())
    atol = column_atol(how.tol, how.prm, y0, how.seeds, dyT.T, how.method)
    Y, points, own = np.concatenate([y0, dyT.ravel()]), [], len(how.stops)

    def at(row: int, t: float, Z: np.ndarray) -> ArcPoint:
        f = None if how.f_at is None else how.f_at(t, np.array(Z[:4]))
        return ArcPoint(row, t, np.array(Z[:4]), split(Z[4:], nk), f)
    while True:
        fns, held = _functions(how, Y[:4], bounds)
        sol = _piece(how, prm, (s, length, Y), fns, atol)
        found = event_crossings(sol, how.events, held, length, s0=s,
                                extra=own + len(bounds), rail=how.method == RAIL)
        points += [at(row, t, Z) for row, t, Z, _ in found if row >= 0]
        if found and found[-1][3] and found[-1][0] >= 0:  # a terminal event ended the arc
            return points[-1], points, False
        if found and -own <= found[-1][0] < 0:  # an own stop (a rail's release)
            return at(-1, found[-1][1], found[-1][2]), points, True
        if not found or found[-1][0] >= 0:  # (no boundary crossed: the arc's planned end)
            return at(-1, length, sol.y[:, -1]), points, False
        row, s, Z, _ = found[-1]  # a boundary: into the next layer
        name = bounds[-row - 1 - own][0]
        i += 1 if name == LAYER_EVENTS[1] else -1
        nxt, bounds = layer_stops(how.prm, i)
        S = _saltation(how.method, (prm, nxt), s, Z[:4], split(Z[4:], nk))
        prm = nxt
        Y = np.concatenate([Z[:4], S.T.ravel()])


def fly_columns(k: int, arc: Any, y0: np.ndarray, start: ArcStart, *, tol: float,
                events: Sequence = (), s0: float = 0.0) -> ArcEnd:
    """:func:`.reference.fly_arc` for an arc of the standard atmosphere, of an exit area or
    of a linear schedule: the state and a column per key by DOP853 (:func:`fly_pieces`),
    the events located as the plain numeric flight's (:mod:`.reference_events`).

    Parameters
    ----------
    k : int
        The arc's index in the plan.
    arc : PlannedArc
        The arc (:func:`gravturn.flight.plan`).
    y0 : ndarray, shape (4,)
        The state at the local time ``s0``.
    start : ArcStart
        The keys' ``dq`` and ``dy`` at the arc's start, the columns' seeds
        (:func:`.multiarc.arc_seeds`).
    tol : float
        The tolerance.
    events : sequence of Event
        The case's and the caller's events.
    s0 : float
        The local start time, s (after a lift-off: its release or kick); default the arc's
        start.

    Returns
    -------
    ArcEnd
        The arc's end and its events' points.

    Raises
    ------
    IntegrationError
        DOP853 failed.
    """
    base = tangent_prm(arc.prm, start.dq)  # (varying where a key moves a rate)
    code = arc_code(METHOD_III, base)
    twins = {p for v in (False, True) for p in params_of(arc_code(METHOD_III, base, v))}
    seeds, dyT = arc_seeds(start.dq, start.dy, twins=twins)(params_of(code))
    how = Pieces(METHOD_III, base, seeds, tol, tuple(events))
    end, points, _ = fly_pieces(how, (s0, y0, dyT), arc.t_b - arc.prm[I_T0])
    return ArcEnd(end, points)


def fly_after_liftoff(arc: Any, begin: tuple, dq: np.ndarray, dy: np.ndarray, *, tol: float,
                      events: Sequence = ()) -> ArcEnd:
    """The first arc's free flight after its lift-off (a rail's release, a kick, the rest
    segment's end) from ``begin = (y, s)``, the state at the local time ``s``: a continued
    state whose columns are seeded with the parameters' ``dq`` and the state's ``dy`` there
    (:func:`fly_columns` from ``s``; the ``free`` of the numeric reference's lift-off flyers,
    :class:`.reference_liftoff.ReferenceLiftoff` and :class:`.rest_arcs.ReferenceRest`)."""
    y, s = begin
    return fly_columns(0, arc, y, ArcStart(arc, None, dq, dy, None), tol=tol, events=events,
                       s0=s)
