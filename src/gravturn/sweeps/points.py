"""The points of a sweep: its keys and values checked, the grid or zipped table of points, the
case of one point, the memory a sweep of so many points needs, and the refusal of an
out-of-range value before any point runs."""

from __future__ import annotations

import copy
import math
import numbers
import os
import threading
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from ..caseio import (SCHEDULE_KEYS, SCHEMA, STAGE_KEYS, case_from_dict, case_to_dict,
                      check_one_launch_form, launch_form, stage_table)
from ..errors import InputError
from ..model import Case

__all__ = ["Points", "build_points", "check_key", "as_values", "point_case", "point_dict",
           "base_dict", "describe", "point_error", "key_range", "refuse_out_of_range",
           "memory_estimate", "check_memory", "physical_memory", "one_line", "VELOCITY_KEYS",
           "BYTES_PER_POINT", "BYTES_PER_POINT_PER_KEY", "MEMORY_FRACTION",
           "MAX_POINTS_UNKNOWN_MEMORY"]

#: The sweep keys of the launch velocity (a point that differs from another only in these
#: shares its case and its packed parameters with it).
VELOCITY_KEYS = ("launch.speed", "launch.gamma_deg", "launch.u0", "launch.w0")


def one_line(text: Any, limit: int = 120) -> str:
    """``text`` on one line (white space folded), cut to ``limit`` characters with ``...``:
    the form of a value or an OS error in a sweep's error messages."""
    text = " ".join(str(text).split())
    return text if len(text) <= limit else text[:limit - 3] + "..."


# --------------------------------------------------------------------------------------------
# keys and values


def check_key(key: Any, base: dict[str, Any]) -> None:
    """Refuse a sweep key that is not a ``section.key`` of ``--set`` for the case dict
    ``base`` (a stage or schedule entry that exists, a numeric key of its table)."""
    if not isinstance(key, str) or "." not in key:
        raise InputError("sweep key", key, "section.key, e.g. launch.gamma_deg or vehicle.cd")
    section, name = key.rsplit(".", 1)
    if section == "stage" or section.startswith("stage."):
        stage_table(base, section, name, f"sweep key {key}", key)  # the stage (and entry) exist
        if ".schedule." in section:
            if name not in SCHEDULE_KEYS:
                raise InputError(f"sweep key {key}", key, "a schedule key: " +
                                 ", ".join(SCHEDULE_KEYS))
        elif name not in STAGE_KEYS or name == "schedule":
            raise InputError(f"sweep key {key}", key, "a numeric stage key: " +
                             ", ".join(k for k in STAGE_KEYS if k != "schedule"))
        return
    if section not in SCHEMA or name not in SCHEMA[section]:
        allowed = ", ".join(f"{s}.{k}" for s in SCHEMA for k in SCHEMA[s])
        raise InputError(f"sweep key {key}", key, f"one of {allowed} or stage.N.key")
    if section == "vehicle" and "stage" in base:
        raise InputError(f"sweep key {key}", key,
                         "stage.N.key: this case has [[stage]] tables, not a [vehicle]")


def as_values(key: str, v: Any) -> np.ndarray:
    """The values of a sweep key as a 1-d float array, or an InputError naming the key: real
    numbers only (not bools, strings, complex numbers, dates or masked arrays), finite as
    floats (10**400 is refused, not an OverflowError)."""
    field_ = f"sweep values of {key}"
    kinds = "an array of real numbers (not bools, strings, complex numbers or dates)"
    if isinstance(v, np.ma.MaskedArray):
        raise InputError(field_, "a masked array", kinds + "; fill or drop the masked values")
    if isinstance(v, (str, bytes)):
        raise InputError(field_, one_line(repr(v), 60), kinds)
    try:
        a = v if isinstance(v, np.ndarray) else np.asarray(v, dtype=object)
        if a.dtype.kind == "O":
            flat = a.ravel()
            for t in set(map(type, flat.tolist())):
                if issubclass(t, (bool, np.bool_)) or not issubclass(t, (numbers.Real, np.number)) \
                        or issubclass(t, (np.complexfloating, np.datetime64, np.timedelta64)):
                    bad = next(x for x in flat if type(x) is t)
                    raise InputError(field_, one_line(repr(bad), 60), kinds)
        elif a.dtype.kind not in "iuf":
            raise InputError(field_, f"an array of dtype {a.dtype}", kinds)
        a = np.asarray(a, dtype=float).ravel()
    except InputError:
        raise
    except OverflowError:
        raise InputError(field_, "a number beyond the float range", "finite numbers "
                         "(|x| < 1.8e308)") from None
    except (TypeError, ValueError):
        raise InputError(field_, one_line(repr(v), 60), kinds) from None
    if a.size == 0:
        raise InputError(field_, "[]", "at least one value")
    bad = ~np.isfinite(a)
    if bad.any():
        raise InputError(field_, float(a[bad][0]), "finite numbers")
    return a


