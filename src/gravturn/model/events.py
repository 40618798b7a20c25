"""Events: the configuration of a crossing to locate along the flight (:mod:`gravturn.events`
locates them)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from .. import _checks
from ..errors import InputError


#: Event kinds and what their ``value`` means (:class:`Event`; located by
#: :mod:`gravturn.events`).
EVENT_KINDS = {
    "apogee": "vertical velocity w crosses 0 downwards (value ignored)",
    "altitude": "altitude z crosses value (m)",
    "vertical_speed": "vertical velocity w crosses value (m/s)",
    "path_angle": "flight path angle gamma crosses value (deg), e.g. 0 or 180 for a loop",
}
EVENT_DIRECTIONS = {"rising": 1.0, "falling": -1.0, "both": 0.0}
#: The names of the events gravturn records of its own: the ground, zero speed
#: (:mod:`gravturn.events`), a launch rail's release, the pitch-over kick
#: (:mod:`gravturn.flight.launch`), the standard atmosphere's layer boundaries
#: (:mod:`gravturn.flight.layers`), which take them from here.
GROUND_IMPACT, SPEED_ZERO, RAIL_RELEASE, PITCH_OVER = ("ground_impact", "speed_zero",
                                                       "rail release", "pitch-over kick")
LAYER_EVENTS = ("layer boundary below", "layer boundary above")
#: No event of a case may take one of them (a flight it ends would read as ended by
#: gravturn's own).
RESERVED_NAMES = (GROUND_IMPACT, SPEED_ZERO, RAIL_RELEASE, PITCH_OVER, *LAYER_EVENTS)



@dataclass(frozen=True, kw_only=True, slots=True)
class Event:
    """An event to locate along the flight.

    Parameters
    ----------
    kind : {"apogee", "altitude", "vertical_speed", "path_angle"}
        What crosses a level (see :data:`EVENT_KINDS`).
    value : float
        The level: m for altitude, m/s for vertical speed, degrees for the path angle.
    direction : {"both", "rising", "falling"}
        Which crossings count (apogee is always "falling").
    terminal : bool
        End the flight at the first such crossing (``Status.EVENT``).  A function that is
        zero at the start (e.g. ``path_angle`` at the launch angle, ``altitude`` at the launch
        altitude) is no crossing there: neither recorded nor terminal (see :mod:`gravturn.events`).
    name : str
        Label in the results (defaults to the kind and value).
    """

    kind: str
    value: float = 0.0
    direction: str = "both"
    terminal: bool = False
    name: str = ""

    def __post_init__(self) -> None:
        _checks.choice("event.kind", self.kind, EVENT_KINDS)
        object.__setattr__(self, "value", _checks.real(f"event.{self.kind}.value", self.value,
                                                       allowed="a finite number"))
        if self.kind == "path_angle" and not -180.0 <= self.value <= 180.0:
            raise InputError("event.path_angle.value", self.value, "-180 <= value <= 180 (deg)")
        _checks.choice("event.direction", self.direction, EVENT_DIRECTIONS)
        if not isinstance(self.terminal, bool):
            raise InputError("event.terminal", self.terminal, "true or false")
        if not isinstance(self.name, str):
            raise InputError("event.name", self.name, "a str (empty: a name from the kind)")
        if self.name in RESERVED_NAMES:
            raise InputError("event.name", self.name, "a name other than those of gravturn's "
                             "own events (" + ", ".join(RESERVED_NAMES) + ")")
        if self.kind == "apogee" and self.value != 0.0:
            raise InputError("event.apogee.value", self.value, "0 or absent",
                             "an apogee is where w falls through 0; for another level use "
                             "vertical_speed")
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
        return EVENT_DIRECTIONS[self.direction]
