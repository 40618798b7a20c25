"""Argument checks shared by every public entry point.

Each check takes the argument's name, the value and its allowed range, and returns the value
as the plain Python type the kernels want, or raises :class:`gravturn.errors.InputError`
naming the argument, the value and the range.  Python and numpy numbers are accepted alike;
bools, strings, complex numbers, arrays, datetimes and anything else are refused (a bool is an
int to Python, but ``max_steps=True`` is never meant).  Integers too large for a float (10**400)
are refused, not overflowed.
"""

from __future__ import annotations

import math
import numbers
import os
from pathlib import Path
from typing import Any, Iterable

import numpy as np

from .errors import InputError

__all__ = ["real", "integer", "flag", "choice", "text", "path_arg"]


def _is_number(value: Any) -> bool:
    if isinstance(value, (bool, np.bool_)) or isinstance(value, np.ndarray):
        return False
    return isinstance(value, (numbers.Integral, numbers.Real)) and \
        not isinstance(value, (complex, np.complexfloating, np.datetime64, np.timedelta64))


def real(name: str, value: Any, lo: float = -math.inf, hi: float = math.inf, *,
         lo_open: bool = False, hi_open: bool = False, unit: str = "",
         allowed: str | None = None) -> float:
    """``value`` as a finite float within [lo, hi] (open ends where asked)."""
    def refuse() -> InputError:
        if allowed is not None:
            return InputError(name, value, allowed)
        lo_s = "" if lo == -math.inf else f"{lo:g} {'<' if lo_open else '<='} "
        hi_s = "" if hi == math.inf else f" {'<' if hi_open else '<='} {hi:g}"
        u = f" ({unit})" if unit else ""
        return InputError(name, value, f"a finite number, {lo_s}{name.rsplit('.', 1)[-1]}{hi_s}{u}")
    if not _is_number(value):
        raise refuse()
    try:
        v = float(value)
    except (OverflowError, ValueError, TypeError):
        raise refuse() from None
    if not math.isfinite(v) or v < lo or v > hi or (lo_open and v == lo) or (hi_open and v == hi):
        raise refuse()
    return v


def integer(name: str, value: Any, lo: int, hi: int, *, allowed: str | None = None) -> int:
    """``value`` as an int within [lo, hi]; a float with an integral value is refused too
    (``points=5.0`` is almost always a mistake somewhere upstream)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (numbers.Integral,)) \
            or not lo <= int(value) <= hi:
        raise InputError(name, value, allowed or f"an integer, {lo} <= {name} <= {hi}")
    return int(value)


def flag(name: str, value: Any) -> bool:
    """``value`` as a bool (True/False, numpy bools included)."""
    if not isinstance(value, (bool, np.bool_)):
        raise InputError(name, value, "True or False")
    return bool(value)


def choice(name: str, value: Any, choices: Iterable[str]) -> str:
    """``value`` as one of ``choices`` (strings)."""
    choices = tuple(choices)
    if not isinstance(value, str) or value not in choices:
        raise InputError(name, value, "one of " + ", ".join(repr(c) for c in choices))
    return value


def text(name: str, value: Any, *, allowed: str = "a string", empty: bool = False) -> str:
    """``value`` as a str (non-empty unless ``empty``)."""
    if not isinstance(value, str) or (not empty and not value.strip()):
        raise InputError(name, value, allowed if empty else f"{allowed}, not empty")
    return value


def path_arg(name: str, value: Any) -> Path:
    """``value`` as a Path: a non-empty str or os.PathLike (bytes and numbers refused)."""
    if isinstance(value, os.PathLike):
        value = os.fspath(value)
    if not isinstance(value, str) or not value.strip() or "\0" in value:
        raise InputError(name, value, "a path (a non-empty str or os.PathLike)")
    return Path(value)
