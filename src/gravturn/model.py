"""The gravity-turn model of the paper, eqs (1)-(4), and the derived parameters of its Table 1.

Three frozen, keyword-only configuration objects describe a case, in SI units with angles in
degrees:

* :class:`Environment` -- uniform gravity ``g`` and the isothermal exponential atmosphere
  ``rho(z) = rho0 exp(-(z - z0)/scale_height)`` (eq 4b); ``rho0`` is the density at the launch
  altitude ``z0``.
* :class:`Vehicle` -- lift-off mass, constant thrust and propellant flow (eq 2), propellant mass,
  reference area, drag and lift coefficients, angle of attack ``alpha`` and thrust-vector angle
  ``eps`` (eq 3).
* :class:`Launch` -- initial time, position and velocity (eq 5).

:class:`Case` bundles them and exposes the derived parameters of the paper's Table 1 under the
paper's names (``m_star``, ``a``, ``b``, ``f``, ``t_star``, ``v_star``, ``b_ij``, ``f_ij``,
``burn_time``, ``mu1``).

Conventions (eq 1, 3): the state is (x, z, u, w) in an earth-fixed frame, x downrange, z up against
gravity.  The thrust acts along ``R(alpha + eps) vhat`` where ``R`` is the counter-clockwise
rotation; the aerodynamic force is ``-(1/2) rho S v^2 F vhat`` with ``F = [[A, B], [-B, A]]``,
``A = CD cos(alpha) + CL sin(alpha)`` (effective drag, along ``-vhat``) and
``B = CL cos(alpha) - CD sin(alpha)`` (effective lift, on the counter-clockwise normal of vhat).
Positive alpha and positive lift both turn the velocity counter-clockwise.

Every constructor validates its fields and raises :class:`gravturn.errors.InputError` naming the
field, its value and the allowed range.  Nothing else runs in a constructor.

Accepted ranges (Python or numpy reals, never bools), chosen so that every derived quantity --
the Table 1 parameters, ``T/c``, ``T/(m0 g)`` (g > 0), the burn time, the packed kernel parameters --
is finite and, where it must be, positive (e.g. ``a = m0^2 g/(c^2 ell) <= 1e48``):

* ``m0``: 1e-3 to 1e12 kg; ``propellant_mass`` below it, with a burn time of 1e-6 to 1e7 s;
* ``thrust``: 1e-6 to 1e12 N (a schedule's: 0 to 1e12 N); ``mass_flow``: 1e-9 to 1e9 kg/s;
* ``area``: up to 1e6 m^2; ``cd``: 0 to 1e3; ``cl``: -1e3 to 1e3; angles within +-90 deg;
* ``g``, ``rho0``: 0 to 1e3; ``scale_height``: 1e-3 to 1e9 m;
* ``t0``: +-1e6 s; ``x0``: +-1e8 m; ``z0``: 0 to 1e6 m; ``rail_length``: up to 1e6 m;
* speeds (``speed``, ``u0``, ``w0``, release and kick speeds): up to 1e5 m/s, and a nonzero
  velocity component at least 2.2e-308 m/s (a subnormal one has lost its direction);
* ``kick_time``, ``coast_time``, a schedule's ``t`` and a stage's burn with its schedule's
  flows: at most 1e7 s (:data:`MAX_BURN_TIME`, :data:`MAX_COAST_TIME`).
"""

from __future__ import annotations

import math
import numbers
import sys
from dataclasses import dataclass, field, fields
from typing import Any, Iterable

from . import _checks
from .errors import MISSING, InputError
from .methods import METHOD_NAMES  # noqa: F401  (re-exported: model.METHOD_NAMES)

__all__ = ["Environment", "Vehicle", "Launch", "Stage", "ScheduleEntry", "Case", "cos_sin_deg"]


# --------------------------------------------------------------------------------------------
# validation helpers


def is_real(value: Any) -> bool:
    """True for a real number: a Python or numpy int or float (not a bool, not complex)."""
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np_bool))


def _check(section: str, name: str, value: Any, lo: float | None, hi: float | None,
           lo_open: bool, hi_open: bool, unit: str, floor: float | None = None) -> float:
    """Return ``value`` as a float in the given range or raise an InputError naming it.

    ``floor`` is the smallest positive value accepted when ``lo`` is an open 0 (a smaller one
    would make a derived parameter underflow to 0 or overflow to inf).
    """
    if type(value) is float and -math.inf < value < math.inf \
            and (lo is None or (value > lo if lo_open else value >= lo)) \
            and (hi is None or (value < hi if hi_open else value <= hi)) \
            and (floor is None or value >= floor):
        return value  # the common case (sweeps validate every point): no text built
    allowed = _range_text(name, lo, hi, lo_open, hi_open, unit)
    if not is_real(value):
        raise InputError(f"{section}.{name}", value, f"a finite number, {allowed}")
    try:
        v = float(value)
    except (OverflowError, TypeError, ValueError):
        raise InputError(f"{section}.{name}", value, allowed) from None
    if not math.isfinite(v):
        raise InputError(f"{section}.{name}", value, f"a finite number, {allowed}")
    lo_ok = lo is None or (v > lo if lo_open else v >= lo)
    hi_ok = hi is None or (v < hi if hi_open else v <= hi)
    if not (lo_ok and hi_ok):
        raise InputError(f"{section}.{name}", value, allowed)
    if floor is not None and v < floor:
        raise InputError(f"{section}.{name}", value,
                         _range_text(name, floor, hi, False, hi_open, unit),
                         "too small: the model's derived parameters would underflow")
    return v


