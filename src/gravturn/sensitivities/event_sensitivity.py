"""The derivatives of a flight at its events (``SensitivityResult.event_d``): the fixed-time
sensitivities at an event time read from the augmented flight's dense output, and the motion of
that time, ``dt_e/dp = -(g_y . dy/dp) / (g_y . f)`` for the event function ``g(y) = 0``.

Where the flight crosses ``g(y) = 0`` at ``t_e(p)``, differentiating ``g(y(t_e(p); p)) = 0``
along ``p`` (the implicit function theorem) gives ``g_y . (S + f dt_e/dp) = 0``, ``S = dy/dp``
at the fixed time ``t_e`` and ``f`` the right-hand side there: so
``dt_e/dp = -(g_y . S)/(g_y . f)`` and ``dy(t_e)/dp = S + f dt_e/dp``.  The gradients:
altitude ``z - level`` (and the ground, level 0) ``e_z``; vertical speed ``w - level`` (and
apogee) ``e_w``; path angle ``w cos(level) - u sin(level)`` ``(-sin, cos)(level)`` in ``(u, w)``
(:mod:`gravturn.series.event_functions`, the one definition, differentiated by the engine).
"""

from __future__ import annotations

from typing import Any, NamedTuple, Sequence

import numpy as np

from .. import events as ev
from ..errors import IntegrationError
from ..flight.launch import Rail, Rise
from ..simulation import check_events
from ..model import Event
from ..series import continuation as cont
from ..series import event_functions
from ..trajectory.state import on_earth

__all__ = ["GROUND_ROW", "SPEED_ZERO_ROW", "LIFTOFF_NAMES", "Crossing", "EventPoint",
           "other_end", "check_events", "crossing_motion", "on_surface", "crossings",
           "dense_state", "event_points", "event_table", "row_function", "row_gradient",
           "row_names"]

#: The rows of the always-on events in the series event table (:func:`gravturn.events.build`);
#: the events of the case and the caller follow, in that order.
GROUND_ROW, SPEED_ZERO_ROW = 0, 1
_USER_ROW = 2
#: The records of the end of a lift-off phase (a rail release, a pitch-over kick), the rows
#: after the events' (:mod:`.liftoff_arcs`).
LIFTOFF_NAMES = (Rail.event, Rise.event)


class Crossing(NamedTuple):
    """A located event of the augmented flight: its ``row`` in the event table, the local
    time ``s`` of the arc, and the augmented state ``Y`` there (the state, then its
    sensitivities)."""

    row: int
    s: float
    Y: np.ndarray


class EventPoint(NamedTuple):
    """The total derivatives at one located event: its row in the event table and
    ``jacobian[i, j] = d(QUANTITIES[i])/d(key j)`` there."""

    row: int
    jacobian: np.ndarray


def event_table(events: Sequence[Event], prm: np.ndarray) -> np.ndarray:
    """The series event table of the always-on events and ``events``, linearised for method
    III with the packed parameters ``prm`` (as the plain flight's arcs build it)."""
    _, _, evt = ev.build(tuple(events), series=True)
    return cont.linearize_events(evt, cont.METHOD_III, prm)


def row_function(events: Sequence[Event], row: int) -> tuple[int, float]:
    """``(type, level)`` of the event of table row ``row``: the ground's, or ``events[row -
    2]``'s."""
    if row == GROUND_ROW:
        return cont.EV_ALTITUDE, 0.0
    if row < _USER_ROW:
        raise IntegrationError("the flight reached zero speed: no derivatives there")
    e = events[row - _USER_ROW]
    return ev.type_of(e.kind), e.level


def row_gradient(events: Sequence[Event], row: int, y: np.ndarray) -> np.ndarray:
    """:func:`gradient` of the event of table row ``row`` (:func:`row_function`) at ``y``."""
    etype, level = row_function(events, row)
    return event_functions.gradient(etype, y, level)


def on_surface(grad: np.ndarray | None, dy: np.ndarray) -> np.ndarray:
    """``dy`` (the total derivatives of the state at a crossing of gradient ``grad``, 4 x n)
    with the component an event function of one state variable holds fixed -- the altitude
    of an altitude event or of the ground, the vertical speed of an apogee -- exactly 0 (the
    crossing motion makes it ``S_i + f_i (-S_i / f_i)``, zero to rounding); ``dy`` itself
    where ``grad`` is None (no crossing) or mixes variables."""
    if grad is not None and np.count_nonzero(grad) == 1:
        dy = dy.copy()
        dy[int(np.flatnonzero(grad)[0])] = 0.0
    return dy


def crossing_motion(grad: np.ndarray, dy: np.ndarray, f: np.ndarray) -> np.ndarray:
    """``dt_e/dp = -(g_y . dy/dp) / (g_y . f)``: the motion of the time of a crossing of
    gradient ``grad``, ``dy`` the fixed-time sensitivities (4 x n), ``f`` the right-hand
    side there."""
    return -(grad @ dy) / float(grad @ f)


