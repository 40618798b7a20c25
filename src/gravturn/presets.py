"""Built-in cases.

``paper``
    The paper's Table 1 vehicle (alpha = 2 deg, eps = 0) launched from rest at the origin, the
    launch angle left to the lift-off rules.
``paper-regular``
    The same vehicle starting at 50 m/s with a flight path angle of 80 deg (a regular start).
"""

from __future__ import annotations

from typing import Any

__all__ = ["PRESETS", "preset_dict"]

_TABLE1_ENV = {"g": 9.81, "rho0": 1.225, "scale_height": 2.6e4}
_TABLE1_VEHICLE = {
    "m0": 7.77e5, "thrust": 1.555e7, "mass_flow": 2.029e3, "propellant_mass": 2.841e5,
    "area": 37.6, "cd": 0.15, "cl": 0.10, "alpha_deg": 2.0, "eps_deg": 0.0,
}

PRESETS: dict[str, dict[str, Any]] = {
    "paper": {
        "name": "paper",
        "environment": dict(_TABLE1_ENV),
        "vehicle": dict(_TABLE1_VEHICLE),
        "launch": {"t0": 0.0, "x0": 0.0, "z0": 0.0, "speed": 0.0},
    },
    "paper-regular": {
        "name": "paper-regular",
        "environment": dict(_TABLE1_ENV),
        "vehicle": dict(_TABLE1_VEHICLE),
        "launch": {"t0": 0.0, "x0": 0.0, "z0": 0.0, "speed": 50.0, "gamma_deg": 80.0},
    },
}


def preset_dict(name: str) -> dict[str, Any]:
    """A deep copy of the raw case dict of preset ``name``."""
    import copy
    return copy.deepcopy(PRESETS[name])