try:  # numpy is a dependency, but the model itself does not need it
    from numpy import bool_ as np_bool
except ImportError:  # pragma: no cover
    np_bool = bool


def _range_text(name: str, lo: float | None, hi: float | None, lo_open: bool, hi_open: bool,
                unit: str) -> str:
    u = f" ({unit})" if unit else ""
    if lo is None and hi is None:
        return f"any finite {name}{u}"
    left = "-inf <" if lo is None else f"{lo:g} {'<' if lo_open else '<='}"
    right = "< inf" if hi is None else f"{'<' if hi_open else '<='} {hi:g}"
    return f"{left} {name} {right}{u}"


def cos_sin_deg(angle_deg: float) -> tuple[float, float]:
    """Cosine and sine of an angle in degrees, exact at multiples of 90 degrees."""
    q, r = divmod(angle_deg, 90.0)
    if r == 0.0:
        return ((1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0))[int(q) % 4]
    a = math.radians(angle_deg)
    return math.cos(a), math.sin(a)


#: Longest burn time accepted (s): beyond it the step counts, not the physics, are the limit.
MAX_BURN_TIME = 1.0e7
#: Longest coast of a stage accepted (s), bounded like the burn time (a coast of 1e14 s leaves
#: no resolution in the flight's times and ends in a step collapse).
MAX_COAST_TIME = MAX_BURN_TIME
#: Largest speed accepted anywhere (launch speed, velocity components, release and kick
#: speeds), m/s.
MAX_SPEED = 1.0e5
#: Smallest positive normal double: a nonzero velocity component below it is subnormal and has
#: lost the precision of its direction.
MIN_NORMAL = sys.float_info.min
#: Shortest burn time accepted (s): a shorter one is not a flight (and a subnormal propellant
#: mass over a finite flow rounds to a burn time of exactly 0).
MIN_BURN_TIME = 1.0e-6

# A field's allowed range: (lo, hi, lo_open, hi_open, unit).
_Range = tuple[float | None, float | None, bool, bool, str]


#: Smallest positive values of the fields that divide a derived parameter (by section).
_FLOORS: dict[tuple[str, str], float] = {
    ("vehicle", "m0"): 1.0e-3,
    ("vehicle", "thrust"): 1.0e-6,
    ("vehicle", "mass_flow"): 1.0e-9,
    ("schedule", "mass_flow"): 1.0e-9,
    ("environment", "scale_height"): 1.0e-3,
}


def _validate(obj: Any, section: str, ranges: dict[str, _Range]) -> None:
    for f in fields(obj):
        value = getattr(obj, f.name)
        if f.name in ranges:
            if value is None and f.default is None:
                continue
            lo, hi, lo_open, hi_open, unit = ranges[f.name]
            object.__setattr__(obj, f.name,
                               _check(section, f.name, value, lo, hi, lo_open, hi_open, unit,
                                      _FLOORS.get((section, f.name))))


# --------------------------------------------------------------------------------------------
# configuration objects


@dataclass(frozen=True, kw_only=True, slots=True)
class Environment:
    """Uniform gravity and an isothermal exponential atmosphere (eq 4).

    Parameters
    ----------
    g : float
        Acceleration of gravity, m/s^2 (uniform; the paper's Table 1 prints the unit as m/s).
    rho0 : float
        Atmospheric density at the launch altitude ``z0``, kg/m^3 (0 for vacuum).
    scale_height : float
        Density scale height ``ell`` of eq (4), m.
    """

    g: float = 9.81
    rho0: float = 1.225
    scale_height: float = 2.6e4

    def __post_init__(self) -> None:
        _validate(self, "environment", _ENV_RANGES)

    def density(self, z: float, z0: float = 0.0) -> float:
        """Density at altitude ``z`` for a launch altitude ``z0``, eq (4b), kg/m^3."""
        return self.rho0 * math.exp(-(z - z0) / self.scale_height)


_ENV_RANGES: dict[str, _Range] = {
    "g": (0.0, 1.0e3, False, False, "m/s^2"),
    "rho0": (0.0, 1.0e3, False, False, "kg/m^3"),
    "scale_height": (0.0, 1.0e9, True, False, "m"),
}


