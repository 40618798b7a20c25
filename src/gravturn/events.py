"""Events along a trajectory: ground impact, apogee, altitude and flight-path-angle crossings.

Every method locates events on its own dense output (the series polynomial of each step, or the
DOP853 interpolant of the reference) to the integrator's accuracy.  Two events are always on:

* ground impact: the altitude crosses z = 0 downwards (terminal, ``Status.GROUND_IMPACT``);
* speed zero: the speed falls to zero, where the gravity-turn model (thrust and drag tied to the
  velocity direction) is singular (terminal, ``Status.SPEED_ZERO``).

User events are :class:`Event` objects passed to :func:`gravturn.simulate`; a recorded event
appears in ``traj.events``, a terminal one also ends the flight with ``Status.EVENT``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Iterable

import numpy as np

from .errors import InputError
from .series.continuation import EV_ALTITUDE, EV_PATH_ANGLE, EV_SPEED_SIGN, EV_VERTICAL_SPEED

__all__ = ["Event", "EventRecord", "KINDS", "build", "GROUND", "SPEED_ZERO"]

#: Event kinds and what their ``value`` means.
KINDS = {
    "apogee": "vertical velocity w crosses 0 downwards (value ignored)",
    "altitude": "altitude z crosses value (m)",
    "vertical_speed": "vertical velocity w crosses value (m/s)",
    "path_angle": "flight path angle gamma crosses value (deg), e.g. 0 or 180 for a loop",
}
_TYPE = {"apogee": EV_VERTICAL_SPEED, "altitude": EV_ALTITUDE,
         "vertical_speed": EV_VERTICAL_SPEED, "path_angle": EV_PATH_ANGLE}
_DIRECTIONS = {"rising": 1.0, "falling": -1.0, "both": 0.0}

GROUND = "ground_impact"
SPEED_ZERO = "speed_zero"


@dataclass(frozen=True, kw_only=True, slots=True)
class Event:
    """An event to locate along the flight.

    Parameters
    ----------
    kind : {"apogee", "altitude", "vertical_speed", "path_angle"}
        What crosses a level (see :data:`KINDS`).
    value : float
        The level: m for altitude, m/s for vertical speed, degrees for the path angle.
    direction : {"both", "rising", "falling"}
        Which crossings count (apogee is always "falling").
    terminal : bool
        End the flight at the first such crossing (``Status.EVENT``).
    name : str
        Label in the results (defaults to the kind and value).
    """

    kind: str
    value: float = 0.0
    direction: str = "both"
    terminal: bool = False
    name: str = ""

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise InputError("event.kind", self.kind, "one of " + ", ".join(KINDS))
        if isinstance(self.value, bool) or not isinstance(self.value, (int, float)) \
                or not math.isfinite(self.value):
            raise InputError(f"event.{self.kind}.value", self.value, "a finite number")
        if self.kind == "path_angle" and not -180.0 <= self.value <= 180.0:
            raise InputError("event.path_angle.value", self.value, "-180 <= value <= 180 (deg)")
        if self.direction not in _DIRECTIONS:
            raise InputError("event.direction", self.direction, "one of " + ", ".join(_DIRECTIONS))
        if not isinstance(self.terminal, bool):
            raise InputError("event.terminal", self.terminal, "true or false")
        if not isinstance(self.name, str):
            raise InputError("event.name", self.name, "a str (empty: a name from the kind)")
        if self.kind == "apogee" and self.direction == "rising":
            raise InputError("event.apogee.direction", self.direction, "falling or both",
                             "an apogee is where w falls through 0")
        if not self.name:
            label = self.kind if self.kind == "apogee" else f"{self.kind}={self.value:g}"
            object.__setattr__(self, "name", label)

    @property
    def level(self) -> float:
        """Level in kernel units (angles in rad)."""
        if self.kind == "apogee":
            return 0.0
        return math.radians(self.value) if self.kind == "path_angle" else float(self.value)

    @property
    def sign(self) -> float:
        if self.kind == "apogee":
            return -1.0
        return _DIRECTIONS[self.direction]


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
    dirs = [-1.0]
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


def scipy_functions(user: Iterable[Event], v_min: float) -> list:
    """Event functions for scipy's solve_ivp, in the order of :func:`build` (series=False)
    followed by the speed-zero guard."""
    fns = []

    def ground(t, y):
        return y[1]
    ground.terminal = True
    ground.direction = -1.0
    fns.append(ground)
    for e in user:
        lv = e.level
        if e.kind == "altitude":
            def f(t, y, lv=lv):
                return y[1] - lv
        elif e.kind in ("apogee", "vertical_speed"):
            def f(t, y, lv=lv):
                return y[3] - lv
        else:
            cl, sl = math.cos(lv), math.sin(lv)

            def f(t, y, cl=cl, sl=sl):
                return y[3] * cl - y[2] * sl
        # a path-angle function also vanishes at level + 180 deg: scipy must not stop there;
        # the caller filters the roots and applies terminality
        f.terminal = e.terminal and e.kind != "path_angle"
        f.direction = e.sign
        fns.append(f)

    def speed_zero(t, y):
        return math.hypot(y[2], y[3]) - v_min
    speed_zero.terminal = True
    speed_zero.direction = -1.0
    fns.append(speed_zero)
    return fns
