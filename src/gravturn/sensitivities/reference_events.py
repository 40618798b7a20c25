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

import math
from typing import Any, Sequence

import numpy as np

from .. import events as ev
from .event_sensitivity import GROUND_ROW, SPEED_ZERO_ROW

__all__ = ["scipy_events", "event_crossings"]

#: The first row of the case's and the caller's events in the event table.
_USER_ROW = SPEED_ZERO_ROW + 1


def scipy_events(events: Sequence, y0: np.ndarray, fresh: bool) -> tuple[list, list[bool]]:
    """The scipy event functions of an arc starting at the state ``y0`` (``fresh``: the start
    of the flight): ``(functions, held)`` -- the ground, ``events``, speed zero
    (:func:`gravturn.events.scipy_functions`, the plain flight's, with its speed floor) --
    and, for each of ``events``, whether it holds at a fresh start (then not terminal, its
    root there dropped by :func:`event_crossings`)."""
    v_min = 1e-9 * max(1.0, float(np.hypot(y0[2], y0[3])))
    fns = ev.scipy_functions(events, v_min)
    held = [fresh and ev.holds(e, y0) for e in events]
    for j, h in enumerate(held):
        if h:
            fns[j + 1].terminal = False
    return fns, held


def _kept(e: Any, s: float, Z: np.ndarray, held: bool, start: tuple[float, float]) -> bool:
    """Whether the root at local time ``s`` (augmented state ``Z``) of the function of the
    event ``e`` is a crossing: not at the piece's start ``start[0]``, not before ``start[1]``
    where it holds at the start, a path angle on its branch."""
    if s == start[0] or (held and s <= start[1]):
        return False
    if e.kind == "path_angle":
        return bool(Z[2] * math.cos(e.level) + Z[3] * math.sin(e.level) > 0.0)
    return True


def event_crossings(sol: Any, events: Sequence, held: Sequence[bool], length: float,
                    s0: float = 0.0, extra: int = 0
                    ) -> list[tuple[int, float, np.ndarray, bool]]:
    """The crossings of the solve_ivp solution ``sol`` of one piece of an arc (local time
    from ``s0`` to the arc's planned ``length``; its functions :func:`scipy_events`'s of
    ``events``, then ``extra`` terminal ones of the arc's own, a layer's boundaries) in time
    order up to the first terminal one: ``(event-table row, local time, augmented state,
    terminal)``, the row of the arc's own ``b``-th function ``-1 - b``."""
    n = len(events)
    start = (s0, s0 + 1e-9 * abs(length - s0))  # (the plain flight's: flight.arcs)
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
    found.sort(key=lambda c: c[0])
    out = []
    for s, row, Z, terminal in found:
        out.append((row, s, Z, terminal))
        if terminal:
            break
    return out
