"""A state of the flight: :class:`State` (time, position, velocity, mass), scalars or arrays."""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np

__all__ = ["State"]


class State(NamedTuple):
    """A state of the flight (scalars, or arrays of equal length for several times).

    An immutable named tuple (cheap to make: a sweep creates millions).

    Attributes
    ----------
    t : time, s
    x, z : downrange and altitude, m
    u, w : horizontal and vertical velocity, m/s
    mass : vehicle mass ``m0 - c (t - t0)``, kg
    """

    t: Any
    x: Any
    z: Any
    u: Any
    w: Any
    mass: Any

    @property
    def speed(self) -> Any:
        """Speed ``sqrt(u^2 + w^2)``, m/s."""
        return np.hypot(self.u, self.w) if isinstance(self.u, np.ndarray) else math.hypot(self.u, self.w)

    @property
    def gamma(self) -> Any:
        """Flight path angle ``atan2(w, u)``, rad."""
        return np.arctan2(self.w, self.u) if isinstance(self.u, np.ndarray) else math.atan2(self.w, self.u)

    @property
    def gamma_deg(self) -> Any:
        """Flight path angle, degrees."""
        return np.degrees(self.gamma) if isinstance(self.u, np.ndarray) else math.degrees(self.gamma)

    def as_array(self) -> np.ndarray:
        """``(x, z, u, w)`` as a float array (shape (4,) or (4, n))."""
        return np.array([self.x, self.z, self.u, self.w], dtype=float)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict: t, x, z, u, w, speed, gamma_deg, mass."""
        conv = (lambda a: a.tolist()) if isinstance(self.u, np.ndarray) else float
        return {"t": conv(self.t), "x": conv(self.x), "z": conv(self.z), "u": conv(self.u),
                "w": conv(self.w), "speed": conv(self.speed), "gamma_deg": conv(self.gamma_deg),
                "mass": conv(self.mass)}
