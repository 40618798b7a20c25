"""The keys of a flight that lifts off from a launch rail or rises vertically to a pitch-over
kick (:mod:`.liftoff_arcs`): the lift-off's own keys, those of the launch that its form fixes
(refused), and how each key moves the lift-off -- the rail's direction and origin, the level
of the event that ends it, the kick's time and angle.

A rail (``launch.gamma_deg`` with ``rail_length`` or ``rail_release_speed``) adds its one
release key; a vertical rise (``kick_time`` or ``kick_speed``, ``kick_deg``) adds the kick's
two.  The velocity of a rail is along it and that of a rise is zero, so ``launch.u0`` and
``launch.w0`` are no keys of either, nor ``launch.speed`` at rest (speed 0 is the edge of its
range: only a one-sided derivative there), nor ``launch.gamma_deg`` of a rise (90 deg by
definition).  A start from rest along gamma* (:mod:`.rest_arcs`) has none of the four: its
velocity is zero and its direction follows from the thrust, mass, gravity and attitude.
"""

from __future__ import annotations

import math
from typing import NamedTuple, Sequence

import numpy as np

from ..errors import InputError
from ..model import Case, cos_sin_deg

__all__ = ["LIFTOFF_KEYS", "LIFTOFF_UNITS", "LiftoffChain", "liftoff_chain", "liftoff_key"]

#: The lift-off keys and their units.
LIFTOFF_UNITS = {"launch.rail_length": "m", "launch.rail_release_speed": "m/s",
                 "launch.kick_time": "s", "launch.kick_speed": "m/s", "launch.kick_deg": "deg"}
#: The lift-off keys of each launch mode.
LIFTOFF_KEYS = {"rail": ("launch.rail_length", "launch.rail_release_speed"),
                "kick": ("launch.kick_time", "launch.kick_speed", "launch.kick_deg")}

_DEG = math.pi / 180.0

#: The launch keys a start from rest along gamma* fixes, and why.
_REST_FIXED = {
    "launch.speed": "its speed is zero, the edge of the range: only a one-sided derivative",
    "launch.gamma_deg": "its direction is gamma*, cos gamma* = T sin(alpha+eps)/(m0 g): it "
                        "moves with those keys, not with a launch angle of its own",
    "launch.u0": "its velocity is zero, its direction gamma*",
    "launch.w0": "its velocity is zero, its direction gamma*"}


def _given(case: Case) -> tuple[str, ...]:
    """The lift-off keys ``case`` gives (its launch's fields that are not None)."""
    la = case.launch
    return tuple(k for k in LIFTOFF_KEYS.get(la.mode, ())
                 if getattr(la, k.split(".", 1)[1]) is not None)


def liftoff_key(key: str, case: Case) -> str | None:
    """``key`` if it is a lift-off key of ``case`` (a rail or a rise with a kick), an
    InputError if it is a launch key that its lift-off form fixes or does not give, else None
    (the key is checked as for any other launch: :mod:`.keys`, :mod:`.stage_keys`)."""
    la = case.launch
    if la.mode == "rest" and key in _REST_FIXED:
        raise InputError("wrt", key, f"a launch key of a start from rest: launch.t0, "
                         f"launch.x0, launch.z0 ({_REST_FIXED[key]})")
    if la.mode not in LIFTOFF_KEYS or not key.startswith("launch."):
        return None
    given = _given(case)
    what = "a launch rail" if la.mode == "rail" else "a vertical rise and pitch-over kick"
    if key in given:
        return key
    if key in LIFTOFF_UNITS:
        raise InputError("wrt", key, f"a lift-off key this case gives: {', '.join(given)} "
                         f"({what})")
    fixed = {"launch.u0": "along the rail" if la.mode == "rail" else "zero",
             "launch.w0": "along the rail" if la.mode == "rail" else "zero"}
    if la.mode == "kick":
        fixed.update({"launch.speed": "zero", "launch.gamma_deg": "vertical, 90 deg"})
    elif la.speed == 0.0:
        fixed["launch.speed"] = "zero, the edge of its range: only a one-sided derivative"
    if key in fixed:
        keys = ", ".join(given + (("launch.gamma_deg",) if la.mode == "rail" else ()) +
                         (("launch.speed",) if la.mode == "rail" and la.speed > 0 else ()))
        raise InputError("wrt", key, f"a launch key of this case: {keys}, launch.t0, "
                         f"launch.x0, launch.z0 (the start velocity of {what} is "
                         f"{fixed[key]})")
    return None


class LiftoffChain(NamedTuple):
    """How the keys move the lift-off, one entry per key (arrays of the keys' length): the
    rail's direction ``d_cr``, ``d_sr`` (``cos``, ``sin`` of ``launch.gamma_deg``) and origin
    ``d_rx``, ``d_rz`` (``launch.x0``, ``z0``), the level of the event that ends the
    constrained phase ``d_level`` (the rail length, the release or the kick speed), the kick's
    time ``d_kick_time`` and angle ``d_kick_deg`` (per degree)."""

    d_cr: np.ndarray
    d_sr: np.ndarray
    d_rx: np.ndarray
    d_rz: np.ndarray
    d_level: np.ndarray
    d_kick_time: np.ndarray
    d_kick_deg: np.ndarray


def liftoff_chain(case: Case, names: Sequence[str]) -> LiftoffChain:
    """The :class:`LiftoffChain` of the canonical keys ``names`` for the lift-off of
    ``case`` (a rail or a rise)."""
    la = case.launch

    def unit(key: str) -> np.ndarray:
        return np.array([1.0 if n == key else 0.0 for n in names])
    d_gamma = unit("launch.gamma_deg") if la.mode == "rail" else np.zeros(len(names))
    cr, sr = cos_sin_deg(la.gamma_deg)
    level = sum(unit(k) for k in ("launch.rail_length", "launch.rail_release_speed",
                                  "launch.kick_speed"))
    return LiftoffChain(-sr * _DEG * d_gamma, cr * _DEG * d_gamma, unit("launch.x0"),
                        unit("launch.z0"), level, unit("launch.kick_time"),
                        unit("launch.kick_deg"))
