"""Events along a trajectory: ground impact, apogee, altitude and flight-path-angle crossings.

Every method locates events on its own dense output (the series polynomial of each step, or the
DOP853 interpolant of the reference) to the integrator's accuracy.  Two events are always on:

* ground impact: the altitude crosses z = 0 downwards (terminal, ``Status.GROUND_IMPACT``);
* speed zero: the speed falls to zero, where the gravity-turn model (thrust and drag tied to the
  velocity direction) is singular (terminal, ``Status.SPEED_ZERO``).

User events are :class:`Event` objects passed to :func:`gravturn.simulate`; a recorded event
appears in ``traj.events``, a terminal one also ends the flight with ``Status.EVENT``.

An event is where its function changes sign, or reaches zero from a nonzero value, in the
requested direction.  A function that is zero (to rounding) at the start of the flight -- or
at the start of any arc: the free flight after a pitch-over kick or a rail release, a stage,
a coast (methods I and II: after a lift-off only) -- holds there: that is no crossing (not
recorded, not terminal), whatever it does next; one that is zero (to rounding) at the end of
an arc reaches it there, recorded once.  So a launch from the ground is no ground impact, and
``Event(kind="path_angle", value=80)`` on a start at 80 deg fires only where gamma comes back
through 80 deg.  The one exception is the ground: a flight that starts on it and moves below
it hits it at once.  Across the instantaneous turn of a pitch-over kick an
event whose function changes sign (or becomes zero) is located at the kick.  On a launch rail
the path angle is the rail's: path-angle events never fire there.  (scipy's ``solve_ivp``
reports a function that is zero at the start as an event at t0; the numeric method drops it,
so that every method follows this convention.)  See docs/theory.md, "Events at the start".
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Iterable, Sequence

import numpy as np

from .errors import InputError
from .model import EVENT_KINDS as KINDS
from .model.events import GROUND_IMPACT as GROUND, SPEED_ZERO  # (the always-on events' names)
from .model import Event
from .series.continuation import (DIR_GROUND, EV_ALTITUDE, EV_PATH_ANGLE, EV_SPEED,
                                  EV_SPEED_SIGN, EV_VERTICAL_SPEED)
from .series.event_functions import NO_RAIL, on_branch, value_function

__all__ = ["Event", "EventRecord", "KINDS", "build", "GROUND", "SPEED_ZERO", "type_of"]

_TYPE = {"apogee": EV_VERTICAL_SPEED, "altitude": EV_ALTITUDE,
         "vertical_speed": EV_VERTICAL_SPEED, "path_angle": EV_PATH_ANGLE}


def type_of(kind: str) -> int:
    """The event type code (``EV_*``, :mod:`gravturn.series.event_functions`) of an event
    ``kind``."""
    return _TYPE[kind]


@dataclass(frozen=True, slots=True)
class EventRecord:
    """A located event: its name, time and state (a :class:`gravturn.State`)."""

    name: str
    t: float
    state: Any
    terminal: bool

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "t": self.t, "terminal": self.terminal,
                "state": self.state.to_dict()}


def build(user: Iterable[Event], *, series: bool) -> tuple[list[str], list[bool], np.ndarray]:
    """Kernel event table for the always-on events plus the user's.

    Returns names, terminal flags and the (n, 4) table (type, level, direction, terminal) of
    :func:`gravturn.series.continuation.propagate`.
    """
    events = tuple(user)
    if not events:
        cached = _DEFAULTS.get(series)
        if cached is None:
            cached = _DEFAULTS[series] = _build((), series)
        names, term, arr = cached
        return list(names), list(term), arr.copy()
    return _build(events, series)


_DEFAULTS: dict[bool, tuple] = {}


def _build(events: tuple, series: bool):
    for e in events:
        if not isinstance(e, Event):
            raise InputError("events", type(e).__name__, "gravturn.Event objects")
    names = [GROUND]
    types = [EV_ALTITUDE]
    levels = [0.0]
    dirs = [DIR_GROUND]  # falling; a start on the ground moving below it is an impact
    term = [True]
    if series:
        names.append(SPEED_ZERO)
        types.append(EV_SPEED_SIGN)
        levels.append(0.0)
        dirs.append(-1.0)
        term.append(True)
    for e in events:
        names.append(e.name)
        types.append(_TYPE[e.kind])
        levels.append(e.level)
        dirs.append(e.sign)
        term.append(e.terminal)
    return names, term, np.column_stack([np.array(types, float), levels, dirs,
                                         np.array(term, float)])


#: A value within this many rounding units of the size of its terms is zero (at a start).
START_ZERO_ULPS = 64.0


def value(e: Event, y) -> tuple[float, float]:
    """The event function of ``e`` at the physical state ``y = (x, z, u, w)`` (the one
    definition, :data:`gravturn.series.event_functions.FUNCTIONS`, as :func:`scipy_functions`
    evaluates it) and the size of its terms (its rounding scale)."""
    lv = e.level
    g = float(value_function(_TYPE[e.kind])(y, lv))
    if e.kind == "altitude":
        return g, abs(float(y[1])) + abs(lv)
    if e.kind in ("apogee", "vertical_speed"):
        return g, abs(float(y[3])) + abs(lv)
    # (scaled by the speed: cos and sin of the level are rounded, cos(90 deg) = 6e-17)
    return g, abs(float(y[2])) + abs(float(y[3]))


def holds(e: Event, y) -> bool:
    """True if the function of ``e`` is zero to rounding at ``y``: at the start of a flight it
    holds there, which is no crossing (module notes)."""
    g, scale = value(e, y)
    return abs(g) <= START_ZERO_ULPS * 2.220446049250313e-16 * scale


def jump(user: Iterable[Event], y_a, y_b) -> list[Event]:
    """The events of ``user`` crossed by an instantaneous change of the state from ``y_a`` to
    ``y_b`` (a pitch-over kick): a sign change, or reaching zero from a nonzero value, in the
    event's direction (values zero to rounding taken as zero); a path angle only on its branch
    (gamma = value, not value + 180 deg)."""
    out = []
    for e in user:
        g_a = 0.0 if holds(e, y_a) else value(e, y_a)[0]
        g_b = 0.0 if holds(e, y_b) else value(e, y_b)[0]
        d = e.sign
        if not ((d <= 0.0 and g_a > 0.0 and g_b <= 0.0) or (d >= 0.0 and g_a < 0.0 and g_b >= 0.0)):
            continue
        if not on_branch(_TYPE[e.kind], y_b, e.level):
            continue
        out.append(e)
    return out


#: How close (units of rounding of the time) a recorded event's root must be to a terminal
#: stop of a numeric flight to be taken as the stop's own instant: scipy locates each root to
#: 4 units of rounding (brentq's xtol and rtol), so equal functions' roots are within 8.
TIE_ULPS = 16.0


def reached_at_stop(user: Sequence[Event], before: tuple, stop: tuple,
                    skip: Iterable[int]) -> list[int]:
    """The indices of the recorded (non-terminal) events of ``user`` whose roots are at the
    instant of a terminal event that ended a piece of a numeric flight, ``stop = (t, y)``:
    on their side at ``before = (t, y)``, the last step's start, and at the stop within
    :data:`TIE_ULPS` units of rounding of its time of zero (the function's secant slope over
    the step times that span) -- roots that scipy drops when the terminal root sorts first
    among equal ones (two events of one function, a recorded altitude at a terminal one's
    level); the series methods keep such ties.  ``skip``: indices not to report (found
    already, holding at the piece's start, or not located on a rail)."""
    (t_p, y_p), (t_s, y_s) = before, stop
    span = TIE_ULPS * 2.220446049250313e-16 * max(1.0, abs(t_s))
    out = []
    for j, e in enumerate(user):
        if j in skip or e.terminal or t_s == t_p:
            continue
        g_p, g_s = value(e, y_p)[0], value(e, y_s)[0]
        reach = abs(g_s - g_p) / abs(t_s - t_p) * span
        if abs(g_s) <= reach and ((e.sign <= 0.0 and g_p > 0.0) or
                                  (e.sign >= 0.0 and g_p < 0.0)) and \
                on_branch(_TYPE[e.kind], y_s, e.level):
            out.append(j)
    return out


#: The start window of a numeric arc, relative to its span: a root of a function that holds
#: at the arc's start (zero there to rounding) found within it is the start itself.
START_WINDOW = 1e-9


def window_end(t0: float, t_stop: float) -> float:
    """The end of the start window of a numeric arc from ``t0`` towards ``t_stop``."""
    return t0 + START_WINDOW * abs(t_stop - t0) * (1.0 if t_stop >= t0 else -1.0)


def not_reached(user: Sequence[Event], found: Iterable[int], rail: bool,
                held: Sequence[bool], within_window: bool) -> set[int]:
    """The indices of the events of ``user`` that cannot be reached at the end of a numeric
    arc's last step (the ``skip`` of :func:`reached_at_stop` and of an arc's end): ``found``,
    those found in that step already (a root within rounding before its end); the path
    angles on a rail (not located there); and, while that end is ``within_window`` of the
    arc's start, those holding there (``held``).  The plain numeric flight
    (:mod:`gravturn.flight.arcs`) and the numeric sensitivities
    (:mod:`gravturn.sensitivities.reference_events`) share the rule."""
    return set(found) | {j for j, e in enumerate(user)
                         if (rail and e.kind == "path_angle") or (held[j] and within_window)}


def never(t: float, y: Any) -> float:
    """A scipy event function that never crosses (in place of one a flight does not locate:
    the speed-zero guard and the path angles on a rail, the ground of a descending arc)."""
    return 1.0


def scipy_functions(user: Iterable[Event], v_min: float) -> list:
    """Event functions for scipy's solve_ivp, in the order of :func:`build` (series=False)
    followed by the speed-zero guard: the one definition's
    (:func:`gravturn.series.event_functions.value_function`)."""
    fns = [scipy_function(EV_ALTITUDE, 0.0, True, -1.0)]  # the ground
    for e in user:
        # a path-angle function also vanishes at level + 180 deg: scipy must not stop there;
        # the caller filters the roots (on_branch) and applies terminality
        fns.append(scipy_function(_TYPE[e.kind], e.level, e.terminal and e.kind != "path_angle",
                                  e.sign))
    fns.append(scipy_function(EV_SPEED, v_min, True, -1.0))
    return fns


def scipy_function(etype: int, lv: float, terminal: bool, direction: float,
                   rail: tuple = NO_RAIL):
    """The scipy event function ``f(t, y)`` of type ``etype`` at level ``lv`` (the rail's
    ``(rcos, rsin, rx, rz)`` for a distance along it), with ``terminal`` and ``direction``."""
    fn = value_function(etype)

    def f(t, y):
        return fn(y, lv, *rail)
    f.terminal = terminal
    f.direction = direction
    return f