def dense_state(BLOCK: np.ndarray, s: float) -> np.ndarray:
    """The whole (augmented) state at local time ``s`` from the step loop's segment blocks
    ``BLOCK`` (:func:`gravturn.series.stepping.propagate_state`, forward in time): the
    polynomial of the segment holding ``s``, evaluated by Horner's rule."""
    meta = BLOCK.shape[1] - 1
    starts = BLOCK[:, meta, 0]
    k = min(max(int(np.searchsorted(starts, s, side="right")) - 1, 0), BLOCK.shape[0] - 1)
    C = BLOCK[k, :meta]
    h = s - starts[k]
    acc = C[:, -1].copy()
    for n in range(C.shape[1] - 2, -1, -1):
        acc = acc * h + C[:, n]
    return acc


def crossings(BLOCK: np.ndarray, EVR: np.ndarray, names: Sequence[str] = ()
              ) -> list[Crossing]:
    """Every event the step loop recorded (``EVR`` rows ``(event row, s)``) with the augmented
    state there (:func:`dense_state`), in time order, as the plain flight lists its records:
    the step loop records the crossings of one step event by event, not in time (ties by the
    rows' ``names``, as the plain flight sorts its records by time, then name)."""
    direction = -1.0 if BLOCK.shape[0] and BLOCK[0, -1, 1] < 0.0 else 1.0
    order = sorted(range(EVR.shape[0]), key=lambda q: (
        direction * float(EVR[q, 1]), names[int(EVR[q, 0])] if int(EVR[q, 0]) < len(names)
        else ""))
    return [Crossing(int(EVR[q, 0]), float(EVR[q, 1]), dense_state(BLOCK, float(EVR[q, 1])))
            for q in order]


def row_names(events: Sequence[Event]) -> list[str]:
    """The names of the event table's rows (:func:`event_table`): the ground, the speed
    zero, ``events``, the lift-off's."""
    return [ev.GROUND, ev.SPEED_ZERO] + [e.name for e in events] + list(LIFTOFF_NAMES)


def other_end(traj: Any, row: int, events: Sequence[Event]) -> str:
    """The one-line message of a flight with sensitivities that ended at event-table row
    ``row`` (-1: the arcs' end) where the plain trajectory ``traj`` ended otherwise: both
    ends named, with the plain one's time (two ends within rounding of each other: a level
    at the very end of a rail, a rise or a burn)."""
    names = row_names(events)
    aug = "at the end of its arcs" if row < 0 else f"at {names[row]}"
    plain = traj.output.stop_name or traj.status.value
    user = {e.name for e in events}
    advice = "; move the event's level" if plain in user or (row >= 0 and names[row] in user) \
        else ""
    return (f"the flight with its sensitivities ended {aug}, the plain flight at {plain} "
            f"(t = {traj.t_end:.9g} s): two ends within rounding of each other (a level at "
            f"the end of a rail, a rise or a burn){advice}")


def _same_instant(points: Sequence[EventPoint], names: list, located: tuple) -> str:
    """Where the sensitivities' ``points`` list the plain flight's records ``located`` (name,
    time) in another order at one instant only (an event reached at the very end of a rise
    or a rail, where the kick or the release is recorded too): that instant's names, else
    ''.  The derivatives of such an event are one-sided (the motion changes there: the
    kick's turn, the release from the rail)."""
    got = [names[p.row] for p in points]
    if len(got) != len(located):
        return ""
    k, out = 0, ""
    while k < len(located):
        m = k
        while m + 1 < len(located) and located[m + 1][1] == located[k][1]:
            m += 1
        want = [n for n, _ in located[k:m + 1]]
        if sorted(got[k:m + 1]) != sorted(want):
            return ""
        if got[k:m + 1] != want:
            out = f"{' and '.join(want)} at t = {located[k][1]:.9g} s"
        k = m + 1
    return out


def event_points(traj: Any, events: Sequence[Event], points: Sequence[EventPoint],
                 quantities: Sequence[str], n_keys: int):
    """The fields of :class:`~.result.SensitivityResult` for the located events: ``(names and
    times, values, jacobians)`` -- the names, times and values of ``quantities`` of the plain
    trajectory ``traj``'s event records (as the end values; on a round earth with the orbit
    through each, :func:`gravturn.trajectory.state.on_earth`), the derivatives of the augmented
    flight's ``points`` (``n_keys`` columns); an IntegrationError where the two flights located other events."""
    names = row_names(events)
    located = tuple((r.name, float(r.t)) for r in traj.events)
    if [names[p.row] for p in points] != [n for n, _ in located]:
        tie = _same_instant(points, names, located)
        if tie:
            raise IntegrationError(f"events at one instant ({tie}): the motion changes "
                                   f"there, so their derivatives are one-sided; move the "
                                   f"event's level", traj)
        raise IntegrationError("the flight with its sensitivities located other events than "
                               "the plain flight (an event within rounding of an arc's end)",
                               traj)
    env = traj.case.environment  # (an event's state over a round earth: with its orbit)
    values = np.array([[getattr(on_earth(r.state, env), q) for q in quantities]
                       for r in traj.events], dtype=float).reshape(len(located), len(quantities))
    jac = np.array([p.jacobian for p in points], dtype=float).reshape(
        len(located), len(quantities), n_keys)
    values.flags.writeable = False
    jac.flags.writeable = False
    return located, values, jac
