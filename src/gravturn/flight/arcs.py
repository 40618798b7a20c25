"""One arc flown: a series method's continuation (:mod:`gravturn.series.continuation`) or the
DOP853 reference between two times, with its events, as an :class:`ArcResult`; what to fly is
an :class:`Arc`, how to fly it the flight's :class:`Integration`."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .. import events as ev
from .._reference import MIN_RTOL
from ..dynamics import I_ATM, I_C
from .layers import LAYER_EVENTS, arc_event_table, layer_stops, start_layer
from ..layout import SERIES_CODES
from ..series import continuation as cont
from ..series.event_functions import on_branch
from ..series import variables as var
from ..series import warmup
from ..trajectory import Status
from .pieces import NumericPiece, Piece, SeriesPiece

__all__ = ["Integration", "Arc", "ArcResult", "run_arc", "run_layers"]

_KERNEL_STATUS = {cont.NONFINITE: Status.NONFINITE, cont.COLLAPSE: Status.STEP_COLLAPSE,
                  cont.MAX_STEPS: Status.MAX_STEPS}
_CODE = SERIES_CODES


@dataclass(frozen=True)
class Integration:
    """How every arc of one flight is integrated.

    Attributes
    ----------
    method : {"III", "I", "II", "numeric"}
        The series method, or the DOP853 reference.
    tol : float
        The tolerance.
    events : tuple of Event
        The events located besides ground impact and speed zero (the case's, then the
        caller's).
    ground : bool
        Ground impact is located and ends the flight (False: the descending series of the
        two-point problem, which fly below nothing).
    """

    method: str
    tol: float
    events: tuple = ()
    ground: bool = True


@dataclass(frozen=True)
class Arc:
    """One arc to fly, from the physical state ``y0`` at ``t0`` towards ``t_stop``.

    Attributes
    ----------
    prm : ndarray
        The arc's packed parameters (:func:`gravturn.dynamics.pack_arc`).
    t0, t_stop : float
        Start and end times, s (``t_stop < t0``: backward).
    y0 : ndarray
        ``(x, z, u, w)`` at ``t0``.
    max_steps : int
        The steps left in the flight's budget.
    code : int or None
        The series kernel, where not the method's own: ``RAIL`` (a launch rail or vertical
        rise) or ``REST`` (the analytic start from rest).
    stops : tuple of (str, int, float, float)
        The arc's own terminal events ``(name, type, level, direction)`` (a rail release, a
        kick): they end the arc, not the flight.
    end_at : float or None
        The exact end in the method's own variable (the burn-out of methods I and II).
    fresh : bool
        The arc starts a new state (the flight, or the free flight after a kick or a rail
        release), where an event function that is zero to rounding holds and is no crossing
        (:mod:`gravturn.events`).
    """

    prm: np.ndarray
    t0: float
    y0: np.ndarray
    t_stop: float
    max_steps: int
    code: int | None = None
    stops: tuple = ()
    end_at: float | None = None
    fresh: bool = True


@dataclass
class ArcResult:
    status: Status | None       # None: reached the arc's end
    stop_event: str              # name of the terminal event, if any
    t: float
    y: np.ndarray
    piece: Piece
    n_steps: int
    events: list                 # (t, name, terminal)


def run_arc(how: Integration, arc: Arc) -> ArcResult:
    """Integrate one arc (:class:`Arc`) as ``how`` says (:class:`Integration`)."""
    if how.method == "numeric" and arc.code != cont.REST:
        return _numeric_arc(how, arc)
    prm, code = arc.prm, arc.code
    if code is None:
        code = _CODE[how.method]
        if code != cont.METHOD_III and prm[I_C] == 0.0:
            code = cont.METHOD_III  # tau and mu need a propellant flow: coasts use method III
    order = cont.order_for_tol(how.tol)
    names, terminal, evt = ev.build(how.events, series=True)
    for name, etype, level, direction in arc.stops:
        names.append(name)
        terminal.append(True)
        evt = np.vstack([evt, [etype, level, direction, 1.0]])
    if not how.ground:  # the descending solutions of the two-point problem fly below nothing
        names, terminal, evt = names[1:], terminal[1:], evt[1:]
    if prm[I_ATM] == 2.0:  # the standard atmosphere: its layers switched in the step loop
        names += list(LAYER_EVENTS)
        terminal += [False, False]
    ys = np.empty(4)
    var.to_series(code, arc.y0, prm, ys)
    s0 = var.s_of(code, arc.t0, prm)
    s1 = arc.end_at if arc.end_at is not None else var.s_of(code, arc.t_stop, prm)
    steps = 1 if code == cont.REST else arc.max_steps
    # an arc of a linear schedule runs method III's kernel of linear schedules
    # (gravturn.series.formulations.method_iii_linear), a round earth and the layered
    # atmosphere theirs
    kernel = cont.arc_kernel_address(code, order, prm)
    warmup.step_loop(order)
    job = cont.make_job(s0, s1, how.tol, order, steps, var.floors(code, prm), 8, arc.fresh)
    prm, evt = arc_event_table(evt, code, prm, arc.y0, arc.t0, arc.t_stop)
    with np.errstate(all="ignore"):
        st, n, BLOCK, s_end, q0, q1, q2, q3, EVR = cont.propagate(kernel, code, ys, prm, job, evt)
    ye_s = np.array([q0, q1, q2, q3])
    n_ev = EVR.shape[0]
    EV_IDX = EVR[:, 0].astype(np.int64)
    EV_S = EVR[:, 1]
    y_end = np.empty(4)
    var.to_physical(code, ye_s, prm, y_end)
    t_end = arc.t_stop if st == cont.DONE else float(var.time_of(code, s_end, prm))
    own = [x[0] for x in arc.stops]
    status: Status | None = None
    stop = ""
    if st == cont.EVENT:
        stop = names[int(EV_IDX[n_ev - 1])]
        if stop == ev.GROUND:
            status = Status.GROUND_IMPACT
        elif stop == ev.SPEED_ZERO:
            status = Status.SPEED_ZERO
            y_end[2:] = 0.0
        elif stop in own:
            status = None  # an arc-specific end (release, kick)
        else:
            status = Status.EVENT
    elif st != cont.DONE and not (code == cont.REST and st == cont.MAX_STEPS):
        status = _KERNEL_STATUS[st]
    if code == cont.REST and st == cont.MAX_STEPS:
        t_end = float(var.time_of(code, s_end, prm))
    piece = SeriesPiece(arc.t0, t_end, prm, code, BLOCK, order, arc.y0.copy(),
                        code == cont.RAIL)
    recs = [(float(var.time_of(code, EV_S[q], prm)), names[int(EV_IDX[q])],
             bool(terminal[int(EV_IDX[q])])) for q in range(n_ev)]
    recs = [r for r in recs if r[1] not in own]
    return ArcResult(status, stop, t_end, y_end, piece, int(n), recs)


def _numeric_arc(how: Integration, arc: Arc) -> ArcResult:
    from .. import _reference

    rail = arc.code == cont.RAIL
    t0, t_stop = arc.t0, arc.t_stop
    fns, held, names_extra = _scipy_events(how, arc, rail)
    res = _reference.integrate_arc(arc.prm, t0=t0, y0=arc.y0, t_end=t_stop,
                                   rtol=max(how.tol, MIN_RTOL), atol=how.tol, events=fns,
                                   rail=rail)
    kept, stop = _scipy_records(res, how, arc, held, names_extra)
    sol = res.sol
    status: Status | None = None
    stop_name = ""
    if stop is not None:
        t_end = stop[0]
        y_end = np.asarray(sol(t_end), dtype=float)
        stop_name = stop[1]
        if stop[1] == ev.GROUND:
            status = Status.GROUND_IMPACT
            y_end[1] = 0.0
        elif stop[1] == ev.SPEED_ZERO:
            status = Status.SPEED_ZERO
        elif stop[1] in names_extra:
            status = None
        else:
            status = Status.EVENT
    elif res.status == "done":
        t_end, y_end = t_stop, np.asarray(res.y_end, dtype=float)
    else:
        t_end, y_end = res.t_end, np.asarray(res.y_end, dtype=float)
        status = Status.NONFINITE if not np.all(np.isfinite(y_end)) else Status.INTEGRATOR_FAILED
    ts = res.t_steps
    ts = ts[(ts - t_end) * np.sign(t_stop - t0 or 1.0) <= 0]
    if ts.size == 0 or ts[-1] != t_end:
        ts = np.append(ts, t_end)
    piece = NumericPiece(t0, t_end, arc.prm, sol=sol, y_a=arc.y0.copy(), rail=rail, steps=ts)
    kept = [r for r in kept if r[1] not in names_extra]
    return ArcResult(status, stop_name, t_end, y_end, piece, len(ts) - 1, kept)


def _scipy_events(how: Integration, arc: Arc, rail: bool):
    """The scipy event functions of an arc: ground, the user's, speed zero, the arc's own.

    scipy reports a function that is zero at t0 as an event at t0 (and stops there if it is
    terminal); here, as in the series methods, that is no crossing: such events are run
    non-terminal, their roots at the start dropped and terminality applied after
    (:func:`_scipy_records`) -- at a flight's start and at an arc's that continues one (a
    layer boundary of the standard atmosphere where an event's level is the boundary's: the
    arc before recorded the crossing, its root 1e-14 s into this one is the same)."""
    from .. import _reference

    y0 = arc.y0
    v_min = 1e-9 * max(1.0, float(np.hypot(y0[2], y0[3])))
    fns = ev.scipy_functions(how.events, v_min)
    held = [ev.holds(e, y0) for e in how.events]
    for j, h in enumerate(held):
        if h:
            fns[j + 1].terminal = False
    if not how.ground:
        fns[0] = ev.never
    if rail:
        fns[-1] = ev.never  # the rail starts from rest: no speed-zero guard
    names_extra = []
    for name, etype, level, direction in arc.stops:
        fns.append(_reference.rail_event(etype, level, direction, arc.prm))
        names_extra.append(name)
    return fns, held, names_extra


def _scipy_records(res, how: Integration, arc: Arc, held: list, names_extra: list):
    """The event records ``(t, name, terminal)`` of a scipy run up to the first terminal one,
    and that one (or None)."""
    t0, t_stop, user_events = arc.t0, arc.t_stop, how.events
    rail = arc.code == cont.RAIL
    t_near = ev.window_end(t0, t_stop)
    n_user = len(user_events)
    recs: list[tuple[float, str, bool, int]] = []  # (t, name, terminal, the user event's index)
    for j, times in enumerate(res.t_events):
        for te in times:
            if j == 0:
                name, term = ev.GROUND, True
            elif j <= n_user:
                e = user_events[j - 1]
                if te == t0 or (held[j - 1] and (te - t_near) * (t_stop - t0) <= 0.0):
                    continue  # zero at the start: it holds there (no crossing)
                if rail and e.kind == "path_angle":
                    continue  # the path angle on a rail is the rail's (as in the series)
                if e.kind == "path_angle" and not on_branch(ev.type_of(e.kind), res.sol(te),
                                                            e.level):
                    continue
                name, term = e.name, e.terminal
            elif j == n_user + 1:
                name, term = ev.SPEED_ZERO, True
            else:
                name, term = names_extra[j - n_user - 2], True
            recs.append((float(te), name, term, j - 1))
    order = _record_order(names_extra)
    recs.sort(key=order)
    kept = []
    for r in recs:
        kept.append(r)
        if r[2]:
            kept += _ties(res, how, arc, held, (r[0], kept))
            return [q[:3] for q in sorted(kept, key=order)], r[:3]
    if res.status == "done":  # (the arc's end: an event reached there, to rounding)
        kept = sorted(kept + _at_end(res, how, arc, held, kept), key=order)
        stop = next((q for q in kept if q[2]), None)
        if stop is not None:
            return [q[:3] for q in kept[:kept.index(stop) + 1]], stop[:3]
    return [q[:3] for q in kept], None


def _record_order(names_extra: list):
    """The order of an arc's records: by time, at one time the user's events before the arc's
    own stops (a layer boundary at an event's level ends the arc after recording the event),
    then by name, recorded before terminal."""
    return lambda r: (r[0], r[1] in names_extra, r[1], r[2])


def _at_end(res, how: Integration, arc: Arc, held: list, kept: list) -> list:
    """The records of the user's events that reach zero at the arc's planned end, to rounding
    (:func:`gravturn.events.jump` from the last step's start to the end state, which takes a
    value zero to rounding as zero): recorded there once, as the series methods record them,
    the next arc holding them at its start."""
    last = _last_step(res, arc, arc.t_stop)
    if last is None:
        return []
    skip = _not_reached(how, arc, held, kept, (last, arc.t_stop))
    y_a, y_b = res.sol(last), np.asarray(res.y_end, dtype=float)
    return [(arc.t_stop, e.name, bool(e.terminal), j) for j, e in enumerate(how.events)
            if j not in skip and ev.jump((e,), y_a, y_b)]


def _ties(res, how: Integration, arc: Arc, held: list, stop: tuple) -> list:
    """The records of the user's recorded events that reach zero at the very time of the
    terminal ``stop = (t, the records so far)`` (:func:`gravturn.events.reached_at_stop`: ties
    that scipy drops), as the series methods keep them."""
    t_s, kept = stop
    last = _last_step(res, arc, t_s)
    if last is None:
        return []
    found = ev.reached_at_stop(how.events, (last, res.sol(last)), (t_s, res.sol(t_s)),
                               _not_reached(how, arc, held, kept, (last, t_s)))
    return [(t_s, how.events[j].name, False, j) for j in found]


def _last_step(res, arc: Arc, t_s: float) -> float | None:
    """The start of the step that ends at ``t_s`` (None: the arc's first)."""
    direction = 1.0 if arc.t_stop >= arc.t0 else -1.0
    before = res.t_steps[(res.t_steps - t_s) * direction < 0.0]
    return float(before[-1]) if before.size else None


def _not_reached(how: Integration, arc: Arc, held: list, kept: list, step: tuple) -> set:
    """The user events that cannot be reached at the end ``t_s`` of the last step ``step =
    (its start, t_s)``: found in that step already (a root within rounding before), not
    located on a rail (the path angle), holding at the arc's start still (within its
    window)."""
    last, t_s = step
    direction = 1.0 if arc.t_stop >= arc.t0 else -1.0
    return ev.not_reached(how.events, (q[3] for q in kept if (q[0] - last) * direction > 0.0),
                          arc.code == cont.RAIL, held,
                          (t_s - ev.window_end(arc.t0, arc.t_stop)) * direction <= 0.0)


def run_layers(how: Integration, arc: Arc) -> list[ArcResult]:
    """Fly ``arc`` (:func:`~.arcs.run_arc`: a series method switches the layers of the
    standard atmosphere inside its step loop, :mod:`gravturn.series.layer_switch`); the
    numeric reference in the standard atmosphere as one arc per layer it crosses, in order
    (the last ends the arc: its end, a terminal event, a status, or the step budget spent at a
    boundary).  A boundary's crossing is no stop of the arc (``stop_event`` empty)."""
    if arc.prm[I_ATM] != 2.0 or how.method != "numeric":
        return [run_arc(how, arc)]
    i = start_layer(arc.y0, arc.t0, arc.t_stop)
    out: list[ArcResult] = []
    left, part = arc.max_steps, arc
    while True:
        lprm, bounds = layer_stops(arc.prm, i)
        res = run_arc(how, dataclasses.replace(part, prm=lprm, stops=arc.stops + bounds,
                                               max_steps=left))
        left -= res.n_steps
        crossed = res.stop_event in LAYER_EVENTS
        out.append(dataclasses.replace(res, stop_event="") if crossed else res)
        if not crossed or res.status is not None or left <= 0:
            return out
        # the layer crossed into is the next one (the located crossing may round to either
        # side of the boundary: not the layer of z)
        i += 1 if res.stop_event == LAYER_EVENTS[1] else -1
        part = dataclasses.replace(part, t0=res.t, y0=res.y, fresh=False)
