"""The launch: initial time, position and velocity (eq 5), and the lift-off forms (regular start,
start from rest, launch rail, vertical rise and pitch-over kick)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from ..errors import MISSING, InputError
from .checks import (MAX_BURN_TIME, MAX_SPEED, MIN_NORMAL, FieldRange, Range, check_field,
                     cos_sin_deg, validate)


@dataclass(frozen=True, kw_only=True, slots=True)
class Launch:
    """Initial conditions at ``t0`` (eq 5).

    The velocity is stored as components ``(u0, w0)``; :meth:`from_speed` builds it from the speed
    and the flight path angle (eq 6).  ``gamma_deg`` is the flight path angle at ``t0``: it is
    derived from (u0, w0) when the speed is positive and must be given (or left to the lift-off
    rules) when the vehicle starts from rest.  With speed 0 and neither a rail nor a kick the
    start from rest is the analytic one along gamma*, ``cos(gamma*) = T sin(alpha+eps)/(m0 g)``
    (see :mod:`gravturn.series.liftoff`).

    Parameters
    ----------
    t0 : float
        Initial time, s.
    x0, z0 : float
        Initial downrange and altitude, m; ``z0 >= 0`` (the ground is z = 0).
    u0, w0 : float
        Initial horizontal and vertical velocity, m/s.
    gamma_deg : float or None
        Flight path angle at t0, degrees, in (-180, 180] (the rail angle with a rail).
    rail_length, rail_release_speed : float, optional
        A launch rail (or tower) at ``gamma_deg``: the velocity stays along it until the
        distance travelled along it reaches ``rail_length`` (m) or the speed reaches
        ``rail_release_speed`` (m/s); then free flight.  One of the two.
    kick_time, kick_speed, kick_deg : float, optional
        A vertical rise from rest until ``kick_time`` (s after t0) or ``kick_speed`` (m/s), then
        an instantaneous turn of the velocity by ``kick_deg`` towards +x (gamma = 90 - kick_deg),
        then the gravity turn.
    """

    t0: float = 0.0
    x0: float = 0.0
    z0: float = 0.0
    u0: float = 0.0
    w0: float = 0.0
    gamma_deg: float | None = None
    rail_length: float | None = None
    rail_release_speed: float | None = None
    kick_time: float | None = None
    kick_speed: float | None = None
    kick_deg: float | None = None

    def __post_init__(self) -> None:
        validate(self, "launch", LAUNCH_RANGES)
        for k in ("u0", "w0"):
            c = getattr(self, k)
            if c != 0.0 and abs(c) < MIN_NORMAL:
                raise InputError(f"launch.{k}", c, f"0 or {MIN_NORMAL:.4g} <= |{k}| <= "
                                 f"{MAX_SPEED:g} (m/s)",
                                 "a subnormal component has lost the precision of the direction")
        rail = self.rail_length is not None or self.rail_release_speed is not None
        kick = self.kick_time is not None or self.kick_speed is not None or self.kick_deg is not None
        if rail and kick:
            raise InputError("launch.rail_*/kick_*", "both given",
                             "either a launch rail (rail_length or rail_release_speed) or a "
                             "vertical rise with a pitch-over kick (kick_time or kick_speed, "
                             "kick_deg), not both")
        if self.rail_length is not None and self.rail_release_speed is not None:
            raise InputError("launch.rail_length/rail_release_speed",
                             [self.rail_length, self.rail_release_speed],
                             "one of rail_length or rail_release_speed, not both")
        if rail:
            if self.gamma_deg is None:
                raise InputError("launch.gamma_deg", MISSING, "0 < gamma_deg < 180 (deg)",
                                 "a launch rail needs its angle")
            if not 0.0 < self.gamma_deg < 180.0:
                raise InputError("launch.gamma_deg", self.gamma_deg, "0 < gamma_deg < 180 (deg)",
                                 "the rail angle")
            if self.rail_release_speed is not None and self.rail_release_speed <= self.speed:
                raise InputError("launch.rail_release_speed", self.rail_release_speed,
                                 f"rail_release_speed > speed = {self.speed:g} (m/s)")
        if kick:
            if (self.kick_time is None) == (self.kick_speed is None):
                raise InputError("launch.kick_time/kick_speed", [self.kick_time, self.kick_speed],
                                 "exactly one of kick_time (s after t0) or kick_speed (m/s)")
            if self.kick_deg is None:
                raise InputError("launch.kick_deg", MISSING, "-90 < kick_deg < 90 (deg)",
                                 "the pitch-over kick angle must be given")
            if self.speed != 0.0:
                raise InputError("launch.speed", self.speed, "0 (m/s) with a pitch-over kick",
                                 "the vertical rise starts from rest")
            if self.gamma_deg is not None and self.gamma_deg != 90.0:
                raise InputError("launch.gamma_deg", self.gamma_deg, "90 (deg) or absent",
                                 "the rise before the kick is vertical")
            object.__setattr__(self, "gamma_deg", 90.0)
        if self.speed > 0.0:
            g = math.degrees(math.atan2(self.w0, self.u0))
            if g == -180.0:  # atan2(-0.0, u < 0): the same direction as +180
                g = 180.0
            if self.gamma_deg is None:
                object.__setattr__(self, "gamma_deg", g)
            elif abs(wrap_deg(self.gamma_deg - g)) > 1e-9:
                raise InputError("launch.gamma_deg", self.gamma_deg,
                                 f"the direction of (u0, w0), {g:.12g} deg",
                                 "gamma_deg contradicts the velocity components")

    @classmethod
    def from_speed(cls, *, speed: float, gamma_deg: float | None, t0: float = 0.0,
                   x0: float = 0.0, z0: float = 0.0, **lift_off: Any) -> "Launch":
        """Launch state from the speed and flight path angle, eq (6).

        ``lift_off`` takes the rail and kick keys (``rail_length``, ``rail_release_speed``,
        ``kick_time``, ``kick_speed``, ``kick_deg``).
        """
        s = check_field("launch", "speed", speed, SPEED_RANGE)
        if gamma_deg is None:
            if s > 0.0:
                raise InputError("launch.gamma_deg", MISSING, "-180 < gamma_deg <= 180 (deg)",
                                 "a launch with positive speed needs its flight path angle")
            return cls(t0=t0, x0=x0, z0=z0, u0=0.0, w0=0.0, gamma_deg=None, **lift_off)
        gd = check_field("launch", "gamma_deg", gamma_deg, LAUNCH_RANGES["gamma_deg"])
        u0, w0 = velocity_components(s, gd)
        if direction_lost(s, u0, w0):
            raise InputError("launch.speed", speed,
                             f"0, or a speed whose components speed cos(gamma), speed sin(gamma) "
                             f"are 0 or at least {MIN_NORMAL:.4g} m/s",
                             f"u0 = {u0!r}, w0 = {w0!r} m/s underflow and lose the direction "
                             f"gamma_deg = {gd:g}")
        return cls(t0=t0, x0=x0, z0=z0, u0=u0, w0=w0, gamma_deg=gd, **lift_off)

    @property
    def mode(self) -> str:
        """Lift-off mode: ``"regular"`` (speed > 0, free flight), ``"rest"`` (from rest, the
        analytic start at gamma*), ``"rail"`` or ``"kick"`` (vertical rise and pitch-over)."""
        if self.rail_length is not None or self.rail_release_speed is not None:
            return "rail"
        if self.kick_deg is not None:
            return "kick"
        return "regular" if self.speed > 0.0 else "rest"

    @property
    def speed(self) -> float:
        """Initial speed ``v0``, eq (6a), m/s."""
        return math.hypot(self.u0, self.w0)

    @property
    def gamma(self) -> float | None:
        """Initial flight path angle in radians (None from rest without a direction)."""
        return None if self.gamma_deg is None else math.radians(self.gamma_deg)


def wrap_deg(d: float) -> float:
    return (d + 180.0) % 360.0 - 180.0


#: The range of the launch speed of :meth:`Launch.from_speed` (the case files' ``speed``).
SPEED_RANGE = FieldRange(0.0, MAX_SPEED, False, False, "m/s")

# Absolute times, positions and speeds are bounded so that double precision keeps the results
# to ~1e-12: use mission-elapsed time (an epoch of 1e9 s leaves only ~1e-7 s resolution), and
# the flat-earth, uniform-gravity model below 1000 km.
LAUNCH_RANGES: dict[str, Range] = {
    "t0": (-1.0e6, 1.0e6, False, False, "s, mission-elapsed"),
    "x0": (-1.0e8, 1.0e8, False, False, "m"),
    "z0": (0.0, 1.0e6, False, False, "m"),
    "u0": (-1.0e5, 1.0e5, False, False, "m/s"),
    "w0": (-1.0e5, 1.0e5, False, False, "m/s"),
    "gamma_deg": (-180.0, 180.0, True, False, "deg"),
    "rail_length": (0.0, 1.0e6, True, False, "m"),
    "rail_release_speed": (0.0, MAX_SPEED, True, False, "m/s"),
    "kick_time": (0.0, MAX_BURN_TIME, True, False, "s after t0"),
    "kick_speed": (0.0, MAX_SPEED, True, False, "m/s"),
    "kick_deg": (-90.0, 90.0, True, True, "deg"),
}


def velocity_components(speed: float, gamma_deg: float) -> tuple[float, float]:
    """``(u0, w0) = speed (cos gamma, sin gamma)``, exact at multiples of 90 degrees (eq (6),
    :meth:`Launch.from_speed`; the sweeps' batch starts)."""
    c, sn = cos_sin_deg(gamma_deg)
    return speed * c, speed * sn


def direction_lost(speed: float, u0: float, w0: float) -> bool:
    """Whether a positive ``speed``'s components ``u0``, ``w0`` have lost its direction: both
    0, or one nonzero and subnormal (what :meth:`Launch.from_speed` refuses)."""
    return speed > 0.0 and ((u0 == 0.0 and w0 == 0.0) or
                            any(x != 0.0 and abs(x) < MIN_NORMAL for x in (u0, w0)))