@dataclass(frozen=True, kw_only=True, slots=True)
class Vehicle:
    """A single powered stage with constant thrust, flow and attitude angles (eqs 2, 3).

    Parameters
    ----------
    m0 : float
        Mass at ignition (the paper's lift-off mass), kg.
    thrust : float
        Thrust ``T``, N.
    mass_flow : float
        Propellant flow ``c = -dm/dt`` (eq 2a), kg/s.
    propellant_mass : float
        Propellant burned to burn-out, ``m0 - m1``, kg; must be less than ``m0``.
    area : float
        Reference (cross-sectional) area ``S``, m^2.
    cd, cl : float
        Drag and lift coefficients (eq 3b).
    alpha_deg : float
        Angle of attack, degrees, ``|alpha| < 90``.
    eps_deg : float
        Angle of the thrust with the rocket axis, degrees, ``|eps| < 90``.
    """

    m0: float
    thrust: float
    mass_flow: float
    propellant_mass: float
    area: float
    cd: float = 0.0
    cl: float = 0.0
    alpha_deg: float = 0.0
    eps_deg: float = 0.0

    def __post_init__(self) -> None:
        _validate(self, "vehicle", _VEH_RANGES)
        if not self.propellant_mass < self.m0:
            raise InputError("vehicle.propellant_mass", self.propellant_mass,
                             f"0 < propellant_mass < m0 = {self.m0:g} (kg)",
                             "the burn-out mass m1 = m0 - propellant_mass must be positive")
        if not self.propellant_mass / self.mass_flow >= MIN_BURN_TIME:
            raise InputError("vehicle.propellant_mass", self.propellant_mass,
                             f"propellant_mass >= mass_flow * {MIN_BURN_TIME:g} s = "
                             f"{self.mass_flow * MIN_BURN_TIME:.6g} (kg)",
                             f"the burn time propellant_mass / mass_flow must be at least "
                             f"{MIN_BURN_TIME:g} s")
        if not self.propellant_mass / self.mass_flow <= MAX_BURN_TIME:
            raise InputError("vehicle.mass_flow", self.mass_flow,
                             f"mass_flow >= propellant_mass / {MAX_BURN_TIME:g} s = "
                             f"{self.propellant_mass / MAX_BURN_TIME:.6g} (kg/s)",
                             f"the burn time propellant_mass / mass_flow must be at most "
                             f"{MAX_BURN_TIME:g} s")

    # eq (2b)
    def mass(self, t_since_ignition: float) -> float:
        """Mass ``m0 - c (t - t0)``, eq (2b), kg."""
        return self.m0 - self.mass_flow * t_since_ignition

    @property
    def burn_time(self) -> float:
        """Burn time ``t1 - t0 = (m0 - m1)/c``, s."""
        return self.propellant_mass / self.mass_flow

    @property
    def m1(self) -> float:
        """Burn-out mass ``m0 - propellant_mass``, kg."""
        return self.m0 - self.propellant_mass

    @property
    def exhaust_velocity(self) -> float:
        """Effective exhaust velocity ``T/c``, m/s."""
        return self.thrust / self.mass_flow

    @property
    def aero_AB(self) -> tuple[float, float]:
        """Effective drag and lift coefficients (A, B) of ``F = [[A, B], [-B, A]]``, eq (3b)."""
        ca, sa = cos_sin_deg(self.alpha_deg)
        return self.cd * ca + self.cl * sa, self.cl * ca - self.cd * sa

    @property
    def thrust_cos_sin(self) -> tuple[float, float]:
        """``cos(alpha + eps)``, ``sin(alpha + eps)`` of the thrust matrix, eq (3a)."""
        return cos_sin_deg(self.alpha_deg + self.eps_deg)


# The bounds keep every derived parameter (a, b, f, t*, v*, T/c, burn time; the packed kernel
# parameters) finite and nonzero in double precision: e.g. a = m0^2 g / (c^2 ell) <= 1e48.
_VEH_RANGES: dict[str, _Range] = {
    "m0": (0.0, 1.0e12, True, False, "kg"),
    "thrust": (0.0, 1.0e12, True, False, "N"),
    "mass_flow": (0.0, 1.0e9, True, False, "kg/s"),
    "propellant_mass": (0.0, 1.0e12, True, False, "kg"),
    "area": (0.0, 1.0e6, True, False, "m^2"),
    "cd": (0.0, 1.0e3, False, False, ""),
    "cl": (-1.0e3, 1.0e3, False, False, ""),
    "alpha_deg": (-90.0, 90.0, True, True, "deg"),
    "eps_deg": (-90.0, 90.0, True, True, "deg"),
}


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
        _validate(self, "launch", _LAUNCH_RANGES)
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
            elif abs(_wrap_deg(self.gamma_deg - g)) > 1e-9:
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
        s = _check("launch", "speed", speed, 0.0, MAX_SPEED, False, False, "m/s")
        if gamma_deg is None:
            if s > 0.0:
                raise InputError("launch.gamma_deg", MISSING, "-180 < gamma_deg <= 180 (deg)",
                                 "a launch with positive speed needs its flight path angle")
            return cls(t0=t0, x0=x0, z0=z0, u0=0.0, w0=0.0, gamma_deg=None, **lift_off)
        gd = _check("launch", "gamma_deg", gamma_deg, -180.0, 180.0, True, False, "deg")
        c, sn = cos_sin_deg(gd)
        u0, w0 = s * c, s * sn
        if s > 0.0 and ((u0 == 0.0 and w0 == 0.0)
                        or any(x != 0.0 and abs(x) < MIN_NORMAL for x in (u0, w0))):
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


def _wrap_deg(d: float) -> float:
    return (d + 180.0) % 360.0 - 180.0


