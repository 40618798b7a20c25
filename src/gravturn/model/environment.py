"""The environment of a case: the earth (the paper's flat earth with uniform gravity, or a round
and rotating one) and the atmosphere (the paper's exponential one, eq 4b, or the U.S. Standard
Atmosphere 1976: :mod:`.atmosphere`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import InputError
from .atmosphere import ATMOSPHERES, M0, RSTAR, US76_LAYERS, US76_TOP, layer_index
from .checks import Range, validate

#: The earth models: the paper's flat earth (uniform ``g``) and a spherical one (``mu / r^2``).
EARTHS = ("flat", "round")
#: Defaults of the round earth: the WGS 84 gravitational parameter and equatorial radius.
MU_EARTH = 3.986004418e14
RADIUS_EARTH = 6.378137e6
#: The default ``g`` of the flat earth (the paper's Table 1), refused with a round earth.
G_DEFAULT = 9.81
#: The ratio of specific heats of air (the standard atmosphere's speed of sound).
GAMMA_AIR = 1.4
#: The defaults of the exponential atmosphere (the paper's Table 1) and its pressure at the
#: launch altitude (the standard's sea level), refused with ``atmosphere = "us76"``.
RHO0_DEFAULT, SCALE_HEIGHT_DEFAULT, P0_DEFAULT = 1.225, 2.6e4, 101325.0


@dataclass(frozen=True, kw_only=True, slots=True)
class Environment:
    """The earth and the atmosphere.

    Parameters
    ----------
    g : float
        Acceleration of gravity of the flat earth, m/s^2 (uniform; the paper's Table 1 prints
        the unit as m/s).  Not used with a round earth, and refused there if not the default.
    rho0 : float
        Density of the exponential atmosphere at the launch altitude ``z0``, kg/m^3 (0 for
        vacuum).
    scale_height : float
        Density scale height ``ell`` of eq (4), m.
    earth : {"flat", "round"}
        The paper's flat earth (default), or a spherical earth whose gravity is ``mu / r^2``
        towards its centre (docs/theory.md, "Round and rotating earth").
    mu : float
        Gravitational parameter of the round earth, m^3/s^2 (refused on a flat earth if not
        the default).
    radius : float
        Radius of the round earth, m (the altitude ``z`` is counted from it; refused on a flat
        earth if not the default).
    rotation_rate : float
        Rotation rate of the round earth, rad/s (0 on a flat earth): the motion is in the
        equatorial plane, a positive rate moves the surface downrange (an eastward launch);
        the atmosphere turns with the earth.
    atmosphere : {"exponential", "us76"}
        The paper's exponential atmosphere (default: ``rho0``, ``scale_height``, eq 4b), or
        the U.S. Standard Atmosphere 1976 (:mod:`gravturn.model.atmosphere`; altitude 0 is the
        surface; ``rho0``, ``scale_height`` and ``p0`` are refused with it unless at their
        defaults -- a case file refuses them whatever their value, given).
    p0 : float
        Pressure of the exponential atmosphere at ``z0``, Pa (it falls like the density): what
        an engine with an exit area (``Vehicle.exit_area``) thrusts against.
    """

    g: float = G_DEFAULT
    rho0: float = RHO0_DEFAULT
    scale_height: float = SCALE_HEIGHT_DEFAULT
    earth: str = "flat"
    mu: float = MU_EARTH
    radius: float = RADIUS_EARTH
    rotation_rate: float = 0.0
    atmosphere: str = "exponential"
    p0: float = P0_DEFAULT

    def __post_init__(self) -> None:
        if not isinstance(self.earth, str) or self.earth not in EARTHS:
            raise InputError("environment.earth", self.earth, '"flat" or "round"')
        if not isinstance(self.atmosphere, str) or self.atmosphere not in ATMOSPHERES:
            raise InputError("environment.atmosphere", self.atmosphere,
                             '"exponential" or "us76"')
        validate(self, "environment", {**ENV_RANGES, **ROUND_RANGES, **AIR_RANGES})
        if self.atmosphere == "us76":
            for name, default in (("rho0", RHO0_DEFAULT), ("scale_height", SCALE_HEIGHT_DEFAULT),
                                  ("p0", P0_DEFAULT)):
                if getattr(self, name) != default:
                    raise InputError(f"environment.{name}", getattr(self, name),
                                     f'no {name} with environment.atmosphere = "us76"',
                                     "the standard atmosphere gives density and pressure at "
                                     "every altitude")
        if self.earth == "round" and self.g != G_DEFAULT:
            raise InputError("environment.g", self.g, 'no g with environment.earth = "round"',
                             "gravity is mu / r^2 there: give mu and radius")
        if self.earth == "flat" and self.rotation_rate != 0.0:
            raise InputError("environment.rotation_rate", self.rotation_rate,
                             'a rotation_rate with environment.earth = "round" only (0 on a '
                             'flat earth)')
        for name, default in (("mu", MU_EARTH), ("radius", RADIUS_EARTH)):
            if self.earth == "flat" and getattr(self, name) != default:
                # (no effect on the flat earth: refused as a rotation_rate is, not ignored)
                raise InputError(f"environment.{name}", getattr(self, name),
                                 f'a {name} with environment.earth = "round" only',
                                 "the flat earth's gravity is g")

    @property
    def round(self) -> bool:
        """The earth is round (gravity ``mu / r^2``, the rotating local frame)."""
        return self.earth == "round"

    def weight_at(self, z: float) -> float:
        """The weight per unit mass of a body at rest on the ground at altitude ``z``, m/s^2:
        ``g`` on the flat earth, ``mu/r^2 - Om^2 r`` (``r = radius + z``) on a round one."""
        if not self.round:
            return self.g
        r = self.radius + z
        return self.mu / (r * r) - self.rotation_rate ** 2 * r

    @property
    def us76(self) -> bool:
        """The atmosphere is the 1976 standard's (layers, :mod:`.atmosphere`)."""
        return self.atmosphere == "us76"

    def air(self, z: float, z0: float = 0.0) -> tuple[float, float]:
        """``(density kg/m^3, pressure Pa)`` at altitude ``z`` for a launch altitude ``z0``."""
        if not self.us76:
            f = math.exp(-(z - z0) / self.scale_height)
            return self.rho0 * f, self.p0 * f
        rho, p, _ = US76_LAYERS[layer_index(z)].state(z)
        return rho, p

    def density(self, z: float, z0: float = 0.0) -> float:
        """Density at altitude ``z`` for a launch altitude ``z0``, kg/m^3 (eq 4b, or the
        standard atmosphere's)."""
        if not self.us76:
            return self.rho0 * math.exp(-(z - z0) / self.scale_height)
        return self.air(z, z0)[0]

    def speed_of_sound(self, z: float) -> float | None:
        """The speed of sound at altitude ``z``, m/s: ``sqrt(1.4 R* T/M0)`` with the standard
        atmosphere's temperature, up to 86 km (its seven layers); None above (the continuation
        defines density and pressure only) and in the exponential atmosphere, which has no
        temperature."""
        if not self.us76 or z > US76_TOP:
            return None
        return math.sqrt(GAMMA_AIR * RSTAR * US76_LAYERS[layer_index(z)].state(z)[2] / M0)

    def pressure(self, z: float, z0: float = 0.0) -> float:
        """Pressure at altitude ``z`` for a launch altitude ``z0``, Pa."""
        return self.air(z, z0)[1]


ENV_RANGES: dict[str, Range] = {
    "g": (0.0, 1.0e3, False, False, "m/s^2"),
    "rho0": (0.0, 1.0e3, False, False, "kg/m^3"),
    "scale_height": (0.0, 1.0e9, True, False, "m"),
}
#: The range of the exponential atmosphere's pressure at z0.
AIR_RANGES: dict[str, Range] = {"p0": (0.0, 1.0e9, False, False, "Pa")}
#: The ranges of the round earth's fields (not swept on the family's arrays: a sweep over them
#: runs each point's case).
ROUND_RANGES: dict[str, Range] = {
    "mu": (0.0, 1.0e21, True, False, "m^3/s^2"),
    "radius": (1.0, 1.0e9, False, False, "m"),
    "rotation_rate": (-1.0e-2, 1.0e-2, False, False, "rad/s"),
}
