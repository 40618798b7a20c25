"""The environment of a case: the earth (the paper's flat earth with uniform gravity, or a round
and rotating one) and the exponential atmosphere (eq 4b)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import InputError
from .checks import Range, validate

#: The earth models: the paper's flat earth (uniform ``g``) and a spherical one (``mu / r^2``).
EARTHS = ("flat", "round")
#: Defaults of the round earth: the WGS 84 gravitational parameter and equatorial radius.
MU_EARTH = 3.986004418e14
RADIUS_EARTH = 6.378137e6
#: The default ``g`` of the flat earth (the paper's Table 1), refused with a round earth.
G_DEFAULT = 9.81


@dataclass(frozen=True, kw_only=True, slots=True)
class Environment:
    """The earth and an isothermal exponential atmosphere (eq 4).

    Parameters
    ----------
    g : float
        Acceleration of gravity of the flat earth, m/s^2 (uniform; the paper's Table 1 prints
        the unit as m/s).  Not used with a round earth, and refused there if not the default.
    rho0 : float
        Atmospheric density at the launch altitude ``z0``, kg/m^3 (0 for vacuum).
    scale_height : float
        Density scale height ``ell`` of eq (4), m.
    earth : {"flat", "round"}
        The paper's flat earth (default), or a spherical earth whose gravity is ``mu / r^2``
        towards its centre (docs/theory.md, "Round and rotating earth").
    mu : float
        Gravitational parameter of the round earth, m^3/s^2.
    radius : float
        Radius of the round earth, m (the altitude ``z`` is counted from it).
    rotation_rate : float
        Rotation rate of the round earth, rad/s (0 on a flat earth): the motion is in the
        equatorial plane, a positive rate moves the surface downrange (an eastward launch);
        the atmosphere turns with the earth.
    """

    g: float = G_DEFAULT
    rho0: float = 1.225
    scale_height: float = 2.6e4
    earth: str = "flat"
    mu: float = MU_EARTH
    radius: float = RADIUS_EARTH
    rotation_rate: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.earth, str) or self.earth not in EARTHS:
            raise InputError("environment.earth", self.earth, '"flat" or "round"')
        validate(self, "environment", {**ENV_RANGES, **ROUND_RANGES})
        if self.earth == "round" and self.g != G_DEFAULT:
            raise InputError("environment.g", self.g, 'no g with environment.earth = "round"',
                             "gravity is mu / r^2 there: give mu and radius")
        if self.earth == "flat" and self.rotation_rate != 0.0:
            raise InputError("environment.rotation_rate", self.rotation_rate,
                             'a rotation_rate with environment.earth = "round" only (0 on a '
                             'flat earth)')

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

    def density(self, z: float, z0: float = 0.0) -> float:
        """Density at altitude ``z`` for a launch altitude ``z0``, eq (4b), kg/m^3."""
        return self.rho0 * math.exp(-(z - z0) / self.scale_height)


ENV_RANGES: dict[str, Range] = {
    "g": (0.0, 1.0e3, False, False, "m/s^2"),
    "rho0": (0.0, 1.0e3, False, False, "kg/m^3"),
    "scale_height": (0.0, 1.0e9, True, False, "m"),
}
#: The ranges of the round earth's fields (not swept on the family's arrays: a sweep over them
#: runs each point's case).
ROUND_RANGES: dict[str, Range] = {
    "mu": (0.0, 1.0e21, True, False, "m^3/s^2"),
    "radius": (1.0, 1.0e9, False, False, "m"),
    "rotation_rate": (-1.0e-2, 1.0e-2, False, False, "rad/s"),
}