# Absolute times, positions and speeds are bounded so that double precision keeps the results
# to ~1e-12: use mission-elapsed time (an epoch of 1e9 s leaves only ~1e-7 s resolution), and
# the flat-earth, uniform-gravity model below 1000 km.
_LAUNCH_RANGES: dict[str, _Range] = {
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


@dataclass(frozen=True, kw_only=True, slots=True)
class ScheduleEntry:
    """A change of the engine or attitude within a stage, at ``t`` seconds after ignition.

    With the stage's ``interpolate = "step"`` (the default) the given values replace the
    vehicle's from ``t`` on (the paper's "step-by-step variation" after eq (10)); with
    ``interpolate = "linear"`` they are knots of piecewise-linear schedules (see
    :class:`Stage`).  Series segments never straddle an entry.

    Parameters
    ----------
    t : float
        Time after ignition, s (> 0, before the propellant is exhausted).
    thrust, mass_flow : float, optional
        New thrust (N) and propellant flow (kg/s), e.g. throttling.
    alpha_deg, eps_deg : float, optional
        New angle of attack and thrust-vector angle, degrees.
    """

    t: float
    thrust: float | None = None
    mass_flow: float | None = None
    alpha_deg: float | None = None
    eps_deg: float | None = None

    def __post_init__(self) -> None:
        _validate(self, "schedule", _SCHED_RANGES)
        if all(getattr(self, k) is None for k in SCHEDULE_QUANTITIES):
            raise InputError("schedule", f"t = {self.t:g}",
                             "at least one of thrust, mass_flow, alpha_deg, eps_deg")


#: The quantities a schedule can change (the keys of a :class:`ScheduleEntry` besides ``t``).
SCHEDULE_QUANTITIES = ("thrust", "mass_flow", "alpha_deg", "eps_deg")

#: How a stage's schedule fills the time between its entries: "step" (piecewise-constant, each
#: entry's values hold until the next) or "linear" (piecewise-linear through the entries).
INTERPOLATIONS = ("step", "linear")

_SCHED_RANGES: dict[str, _Range] = {
    "t": (0.0, MAX_BURN_TIME, True, False, "s after ignition"),
    "thrust": (0.0, 1.0e12, False, False, "N"),
    "mass_flow": (0.0, 1.0e9, True, False, "kg/s"),
    "alpha_deg": (-90.0, 90.0, True, True, "deg"),
    "eps_deg": (-90.0, 90.0, True, True, "deg"),
}


#: The angles a pitch program can give (:class:`Stage` ``pitch_angle``).
PITCH_ANGLES = ("alpha_deg", "eps_deg")


def _pitch_rows(rows: Any, angle: str) -> tuple[tuple[float, float], ...]:
    """A pitch table as a tuple of ``(t, value)`` floats, or an InputError naming the row."""
    allowed = "a list of [t, deg] rows, e.g. pitch = [[10.0, 0.5], [60.0, 3.0]]"
    if isinstance(rows, (str, bytes, dict)) or not isinstance(rows, Iterable):
        raise InputError("stage.pitch", rows, allowed)
    out: list[tuple[float, float]] = []
    lo, hi = _SCHED_RANGES[angle][:2]
    for j, row in enumerate(rows, 1):
        if (isinstance(row, (str, bytes, dict)) or not isinstance(row, Iterable)
                or len(row := tuple(row)) != 2 or not all(is_real(v) for v in row)
                or not all(math.isfinite(float(v)) for v in row)):
            raise InputError(f"stage.pitch.{j}", row, "a row [t, value] of two finite numbers "
                             "(s after ignition, deg)")
        t, value = float(row[0]), float(row[1])
        prev = out[-1][0] if out else 0.0
        if not (prev < t <= MAX_BURN_TIME):
            raise InputError(f"stage.pitch.{j}", list(row), f"t > {prev:g} (s): rows in "
                             f"increasing time after ignition")
        if not lo < value < hi:
            raise InputError(f"stage.pitch.{j}", list(row), f"{lo:g} < {angle} < {hi:g} (deg)")
        out.append((t, value))
    return tuple(out)


@dataclass(frozen=True, kw_only=True, slots=True)
class Stage:
    """One powered stage flown in sequence (the paper's "any subsequent powered upper stage").

    Parameters
    ----------
    vehicle : Vehicle
        The stage's mass at ignition (``m0``), engine, propellant and aerodynamics.
    schedule : tuple of ScheduleEntry
        Changes of thrust, flow, alpha, eps (times after ignition).
    interpolate : {"step", "linear"}
        "step" (default): each entry's values hold from its time until the next entry that
        changes them (piecewise-constant).  "linear": each quantity is piecewise-linear through
        its knots -- the vehicle's value at ignition and every entry that gives it -- and holds
        its last knot's value after it; so a thrust given at 60 s only ramps linearly from the
        ignition value to it over 0..60 s (add an entry with the old value to hold it first).
        The mass then falls quadratically within an interval of varying flow.  Linear schedules
        fly with method III and the numeric reference; methods I and II, the two-point
        problem, and a lift-off phase (start from rest, rail, vertical rise) flown while a
        quantity varies are refused.
    pitch : tuple of (t, value)
        A pitch program: ``pitch_angle`` (deg) at times after ignition (s, > 0, increasing,
        before the propellant is exhausted), as knots of that angle beside the vehicle's value
        at ignition; interpolated as the schedule is (``interpolate``).  The schedule entries
        then do not give that angle.
    pitch_angle : {"alpha_deg", "eps_deg"}
        The angle the pitch program gives: the angle of attack (default) or the thrust angle.
    jettison_mass : float
        Mass dropped at this stage's burn-out (its dry mass), kg.
    coast_time : float
        Unpowered flight after burn-out (and jettison) before the next stage ignites, s.
    coast_area, coast_cd, coast_cl, coast_alpha_deg : float or None
        The aerodynamics of that coast (reference area in m^2, drag and lift coefficients,
        angle of attack in deg).  None (the default) keeps the stage's own: the coast flies
        with the burned-out stage's ``area``, ``cd``, ``cl`` and its vehicle table's
        ``alpha_deg`` (not the last schedule entry's), thrust zero.  See
        :meth:`coast_aerodynamics`.
    """

    vehicle: Vehicle
    schedule: tuple[ScheduleEntry, ...] = ()
    interpolate: str = "step"
    pitch: tuple[tuple[float, float], ...] = ()
    pitch_angle: str = "alpha_deg"
    jettison_mass: float = 0.0
    coast_time: float = 0.0
    coast_area: float | None = None
    coast_cd: float | None = None
    coast_cl: float | None = None
    coast_alpha_deg: float | None = None

    def coast_aerodynamics(self) -> dict[str, float]:
        """``area``, ``cd``, ``cl``, ``alpha_deg``, ``eps_deg`` of the coast after this stage:
        the ``coast_*`` values where given, else the stage vehicle's own (the convention of
        every coast: see the class docstring)."""
        v = self.vehicle
        pick = (lambda own, mine: own if mine is None else mine)
        return {"area": pick(v.area, self.coast_area), "cd": pick(v.cd, self.coast_cd),
                "cl": pick(v.cl, self.coast_cl),
                "alpha_deg": pick(v.alpha_deg, self.coast_alpha_deg), "eps_deg": v.eps_deg}

    def __post_init__(self) -> None:
        if not isinstance(self.vehicle, Vehicle):
            raise InputError("stage.vehicle", type(self.vehicle).__name__, "a gravturn.Vehicle")
        if not isinstance(self.schedule, (tuple, list)):
            raise InputError("stage.schedule", type(self.schedule).__name__,
                             "a tuple or list of gravturn.ScheduleEntry")
        object.__setattr__(self, "schedule", tuple(self.schedule))
        if not isinstance(self.interpolate, str) or self.interpolate not in INTERPOLATIONS:
            raise InputError("stage.interpolate", self.interpolate,
                             'one of "step", "linear"')
        if not isinstance(self.pitch_angle, str) or self.pitch_angle not in PITCH_ANGLES:
            raise InputError("stage.pitch_angle", self.pitch_angle,
                             'one of "alpha_deg", "eps_deg"')
        object.__setattr__(self, "pitch", _pitch_rows(self.pitch, self.pitch_angle))
        _validate(self, "stage", _STAGE_RANGES)
        prev = 0.0
        for j, e in enumerate(self.schedule, 1):
            if not isinstance(e, ScheduleEntry):
                raise InputError(f"stage.schedule.{j}", type(e).__name__, "ScheduleEntry items")
            if e.t <= prev:
                raise InputError(f"stage.schedule.{j}.t", e.t,
                                 f"t > {prev:g} (s), entries in increasing time")
            prev = e.t
            if self.pitch and getattr(e, self.pitch_angle) is not None:
                raise InputError(f"stage.schedule.{j}.{self.pitch_angle}",
                                 getattr(e, self.pitch_angle),
                                 f"no {self.pitch_angle} in the schedule of a stage whose "
                                 f"pitch program gives it (pitch_angle)")
        ivs = self.intervals()
        t_exh = ivs[-1][1]
        if self.schedule and self.schedule[-1].t >= t_exh:
            raise InputError(f"stage.schedule.{len(self.schedule)}.t", self.schedule[-1].t,
                             f"0 < t < {t_exh:.6g} (s), before the propellant is exhausted")
        if self.pitch and self.pitch[-1][0] >= t_exh:
            raise InputError(f"stage.pitch.{len(self.pitch)}", list(self.pitch[-1]),
                             f"rows with 0 < t < {t_exh:.6g} (s), before the propellant is "
                             f"exhausted")
        if not t_exh <= MAX_BURN_TIME:
            # only a schedule's smaller flow can lengthen the vehicle's (bounded) burn time
            j = max(j for j, e in enumerate(self.schedule, 1) if e.mass_flow is not None)
            raise InputError(f"stage.schedule.{j}.mass_flow", self.schedule[j - 1].mass_flow,
                             f"a flow that burns the propellant within {MAX_BURN_TIME:g} s "
                             f"of ignition", f"the propellant would last {t_exh:.6g} s")
        if self.jettison_mass >= self.vehicle.m1:
            raise InputError("stage.jettison_mass", self.jettison_mass,
                             f"0 <= jettison_mass < m1 = {self.vehicle.m1:g} (kg)")

    @property
    def varies(self) -> bool:
        """True if some scheduled quantity changes continuously (a linear schedule with an
        entry that changes a value)."""
        return any(p[k + "_rate"] != 0.0 for _, _, p in self.intervals()
                   for k in SCHEDULE_QUANTITIES)

    def _knots(self) -> dict[str, list[tuple[float, float]]]:
        v = self.vehicle
        knots = {k: [(0.0, float(getattr(v, k)))] for k in SCHEDULE_QUANTITIES}
        for e in self.schedule:
            for k in SCHEDULE_QUANTITIES:
                if getattr(e, k) is not None:
                    knots[k].append((e.t, float(getattr(e, k))))
        knots[self.pitch_angle].extend(self.pitch)
        return knots

    def intervals(self) -> list[tuple[float, float, dict[str, float]]]:
        """The schedule's intervals ``(t_from, t_to, params)`` in s after ignition, up to the
        exhaustion of the propellant; the single source of a stage's engine and mass history.

        ``params`` holds, at ``t_from``: ``thrust``, ``mass_flow``, ``alpha_deg``,
        ``eps_deg``, their rates of change over the interval (``thrust_rate`` in N/s,
        ``mass_flow_rate`` in kg/s^2, ``alpha_deg_rate``, ``eps_deg_rate`` in deg/s; zero for
        a step schedule) and the mass ``m_start`` (kg).
        """
        knots = self._knots()
        linear = self.interpolate == "linear"
        edges = sorted({0.0, *(e.t for e in self.schedule), *(t for t, _ in self.pitch)})
        out = []
        m = self.vehicle.m0
        left = self.vehicle.propellant_mass
        for j, ta in enumerate(edges):
            p: dict[str, float] = {}
            for k in SCHEDULE_QUANTITIES:
                kn = knots[k]
                i = max(i for i, (tk, _) in enumerate(kn) if tk <= ta)
                if linear and i + 1 < len(kn):
                    (t0, v0), (t1, v1) = kn[i], kn[i + 1]
                    rate = (v1 - v0) / (t1 - t0)
                    p[k], p[k + "_rate"] = v0 + rate * (ta - t0), rate
                else:
                    p[k], p[k + "_rate"] = kn[i][1], 0.0
            p["m_start"] = m
            c, r = p["mass_flow"], p["mass_flow_rate"]
            tb = edges[j + 1] if j + 1 < len(edges) else math.inf
            used = c * (tb - ta) + 0.5 * r * (tb - ta) ** 2 if tb < math.inf else math.inf
            if used >= left:
                # exhausted within: c s + r s^2/2 = left (the flow stays positive, so the
                # root is real); the form without cancellation
                s = 2.0 * left / (c + math.sqrt(max(c * c + 2.0 * r * left, 0.0)))
                out.append((ta, ta + s, p))
                return out
            out.append((ta, tb, p))
            m -= used
            left -= used
        raise AssertionError("the last interval is unbounded")

    def mass_at(self, t_after_ignition: float) -> float:
        """Mass of the stage at ``t_after_ignition`` (s) with its flow schedule, kg."""
        for ta, tb, p in self.intervals():
            if t_after_ignition <= tb:
                s = t_after_ignition - ta
                return p["m_start"] - p["mass_flow"] * s - 0.5 * p["mass_flow_rate"] * s * s
        return self.vehicle.m1

    @property
    def exhaust_time(self) -> float:
        """Time after ignition when the propellant is exhausted (with the schedule), s."""
        return self.intervals()[-1][1]


_STAGE_RANGES: dict[str, _Range] = {
    "jettison_mass": (0.0, None, False, True, "kg"),
    "coast_time": (0.0, MAX_COAST_TIME, False, False, "s"),
    "coast_area": _VEH_RANGES["area"],
    "coast_cd": _VEH_RANGES["cd"],
    "coast_cl": _VEH_RANGES["cl"],
    "coast_alpha_deg": _VEH_RANGES["alpha_deg"],
}


#: The largest step budget accepted (a flight of the paper's vehicle takes tens of steps; the
#: counters of the compiled kernels are int64, and a budget near 2**63 overflowed to none):
#: simulate, the CLI's --max-steps and the saved-result schema read this one number.
MAX_STEPS = 10**9


# --------------------------------------------------------------------------------------------
# events (the configuration; gravturn.events locates them)

#: Event kinds and what their ``value`` means (:class:`Event`; located by
#: :mod:`gravturn.events`).
EVENT_KINDS = {
    "apogee": "vertical velocity w crosses 0 downwards (value ignored)",
    "altitude": "altitude z crosses value (m)",
    "vertical_speed": "vertical velocity w crosses value (m/s)",
    "path_angle": "flight path angle gamma crosses value (deg), e.g. 0 or 180 for a loop",
}
_EVENT_DIRECTIONS = {"rising": 1.0, "falling": -1.0, "both": 0.0}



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
        _checks.choice("event.direction", self.direction, _EVENT_DIRECTIONS)
        if not isinstance(self.terminal, bool):
            raise InputError("event.terminal", self.terminal, "true or false")
        if not isinstance(self.name, str):
            raise InputError("event.name", self.name, "a str (empty: a name from the kind)")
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
        return _EVENT_DIRECTIONS[self.direction]


@dataclass(frozen=True, kw_only=True, slots=True)
class Case:
    """One gravity-turn problem: environment, vehicle and launch state.

    The properties are the derived parameters of the paper's Table 1, with the paper's names.
    """

    environment: Environment = field(default_factory=Environment)
    vehicle: Vehicle | None = None
    launch: Launch = field(default_factory=Launch)
    stages: tuple[Stage, ...] = ()
    name: str = ""
    #: Events located on every flight of the case (:class:`gravturn.Event`; ``[[event]]``
    #: tables of a case file), before those passed to :func:`gravturn.simulate`.
    events: tuple[Any, ...] = ()
    # kernel parameter vector, packed once on first use (see gravturn.dynamics.pack), and the
    # prepared kernel inputs of simulate's fast path, by (method, tol, max_steps)
    _packed: Any = field(default=None, init=False, repr=False, compare=False, hash=False)
    _fast: dict = field(default_factory=dict, init=False, repr=False, compare=False, hash=False)

    def __post_init__(self) -> None:
        for fname, typ in (("environment", Environment), ("launch", Launch)):
            if not isinstance(getattr(self, fname), typ):
                raise InputError(fname, type(getattr(self, fname)).__name__,
                                 f"a gravturn.{typ.__name__}")
        if not isinstance(self.name, str):
            raise InputError("name", self.name, "a str (the case's name)")
        try:
            self.name.encode("utf-8")
        except UnicodeEncodeError:
            raise InputError("name", self.name, "Unicode text (no lone surrogates), the "
                             "case's name as a case file can hold it") from None
        if not isinstance(self.stages, (tuple, list)):
            raise InputError("stages", type(self.stages).__name__,
                             "a tuple or list of gravturn.Stage (one or more stages)")
        stages = tuple(self.stages)
        for k, st in enumerate(stages):
            if not isinstance(st, Stage):
                raise InputError(f"stages[{k + 1}]", type(st).__name__, "a gravturn.Stage")
        if self.vehicle is not None and not isinstance(self.vehicle, Vehicle):
            raise InputError("vehicle", type(self.vehicle).__name__, "a gravturn.Vehicle")
        if self.vehicle is not None and stages:
            if stages[0].vehicle != self.vehicle:
                raise InputError("vehicle/stages", "both given",
                                 "a single vehicle or a list of stages, not both")
        elif self.vehicle is not None:
            stages = (Stage(vehicle=self.vehicle),)
        elif not stages:
            raise InputError("vehicle", MISSING, "a gravturn.Vehicle (or stages)")
        for k, st in enumerate(stages):
            if k > 0:
                prev = stages[k - 1]
                avail = prev.vehicle.m1 - prev.jettison_mass
                if abs(st.vehicle.m0 - avail) > 1e-9 * avail:
                    raise InputError(f"stage.{k + 1}.m0", st.vehicle.m0,
                                     f"m1 - jettison_mass of stage {k} = {avail:.10g} (kg)",
                                     "the mass at ignition follows from the previous stage")
        object.__setattr__(self, "stages", stages)
        object.__setattr__(self, "vehicle", stages[0].vehicle)
        if self.events != ():
            if not isinstance(self.events, (tuple, list)):
                raise InputError("events", type(self.events).__name__,
                                 "a tuple or list of gravturn.Event")
            names: set[str] = set()
            for k, e in enumerate(self.events):
                if not isinstance(e, Event):
                    raise InputError(f"events[{k + 1}]", type(e).__name__, "a gravturn.Event")
                if e.name in names:  # results are looked up by name
                    raise InputError(f"events[{k + 1}].name", e.name, "a name no other event "
                                     "of the case has")
                names.add(e.name)
            object.__setattr__(self, "events", tuple(self.events))

    # --- Table 1, calculated parameters -------------------------------------------------------
    @property
    def m_star(self) -> float:
        """Reference mass ``m* = rho0 S ell``, eq (14b), kg."""
        return self.environment.rho0 * self.vehicle.area * self.environment.scale_height

    @property
    def a(self) -> float:
        """Weight parameter ``a = m0^2 g / (c^2 ell)``, eq (12a)."""
        v, e = self.vehicle, self.environment
        return v.m0 ** 2 * e.g / (v.mass_flow ** 2 * e.scale_height)

    @property
    def b(self) -> float:
        """Thrust parameter ``b = m0 T / (c^2 ell)``, eq (13b)."""
        v, e = self.vehicle, self.environment
        return v.m0 * v.thrust / (v.mass_flow ** 2 * e.scale_height)

    @property
    def f(self) -> float:
        """Aerodynamic parameter ``f = m* / (2 m0)``, eq (14c)."""
        return self.m_star / (2.0 * self.vehicle.m0)

    @property
    def t_star(self) -> float:
        """Reference time ``t* - t0 = m0/c`` (burn time if all mass were propellant), s."""
        return self.vehicle.m0 / self.vehicle.mass_flow

    @property
    def v_star(self) -> float:
        """Reference velocity ``v* = c ell / m0``, eq (18a), m/s."""
        return self.vehicle.mass_flow * self.environment.scale_height / self.vehicle.m0

    @property
    def b_ij(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """Dimensionless thrust matrix ``b R(alpha + eps)``, eq (13a)."""
        c, s = self.vehicle.thrust_cos_sin
        b = self.b
        return ((b * c, -b * s), (b * s, b * c))

    @property
    def f_ij(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """Dimensionless aerodynamic matrix ``f F_ij``, eq (14a)."""
        A, B = self.vehicle.aero_AB
        f = self.f
        return ((f * A, f * B), (-f * B, f * A))

    @property
    def burn_time(self) -> float:
        """Burn time ``t1 - t0`` of the first stage (with its schedule), s."""
        return self.stages[0].exhaust_time

    @property
    def t1(self) -> float:
        """Burn-out (propellant exhausted) time of the first stage, s."""
        return self.launch.t0 + self.burn_time

    @property
    def t_final(self) -> float:
        """End of the flight plan: the last stage's burn-out plus its coast, if every stage
        ignites on time, s."""
        t = self.launch.t0
        for k, st in enumerate(self.stages):
            t += st.exhaust_time
            if k < len(self.stages) - 1 or st.coast_time:
                t += st.coast_time
        return t

    @property
    def display_name(self) -> str:
        """The name as reports print it: control characters escaped (a name may hold any
        text; a newline or an ANSI escape must not reach a terminal raw), "case" if empty."""
        if not self.name:
            return "case"
        return "".join(c if c.isprintable() else c.encode("unicode_escape").decode("ascii")
                       for c in self.name)

    @property
    def single_stage(self) -> bool:
        """True for one stage with no schedule and no coast (the paper's setting)."""
        st = self.stages
        return (len(st) == 1 and not st[0].schedule and not st[0].pitch
                and st[0].coast_time == 0.0)

    @property
    def mu1(self) -> float:
        """Residual mass fraction at burn-out ``m1/m0``, eq (23)."""
        return self.vehicle.m1 / self.vehicle.m0

    @property
    def tau1(self) -> float:
        """Burned mass fraction at burn-out ``1 - m1/m0``, eq (11a)."""
        return self.vehicle.propellant_mass / self.vehicle.m0

    @property
    def ideal_delta_v(self) -> float:
        """Ideal velocity increment ``(T/c) ln(m0/m1)`` (rocket equation) of the first stage
        (the paper's vehicle), m/s; :attr:`total_ideal_delta_v` sums every stage."""
        return self.vehicle.exhaust_velocity * math.log(self.vehicle.m0 / self.vehicle.m1)

    @property
    def total_ideal_delta_v(self) -> float:
        """Ideal velocity increment of the whole vehicle, m/s: the rocket equation summed over
        every stage and every interval of its schedule, ``sum (T/c) ln(m_a/m_b)`` (no gravity,
        drag or steering losses); on an interval of a varying linear schedule the integral of
        ``T(t)/m(t)``, by Gauss-Legendre quadrature (8 panels of 16 points: the integrand is
        analytic there, so this is exact to rounding)."""
        dv = 0.0
        for st in self.stages:
            for ta, tb, p in st.intervals():
                m, c, r = p["m_start"], p["mass_flow"], p["mass_flow_rate"]
                if p["thrust_rate"] == 0.0 and r == 0.0:
                    dv += p["thrust"] / c * math.log(m / (m - c * (tb - ta)))
                    continue
                import numpy as np  # numpy's Gauss-Legendre rule; model imports it only here
                x, wq = np.polynomial.legendre.leggauss(16)
                for k in range(8):
                    a, b = (tb - ta) * k / 8, (tb - ta) * (k + 1) / 8
                    s_ = 0.5 * (b - a) * x + 0.5 * (a + b)
                    dv += 0.5 * (b - a) * float(np.sum(
                        wq * (p["thrust"] + p["thrust_rate"] * s_) / (m - (c + 0.5 * r * s_) * s_)))
        return dv

    def table1(self) -> dict[str, float]:
        """The calculated parameters of Table 1 as a flat dict keyed by the paper's symbols."""
        (b11, b12), (b21, b22) = self.b_ij
        (f11, f12), (f21, f22) = self.f_ij
        return {
            "m_star": self.m_star, "a": self.a, "b": self.b, "f": self.f,
            "t_star": self.t_star, "v_star": self.v_star, "burn_time": self.burn_time,
            "mu1": self.mu1, "b11": b11, "b12": b12, "b21": b21, "b22": b22,
            "f11": f11, "f12": f12, "f21": f21, "f22": f22,
        }

    def replace(self, **sections: Any) -> "Case":
        """A copy with whole sections replaced.

        Parameters
        ----------
        **sections
            Any of ``environment=``, ``launch=``, ``name=``, ``events=``, ``vehicle=`` (the vehicle of the
            first stage; a single-vehicle case stays one, a staged case keeps its schedule,
            jettison and coast and its later stages) and ``stages=`` (the whole list of stages;
            the vehicle follows from the first).

        Returns
        -------
        Case
            The new case, validated like any other.

        Raises
        ------
        InputError
            For an unknown section, or a section that does not validate.
        """
        import dataclasses
        known = ("environment", "vehicle", "launch", "stages", "name", "events")
        for key in sections:
            if key not in known:
                raise InputError(f"Case.replace({key}=...)", sections[key],
                                 "keyword arguments " + ", ".join(known))
        if "vehicle" in sections and "stages" not in sections:
            veh = sections["vehicle"]
            if not isinstance(veh, Vehicle):
                raise InputError("vehicle", type(veh).__name__, "a gravturn.Vehicle")
            first = dataclasses.replace(self.stages[0], vehicle=veh)
            sections["stages"] = (first,) + self.stages[1:]
        elif "stages" in sections and "vehicle" not in sections:
            sections["vehicle"] = None
        return dataclasses.replace(self, **sections)
