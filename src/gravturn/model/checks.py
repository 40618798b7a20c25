"""The validation of the configuration fields: range checks that name the field, the value and the
allowed range, the accepted limits, and the angle helpers shared by the kernels' packing."""

from __future__ import annotations

import math
import numbers
import sys
from dataclasses import fields
from typing import Any, NamedTuple

from ..errors import InputError


def is_real(value: Any) -> bool:
    """True for a real number: a Python or numpy int or float (not a bool, not complex)."""
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np_bool))


class FieldRange(NamedTuple):
    """A field's rule: its allowed range ``lo`` .. ``hi`` (None: no bound on that side),
    whether each end is open, and the unit the messages name.  The model's tables
    (``VEHICLE_RANGES``, ...) hold these five in this order."""

    lo: float | None
    hi: float | None
    lo_open: bool = False
    hi_open: bool = False
    unit: str = ""


def check_field(section: str, name: str, value: Any, rule: FieldRange,
                floor: float | None = None) -> float:
    """Return ``value`` as a float in the range of ``rule`` or raise an InputError naming
    ``section.name``.

    ``floor`` is the smallest positive value accepted when ``lo`` is an open 0 (a smaller one
    would make a derived parameter underflow to 0 or overflow to inf).
    """
    lo, hi, lo_open, hi_open, unit = rule
    if type(value) is float and -math.inf < value < math.inf \
            and (lo is None or (value > lo if lo_open else value >= lo)) \
            and (hi is None or (value < hi if hi_open else value <= hi)) \
            and (floor is None or value >= floor):
        return value  # the common case (sweeps validate every point): no text built
    allowed = range_text(name, lo, hi, lo_open, hi_open, unit)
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
                         range_text(name, floor, hi, False, hi_open, unit),
                         "too small: the model's derived parameters would underflow")
    return v


try:  # numpy is a dependency, but the model itself does not need it
    from numpy import bool_ as np_bool
except ImportError:  # pragma: no cover
    np_bool = bool


def range_text(name: str, lo: float | None, hi: float | None, lo_open: bool, hi_open: bool,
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

#: A field's allowed range, as the model's tables give it: ``(lo, hi, lo_open, hi_open, unit)``.
Range = FieldRange


#: Smallest positive values of the fields that divide a derived parameter (by section).
FLOORS: dict[tuple[str, str], float] = {
    ("vehicle", "m0"): 1.0e-3,
    ("vehicle", "thrust"): 1.0e-6,
    ("vehicle", "mass_flow"): 1.0e-9,
    ("schedule", "mass_flow"): 1.0e-9,
    ("environment", "scale_height"): 1.0e-3,
}


def validate(obj: Any, section: str, ranges: dict[str, Range]) -> None:
    for f in fields(obj):
        value = getattr(obj, f.name)
        if f.name in ranges:
            if value is None and f.default is None:
                continue
            object.__setattr__(obj, f.name, check_field(section, f.name, value, ranges[f.name],
                                                        FLOORS.get((section, f.name))))


#: The largest step budget accepted (a flight of the paper's vehicle takes tens of steps; the
#: counters of the compiled kernels are int64, and a budget near 2**63 overflowed to none):
#: simulate, the CLI's --max-steps and the saved-result schema read this one number.
MAX_STEPS = 10**9
