"""The events of the numeric reference's flight with its sensitivities (:mod:`.reference`):
located by DOP853's own event finder on the augmented state as the plain numeric flight
(:mod:`gravturn.flight.arcs`) locates them on the state -- the same scipy functions of
:func:`gravturn.events.scipy_functions` (the ground, the case's and the caller's, the
speed-zero guard), the same conventions: a function zero to rounding at the start of the
flight holds there (no crossing; :func:`gravturn.events.holds`), a root at an arc's start is
none, a path angle is crossed on its own branch only (gamma = level, not level + 180 deg) and
its terminality applied after the root is kept.  Each crossing is returned with its row in
the series event table (:mod:`.event_sensitivity`: the ground 0, speed zero 1, the events
from 2 on), which :func:`.multiarc.compose_arcs` composes as method III's.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from .. import events as ev
from ..series.event_functions import on_branch
from .event_sensitivity import GROUND_ROW, SPEED_ZERO_ROW, row_names

__all__ = ["scipy_events", "event_crossings", "on_rail"]

#: The first row of the case's and the caller's events in the event table.
_USER_ROW = SPEED_ZERO_ROW + 1


def scipy_events(events: Sequence, y0: np.ndarray) -> tuple[list, list[bool]]:
    """The scipy event functions of a piece of an arc, as the plain numeric flight's.

    Parameters
    ----------
    events : sequence of Event
        The case's and the caller's events.
    y0 : ndarray, shape (4,)
        The state at the piece's start (its speed sets the speed-zero guard's floor,
        ``1e-9 max(1, |v0|)`` m/s).

    Returns
    -------
    functions : list of callable
        :func:`gravturn.events.scipy_functions`'s: the ground, one per event of ``events``,
        the speed-zero guard.
    held : list of bool
        For each of ``events``, whether it holds at the piece's start
        (:func:`gravturn.events.holds`): then not terminal, its roots there dropped by
        :func:`event_crossings` (at the flight's start it holds, which is no crossing; at a
        piece that continues one, a layer boundary at its level, the piece before recorded
        it), as the plain numeric flight (:func:`gravturn.flight.arcs.run_arc`).
    """
    v_min = 1e-9 * max(1.0, float(np.hypot(y0[2], y0[3])))
    fns = ev.scipy_functions(events, v_min)
    held = [ev.holds(e, y0) for e in events]
    for j, h in enumerate(held):
        if h:
            fns[j + 1].terminal = False
    return fns, held


def on_rail(fns: list, events: Sequence) -> list:
    """:func:`scipy_events`'s functions ``fns`` of ``events`` for a lift-off's constrained
    piece, as the plain flight locates them there: no path angle (the rail's) and no
    speed-zero guard (a rail starts from rest)."""
    out = [ev.never if 0 < j <= len(events) and events[j - 1].kind == "path_angle" else f
           for j, f in enumerate(fns)]
    out[-1] = ev.never
    return out


def _kept(e: Any, s: float, Z: np.ndarray, held: bool, start: tuple[float, float]) -> bool:
    """Whether the root at local time ``s`` (augmented state ``Z``) of the function of the
    event ``e`` is a crossing: not at the piece's start ``start[0]``, not before ``start[1]``
    where it holds at the start, a path angle on its branch."""
    if s == start[0] or (held and s <= start[1]):
        return False
    return on_branch(ev.type_of(e.kind), Z, e.level)


def _at_end(sol: Any, events: Sequence, holding: tuple, found: list, rail: bool) -> list:
    """The crossings at a piece's planned end of the events that reach zero there, to
    rounding (:func:`gravturn.events.jump` from the last step's start to the end state), as
    the plain flight records them (:mod:`gravturn.flight.arcs`); ``holding = (held, the
    start's window)``."""
    Z = sol.y[:, -1]
    skip = _not_reached(events, found, (float(sol.t[-2]), float(sol.t[-1])), rail, holding)
    return [(float(sol.t[-1]), _USER_ROW + j, np.array(Z), bool(e.terminal))
            for j, e in enumerate(events) if j not in skip and ev.jump((e,), sol.y[:4, -2], Z[:4])]


def _not_reached(events: Sequence, found: list, step: tuple, rail: bool, holding: tuple
                 ) -> set:
    """The events that cannot be reached at the end of the last ``step = (its start, its
    end)``: found in that step already (a root within rounding before the end), not located
    on a rail (the path angle), holding at the piece's start still (``holding = (held, the
    start's window)``)."""
    (t_k, t_s), (held, start) = step, holding
    return ev.not_reached(events, (c[1] - _USER_ROW for c in found
                                   if c[0] > t_k and c[1] >= _USER_ROW),
                          rail, held, t_s <= start[1])


def event_crossings(sol: Any, events: Sequence, held: Sequence[bool], length: float,
                    s0: float = 0.0, extra: int = 0, rail: bool = False
                    ) -> list[tuple[int, float, np.ndarray, bool]]:
    """The crossings of one piece of an arc, in time order up to the first terminal one.

    Parameters
    ----------
    sol : OdeResult
        The solve_ivp solution of the piece (in the arc's local time, from ``s0``), its event
        functions :func:`scipy_events`'s of ``events`` followed by ``extra`` terminal ones
        of the arc's own (a rail's release, a layer's boundaries).
    events : sequence of Event
        The events ``sol``'s functions were made from.
    held : sequence of bool
        :func:`scipy_events`'s ``held``.
    length : float
        The arc's planned local end, s.
    s0 : float
        The piece's local start, s (a root there is no crossing).
    extra : int
        The number of the arc's own functions after the speed-zero guard.
    rail : bool
        Whether the piece is a lift-off's constrained one (no path angle there).

    Returns
    -------
    list of (int, float, ndarray, bool)
        ``(row, s, Z, terminal)``: the event-table row (the ground
        :data:`~.event_sensitivity.GROUND_ROW`, speed zero
        :data:`~.event_sensitivity.SPEED_ZERO_ROW`, the events after them; the arc's own
        ``b``-th function ``-1 - b``), the local time, the augmented state there and whether
        the crossing ends the piece; a recorded event whose root is the terminal one's instant
        (:func:`gravturn.events.reached_at_stop`, which scipy drops) before it, as the plain
        numeric flight and the series methods keep it; an event reached at the piece's planned
        end, to rounding, there (:func:`_at_end`).
    """
    n = len(events)
    start = (s0, s0 + ev.START_WINDOW * abs(length - s0))  # (the plain flight's: flight.arcs)
    found = []
    for j, (times, states) in enumerate(zip(sol.t_events, sol.y_events)):
        for s, Z in zip(times, states):
            s = float(s)
            if j == 0:
                found.append((s, GROUND_ROW, np.array(Z), True))
            elif j <= n:
                e = events[j - 1]
                if _kept(e, s, Z, held[j - 1], start):
                    found.append((s, _USER_ROW + j - 1, np.array(Z), bool(e.terminal)))
            elif j == n + 1:
                found.append((s, SPEED_ZERO_ROW, np.array(Z), True))
            elif j - n - 2 < extra and s != s0:
                found.append((s, n + 1 - j, np.array(Z), True))
    names = row_names(events)  # (ties by name, as the plain flight sorts its records)

    def order(c):  # (at one time the events before the arc's own stops, rows -1, -2, ...: a
        # layer boundary at an event's level ends the piece after the event, as the plain
        # flight; then by name, recorded before terminal)
        return c[0], c[1] < 0, names[c[1]] if 0 <= c[1] < len(names) else "", c[3]
    found.sort(key=order)
    stop = next((c for c in found if c[3]), None)
    k = int(np.searchsorted(sol.t, stop[0])) - 1 if stop is not None else -1
    if k >= 0:  # (the step that holds the stop starts at sol.t[k])
        t_k = float(sol.t[k])
        skip = _not_reached(events, found, (t_k, stop[0]), rail, (held, start))
        ties = ev.reached_at_stop(events, (t_k, sol.y[:4, k]), (stop[0], stop[2][:4]), skip)
        found = sorted(found + [(stop[0], _USER_ROW + j, stop[2], False) for j in ties],
                       key=order)
    elif stop is None and sol.status == 0 and len(sol.t) > 1 and sol.t[-1] == length:
        found = sorted(found + _at_end(sol, events, (held, start), found, rail), key=order)
    out = []
    for s, row, Z, terminal in found:
        out.append((row, s, Z, terminal))
        if terminal:
            break
    return out