# --------------------------------------------------------------------------------------------
# memory


#: Memory of a sweep, bytes per point, as measured (peak, tracemalloc and RSS, 1e6 points of one
#: key): the result arrays (the outputs 72, status 8, step counts 8) and the points (8 per key,
#: and 16 per key while a grid is built).  A point that does not reach burn-out adds its
#: message, about 210 bytes more.  See :func:`memory_estimate`.
BYTES_PER_POINT = 88
BYTES_PER_POINT_PER_KEY = 24
#: Fraction of the physical memory (or of the cgroup limit, when lower) a sweep may take.
MEMORY_FRACTION = 0.5
#: The cap on the points of a sweep where the physical memory cannot be read.
MAX_POINTS_UNKNOWN_MEMORY = 50_000_000


def physical_memory() -> int | None:
    """Bytes of physical memory (the cgroup limit when lower), or None if unknown."""
    ram = None
    try:
        ram = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (AttributeError, ValueError, OSError):
        pass
    for p in ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"):
        try:
            lim = int(Path(p).read_text().strip())
        except (OSError, ValueError):
            continue
        if lim > 0 and (ram is None or lim < ram):
            ram = lim
    return ram if ram and ram > 0 else None


def memory_estimate(points: int, keys: int = 1) -> int:
    """Estimated peak memory of a sweep of ``points`` points over ``keys`` keys, bytes: the
    result arrays and the points (:data:`BYTES_PER_POINT`, :data:`BYTES_PER_POINT_PER_KEY`),
    not the messages of points that do not reach burn-out (about 210 bytes each) nor the
    exports (``to_json`` holds about 1.6 kB per point, ``to_csv`` about 0.7 kB)."""
    return int(points) * (BYTES_PER_POINT + BYTES_PER_POINT_PER_KEY * int(keys))


def check_memory(field_: str, points: int, keys: int = 1) -> None:
    """Refuse a sweep whose estimated memory exceeds :data:`MEMORY_FRACTION` of the physical
    memory (or, where that cannot be read, more than :data:`MAX_POINTS_UNKNOWN_MEMORY`
    points), with the estimate in the message."""
    ram = physical_memory()
    est = memory_estimate(points, keys)
    if ram is None:
        if points > MAX_POINTS_UNKNOWN_MEMORY:
            raise InputError(field_, f"{points} points", f"at most "
                             f"{MAX_POINTS_UNKNOWN_MEMORY} points (the physical memory is unknown)")
        return
    if est > MEMORY_FRACTION * ram:
        most = int(MEMORY_FRACTION * ram) // memory_estimate(1, keys)
        raise InputError(field_, f"{points} points", f"at most {most} points on this machine",
                         f"estimated {est / 1e9:.3g} GB, more than {MEMORY_FRACTION:g} of its "
                         f"{ram / 1e9:.3g} GB of memory; split the sweep")


# --------------------------------------------------------------------------------------------
# the table of points


@dataclass(frozen=True, eq=False)
class Points:
    """The points of a sweep: ``values[i, j]`` is the value of ``names[j]`` at point ``i``;
    ``shape`` and ``coords`` are the grid's (None for zipped or sampled points)."""

    names: tuple[str, ...]
    values: np.ndarray
    shape: tuple[int, ...] | None = None
    coords: dict[str, np.ndarray] | None = None

    def __len__(self) -> int:
        return int(self.values.shape[0])


def build_points(params: Mapping[str, Any], grid: bool, base: dict[str, Any]) -> Points:
    """The points of ``params`` (``{"section.key": values}``) for the case dict ``base``: every
    combination (``grid``, first key slowest) or the arrays zipped, keys and values checked."""
    if not isinstance(params, Mapping) or not params:
        raise InputError("params", type(params).__name__,
                         'a non-empty mapping {"section.key": values}')
    names = tuple(params)
    for k in names:
        check_key(k, base)
    check_one_launch_form(names, "sweep keys")
    cols = [as_values(k, params[k]) for k in names]
    if grid:
        shape = tuple(c.size for c in cols)
        n = math.prod(shape)
        check_memory("params", n, len(names))
        mesh = np.meshgrid(*cols, indexing="ij")
        values = np.stack([m.ravel() for m in mesh], axis=1)
        coords = {k: c for k, c in zip(names, cols)}
        return Points(names, values, shape, coords)
    sizes = {c.size for c in cols}
    if len(sizes) != 1:
        raise InputError("params", {k: c.size for k, c in zip(names, cols)},
                         "arrays of one length when grid=False (zipped)")
    check_memory("params", cols[0].size, len(names))
    return Points(names, np.stack(cols, axis=1))


# --------------------------------------------------------------------------------------------
# the case of a point


_BASE_CACHE: dict[str, dict[str, Any]] = {}
_BASE_LOCK = threading.Lock()


