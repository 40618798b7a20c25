"""The environment of a case: uniform gravity and the exponential atmosphere (eq 4b)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from .checks import Range, validate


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
        validate(self, "environment", ENV_RANGES)

    def density(self, z: float, z0: float = 0.0) -> float:
        """Density at altitude ``z`` for a launch altitude ``z0``, eq (4b), kg/m^3."""
        return self.rho0 * math.exp(-(z - z0) / self.scale_height)


ENV_RANGES: dict[str, Range] = {
    "g": (0.0, 1.0e3, False, False, "m/s^2"),
    "rho0": (0.0, 1.0e3, False, False, "kg/m^3"),
    "scale_height": (0.0, 1.0e9, True, False, "m"),
}