def base_dict(case_text: str) -> dict[str, Any]:
    """The case dict of a case's TOML text, parsed once per text (a few texts are kept); the
    caller copies it before changing it (:func:`point_dict`)."""
    with _BASE_LOCK:
        d = _BASE_CACHE.get(case_text)
        if d is None:
            if len(_BASE_CACHE) > 16:
                _BASE_CACHE.clear()
            d = _BASE_CACHE[case_text] = tomllib.loads(case_text)
    return d


def _apply(d: dict[str, Any], key: str, value: float) -> None:
    section, name = key.rsplit(".", 1)
    if section == "launch" and name in ("speed", "gamma_deg", "u0", "w0"):
        launch_form(d.setdefault("launch", {}), name)
    if section.startswith("stage."):
        stage_table(d, section, name, key, value)[name] = value
    else:
        d.setdefault(section, {})[name] = value


def _tree_copy(v: Any) -> Any:
    """A copy of a case dict (dicts and lists of scalars): what copy.deepcopy gives, at about
    half its cost (measured 25 against 43 us; a sweep over a vehicle key copies the base case
    for every point)."""
    if type(v) is dict:
        return {k: _tree_copy(x) for k, x in v.items()}
    if type(v) is list:
        return [_tree_copy(x) for x in v]
    if isinstance(v, (dict, list, set, bytearray)):  # pragma: no cover - not in case dicts
        return copy.deepcopy(v)
    return v  # str, numbers, bools, None, tuples of those: immutable


def point_dict(base: dict[str, Any], names: Sequence[str], row: Sequence[float]) -> dict[str, Any]:
    """A copy of the case dict ``base`` with ``names[j] = row[j]`` applied (not validated)."""
    d = _tree_copy(base)
    for k, v in zip(names, row):
        _apply(d, k, float(v))
    return d


def point_case(case: Case, names: Sequence[str], row: Sequence[float]) -> Case:
    """The case of one sweep point: ``case`` with ``names[j] = row[j]`` applied and validated
    (what a one-at-a-time run of that point flies)."""
    return case_from_dict(point_dict(case_to_dict(case), names, row), source=case.name)


def describe(names: Sequence[str], row: Sequence[float]) -> str:
    """A point's values as ``key=value, ...`` (the start of its message when rejected)."""
    return ", ".join(f"{k}={float(v):.10g}" for k, v in zip(names, row))


def point_error(i: int, where: str, inner: str) -> InputError:
    """The InputError of a rejected sweep point ``i``: its values and the case's own words."""
    err = InputError(f"sweep point {i}", where, "values the case accepts", inner)
    err.args = (f"sweep point {i} ({where}): {inner}",)
    return err


# --------------------------------------------------------------------------------------------
# invalid="raise": a value out of its key's range is refused before any point runs


def key_range(key: str):
    """``(lo, hi, lo_open, hi_open, floor)`` of a sweep key's own allowed range, from the
    model's range tables (what the case validation checks each value against), or None for a
    key without one."""
    from .. import model as m
    section, name = key.rsplit(".", 1)
    if section.startswith("stage."):
        sec = ("schedule" if ".schedule." in section
               else "vehicle" if name in SCHEMA["vehicle"] else "stage")
        table = m.RANGES[sec]
    else:
        sec = section
        table = m.RANGES.get(section, {})
        if section == "launch":
            table = dict(table, speed=(0.0, m.MAX_SPEED, False, False, "m/s"))
    r = table.get(name)
    if r is None:
        return None
    lo, hi, lo_open, hi_open, _unit = r
    return lo, hi, lo_open, hi_open, m.FLOORS.get((sec, name))


def refuse_out_of_range(case_text: str, names: Sequence[str], values: np.ndarray) -> None:
    """invalid="raise": refuse, before any point runs, the first point (in point order) with a
    swept value outside its key's own range (:func:`key_range`, open and closed ends and
    floors as the model checks them), with the error the run would give for that point.

    Cross-field checks (``propellant_mass < m0``, a schedule within the burn) are left to
    the run.  A point the case accepts after all is left to the run too (never a refusal
    the run would not make)."""
    bad = np.zeros(values.shape[0], dtype=bool)
    for j, k in enumerate(names):
        r = key_range(k)
        if r is None:
            continue
        lo, hi, lo_open, hi_open, floor = r
        col = values[:, j]
        if lo is not None:
            bad |= ~(col > lo) if lo_open else ~(col >= lo)
        if hi is not None:
            bad |= ~(col < hi) if hi_open else ~(col <= hi)
        if floor is not None:
            bad |= ~(col >= floor)
    if not bad.any():
        return
    i = int(np.argmax(bad))
    try:
        case_from_dict(point_dict(base_dict(case_text), names, values[i]))
    except InputError as e:  # the words of run_chunk for this point
        raise point_error(i, describe(names, values[i]), str(e)) from None
