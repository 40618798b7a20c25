"""Batch sweeps and Monte Carlo dispersions: many trajectories of one case, to burn-out.

``sweep(case, {"launch.gamma_deg": angles, "vehicle.alpha_deg": alphas}, tol=1e-12)`` runs every
point of the grid (or, with ``grid=False``, of the zipped arrays) and returns a
:class:`SweepResult`: arrays of the end state, status, steps and error estimate of each point,
with the swept values beside them.  ``monte_carlo(case, {"vehicle.thrust": ("normal", 2e3)},
samples=1000, seed=1)`` draws the points from dispersions and adds summary statistics.

How a sweep runs
----------------
Keys are the ``section.key`` names of ``--set`` (``environment.*``, ``vehicle.*``, ``launch.*``,
``stage.N.*``, ``stage.N.schedule.M.*`` for an existing schedule entry); a point is the case
with those values applied, validated exactly as a case file is.  With ``invalid="raise"`` a
value outside its key's own range (the model's range tables) is refused before any point
runs, with the error a run of that point gives; cross-field checks (``propellant_mass <
m0``) are met as the points run, and the error is always that of the first rejected point
in point order, whatever the workers, chunk size or resume state.  Points are cut into chunks; a chunk is a pure function of the case text and its values
(:func:`run_chunk`), run on a thread pool of ``workers`` threads (the compiled kernels release
the GIL), on a Dask cluster (``client=``), or one after the other.

Inside a chunk, points that share everything but the launch velocity share one validated case
and one packed parameter vector, and all points that fly the common case -- one stage, a
regular start, a series method -- go through one compiled batch loop
(:func:`gravturn.series.continuation.propagate_batch`) that calls the very kernel
:func:`gravturn.simulate` calls, with the same inputs: a sweep equals the one-at-a-time runs
bit for bit (tested).  Any other point (stages, a start from rest, a rail or kick, the
``numeric`` method, or a flight that does not reach burn-out) is run by :func:`gravturn.simulate`
itself.

Speed: a sweep over launch keys (``launch.gamma_deg``, ``launch.speed``, ...) shares one case
and runs at a few microseconds per trajectory; a sweep or Monte Carlo over any other key
(``vehicle.*``, ``environment.*``, ``stage.N.*``) builds, validates and packs a case for every
point and costs 30 to 60 times more per point (about 150 us against 2.5 us on the project's
2-core machine).  Issue 14's engine, with every key a runtime parameter of the compiled kernels,
is to remove the difference.

With ``resume_dir`` every finished chunk is written to that directory with a manifest of the
sweep; running the same sweep again loads the chunks already there and runs only the missing
ones, so a killed sweep loses at most the chunks in flight.  Each chunk file carries the
fingerprint of its sweep (a sha256 of the case text, the keys and points, tol, method,
max_steps and the chunk's bounds) and a sha256 checksum of its content: a chunk that cannot be
read, belongs to another sweep or does not verify is run again, with a ``RuntimeWarning``
naming it and the reason, never used.  The worker count and the ``invalid`` policy do not enter
the fingerprint, because the numbers do not depend on them: a resume with other workers takes
the directory's chunk size, and ``invalid="raise"`` raises on a loaded rejected point what a
fresh run raises.  Files are written atomically (a temporary file of a unique name, fsync,
rename, fsync of the directory), so concurrent sweeps may share a directory.

Memory
------
A sweep holds its result arrays and its points: about 88 + 24 x (number of keys) bytes per
point at its peak (measured for a 1e6-point sweep of one key: 105 bytes per point by
tracemalloc, 111 by the peak RSS), plus about 210 bytes for each point that does not reach
burn-out (its message), plus one chunk per worker.  Exports hold their whole text: ``to_json`` about 1.6 kB per point,
``to_csv`` about 0.7 kB; netCDF writes the arrays.  A sweep whose estimate
(``gravturn.sweep.memory_estimate``) exceeds half of the physical memory is refused before it runs, with
the estimate in the message.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import copy
import dataclasses
import hashlib
import importlib
import json
import math
import numbers
import os
import sys
import tempfile
import threading
import time
import tomllib
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from . import _checks, _jit
from .caseio import (SCHEDULE_KEYS, SCHEMA, STAGE_KEYS, case_from_dict, case_to_dict,
                     check_one_launch_form, dumps_toml, launch_form, stage_table)
from .dynamics import mass_of
from .errors import GravturnError, InputError
from .model import Case
from .trajectory import State, Status

__all__ = ["sweep", "monte_carlo", "SweepResult", "run_chunk", "STATUS_CODES", "OUTPUTS",
           "parse_values", "parse_dispersion"]

#: Status names of a sweep row, indexed by the integer code stored in the results: the
#: :class:`gravturn.Status` codes, then ``invalid_input`` for a point whose values are rejected.
STATUS_CODES: tuple[str, ...] = tuple(s.code for s in Status) + ("invalid_input",)
_CODE_OF = {name: i for i, name in enumerate(STATUS_CODES)}
_INVALID = _CODE_OF["invalid_input"]
_BURNOUT = _CODE_OF["burnout"]

#: Output columns of a chunk (and of :class:`SweepResult`), with their units.
OUTPUTS: tuple[tuple[str, str], ...] = (
    ("status", ""), ("n_steps", ""), ("t", "s"), ("x", "m"), ("z", "m"), ("u", "m/s"),
    ("w", "m/s"), ("mass", "kg"), ("error_estimate", ""))
_C = {name: i for i, (name, _) in enumerate(OUTPUTS)}
N_OUT = len(OUTPUTS)

_VELOCITY = ("launch.speed", "launch.gamma_deg", "launch.u0", "launch.w0")
_LIFTOFF_KEYS = ("rail_length", "rail_release_speed", "kick_time", "kick_speed", "kick_deg")


# --------------------------------------------------------------------------------------------
# the points


def _check_key(key: Any, base: dict[str, Any]) -> None:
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


def _as_values(key: str, v: Any) -> np.ndarray:
    """The values of a sweep key as a 1-d float array, or an InputError naming the key: real
    numbers only (not bools, strings, complex numbers, dates or masked arrays), finite as
    floats (10**400 is refused, not an OverflowError)."""
    field_ = f"sweep values of {key}"
    kinds = "an array of real numbers (not bools, strings, complex numbers or dates)"
    if isinstance(v, np.ma.MaskedArray):
        raise InputError(field_, "a masked array", kinds + "; fill or drop the masked values")
    if isinstance(v, (str, bytes)):
        raise InputError(field_, _one_line(repr(v), 60), kinds)
    try:
        a = v if isinstance(v, np.ndarray) else np.asarray(v, dtype=object)
        if a.dtype.kind == "O":
            flat = a.ravel()
            for t in set(map(type, flat.tolist())):
                if issubclass(t, (bool, np.bool_)) or not issubclass(t, (numbers.Real, np.number)) \
                        or issubclass(t, (np.complexfloating, np.datetime64, np.timedelta64)):
                    bad = next(x for x in flat if type(x) is t)
                    raise InputError(field_, _one_line(repr(bad), 60), kinds)
        elif a.dtype.kind not in "iuf":
            raise InputError(field_, f"an array of dtype {a.dtype}", kinds)
        a = np.asarray(a, dtype=float).ravel()
    except InputError:
        raise
    except OverflowError:
        raise InputError(field_, "a number beyond the float range", "finite numbers "
                         "(|x| < 1.8e308)") from None
    except (TypeError, ValueError):
        raise InputError(field_, _one_line(repr(v), 60), kinds) from None
    if a.size == 0:
        raise InputError(field_, "[]", "at least one value")
    bad = ~np.isfinite(a)
    if bad.any():
        raise InputError(field_, float(a[bad][0]), "finite numbers")
    return a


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


def _physical_memory() -> int | None:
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


def _check_memory(field_: str, points: int, keys: int = 1) -> None:
    """Refuse a sweep whose estimated memory exceeds :data:`MEMORY_FRACTION` of the physical
    memory (or, where that cannot be read, more than :data:`MAX_POINTS_UNKNOWN_MEMORY`
    points), with the estimate in the message."""
    ram = _physical_memory()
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


def _points(params: Mapping[str, Any], grid: bool, base: dict[str, Any]):
    if not isinstance(params, Mapping) or not params:
        raise InputError("params", type(params).__name__,
                         'a non-empty mapping {"section.key": values}')
    names = tuple(params)
    for k in names:
        _check_key(k, base)
    check_one_launch_form(names, "sweep keys")
    cols = [_as_values(k, params[k]) for k in names]
    if grid:
        shape = tuple(c.size for c in cols)
        n = math.prod(shape)
        _check_memory("params", n, len(names))
        mesh = np.meshgrid(*cols, indexing="ij")
        values = np.stack([m.ravel() for m in mesh], axis=1)
        coords = {k: c for k, c in zip(names, cols)}
        return names, values, shape, coords
    sizes = {c.size for c in cols}
    if len(sizes) != 1:
        raise InputError("params", {k: c.size for k, c in zip(names, cols)},
                         "arrays of one length when grid=False (zipped)")
    _check_memory("params", cols[0].size, len(names))
    return names, np.stack(cols, axis=1), None, None


# --------------------------------------------------------------------------------------------
# one chunk: a pure function of (case text, keys, values, tol, method, max_steps)


_BASE_CACHE: dict[str, dict[str, Any]] = {}
_BASE_LOCK = threading.Lock()


def _base_dict(case_text: str) -> dict[str, Any]:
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


def _point_dict(base: dict[str, Any], names: Sequence[str], row: Sequence[float]) -> dict[str, Any]:
    d = _tree_copy(base)
    for k, v in zip(names, row):
        _apply(d, k, float(v))
    return d


def point_case(case: Case, names: Sequence[str], row: Sequence[float]) -> Case:
    """The case of one sweep point: ``case`` with ``names[j] = row[j]`` applied and validated
    (what a one-at-a-time run of that point flies)."""
    return case_from_dict(_point_dict(case_to_dict(case), names, row), source=case.name)


def _describe(names: Sequence[str], row: Sequence[float]) -> str:
    return ", ".join(f"{k}={float(v):.10g}" for k, v in zip(names, row))


def run_chunk(case_text: str, names: Sequence[str], values: np.ndarray, tol: float, method: str,
              max_steps: int) -> tuple[np.ndarray, dict[int, str]]:
    """Run the points ``values`` (rows; columns in the order of ``names``) of the case given as
    TOML text.

    Returns the output array (one row per point, columns :data:`OUTPUTS`; the status as its
    index in :data:`STATUS_CODES`) and the messages of the points that did not reach burn-out
    (row index -> message; also the warnings of a point).  Pure and picklable: the unit of
    work of local and distributed runs.
    """
    sim = importlib.import_module("gravturn.simulate")  # the module (the package exports the function)
    values = np.asarray(values, dtype=float)
    n = values.shape[0]
    OUT = np.zeros((n, N_OUT))
    messages: dict[int, str] = {}
    base = _base_dict(case_text)
    vel = [j for j, k in enumerate(names) if k in _VELOCITY]
    struct = [j for j, k in enumerate(names) if k not in _VELOCITY]

    def general(i: int) -> None:
        """One point through the public API (validation and simulate)."""
        row = values[i]
        try:
            c = case_from_dict(_point_dict(base, names, row))
            tr = sim.simulate(c, method, tol=tol, max_steps=max_steps)
        except InputError as e:  # includes LaunchError (e.g. from rest off gamma*)
            OUT[i, _C["status"]] = _INVALID
            messages[i] = f"{_describe(names, row)}: {e}"
            return
        e = tr.end
        est = tr.error_estimate
        OUT[i] = (_CODE_OF[tr.status.code], tr.n_steps, e.t, e.x, e.z, e.u, e.w, e.mass,
                  math.nan if est is None else est)
        if tr.status is not Status.BURNOUT:
            messages[i] = tr.message
        if tr.warnings:  # e.g. a start at nearly rest: the point's message says so
            w = "; ".join(f"warning: {x}" for x in tr.warnings)
            messages[i] = f"{messages[i]}; {w}" if i in messages else w

    # group the points by everything but the launch velocity (bit patterns, so that -0.0 and
    # 0.0 stay apart), in order of first appearance
    if struct:
        bits = np.ascontiguousarray(values[:, struct]).view(np.int64)
        _, first, inv = np.unique(bits, axis=0, return_index=True, return_inverse=True)
        inv = inv.ravel()
    else:
        first, inv = np.zeros(1, dtype=np.int64), np.zeros(n, dtype=np.int64)
    order_ = np.argsort(inv, kind="stable")
    splits = np.cumsum(np.bincount(inv, minlength=len(first)))[:-1]
    groups = np.split(order_, splits)

    X0_parts: list[np.ndarray] = []
    rows_parts: list[np.ndarray] = []
    gid_parts: list[np.ndarray] = []
    PRM: list[np.ndarray] = []
    JOB: list[np.ndarray] = []
    EVT: list[np.ndarray] = []
    T1: list[float] = []
    M1: list[float] = []
    fast_method = method in ("III", "I", "II")
    code = 0
    vel_names = [names[j] for j in vel]
    for rows in groups:
        d = _point_dict(base, names, values[rows[0]])
        launch = d.get("launch", {})
        polar = "speed" in launch and not ("u0" in launch or "w0" in launch)
        simple = fast_method and "stage" not in d and polar \
            and not any(k in launch for k in _LIFTOFF_KEYS) \
            and not ("launch.u0" in vel_names or "launch.w0" in vel_names)
        gcase = None
        if simple:
            try:
                gcase = case_from_dict(d)
            except InputError:
                gcase = None  # each point's own validation explains
        if gcase is None:
            for i in rows:
                general(int(i))
            continue
        la = gcase.launch
        code, _prop, _ys, prm, job, evt, _order, _y_a, _c = sim._prepare(gcase, method, tol,
                                                                   max_steps)
        S = np.full(rows.size, float(launch["speed"]))
        gd0 = launch.get("gamma_deg")
        GD = np.full(rows.size, math.nan if gd0 is None else float(gd0))
        for j in vel:
            (S if names[j] == "launch.speed" else GD)[:] = values[rows, j]
        # the checks of Launch.from_speed for a regular start; other points: the general path
        # (a start below 1 m/s is nearly rest: simulate warns, and so does the sweep)
        ok = (S >= 1.0) & (S <= 1.0e5) & (GD > -180.0) & (GD <= 180.0)
        for i in rows[~ok]:
            general(int(i))
        if not ok.any():
            continue
        g = len(PRM)
        PRM.append(prm)
        JOB.append(job)
        EVT.append(evt)
        T1.append(gcase.t1)
        v = gcase.vehicle
        M1.append(v.m0 - v.propellant_mass)
        k = int(ok.sum())
        X0_parts.append(np.column_stack([np.full(k, la.x0), np.full(k, la.z0), S[ok], GD[ok]]))
        rows_parts.append(rows[ok])
        gid_parts.append(np.full(k, g, dtype=np.int64))
    if rows_parts:
        from .series import codegen
        from .series import continuation as cont
        order = cont.order_for_tol(tol)
        run = codegen.generated_batch(code, order) or cont.propagate_batch
        n_ev = EVT[0].shape[0]
        if any(e.shape != EVT[0].shape for e in EVT):  # pragma: no cover - one table per method
            raise RuntimeError("sweep: event tables of different sizes")
        rows_b = np.concatenate(rows_parts)
        gidx = np.concatenate(gid_parts)
        B = np.empty((rows_b.size, cont.B_COLUMNS))
        PRM_a, JOB_a = np.asarray(PRM), np.asarray(JOB)
        EVT_a = np.asarray(EVT).reshape(len(EVT), n_ev, -1)
        groups = gidx
        if _jit.SVML:
            # numba would vectorise exp and log across the lanes with SVML (not the C
            # library's bits): one trajectory per group, so that every row takes the
            # one-trajectory loop of simulate
            PRM_a, JOB_a, EVT_a = PRM_a[gidx], JOB_a[gidx], EVT_a[gidx]
            groups = np.arange(gidx.size, dtype=np.int64)
        run(code, np.concatenate(X0_parts), True, PRM_a, groups, JOB_a, EVT_a, B)
        # burn-out, ground impact or speed zero (rows 0 and 1 of the event table): what
        # simulate's lean path gives, with the same conversions; any other end goes through
        # simulate itself
        st, evn = B[:, cont.B_STATUS], B[:, cont.B_EVENT]
        done = st == cont.DONE
        take = done | ((st == cont.EVENT) & ((evn == 0) | (evn == 1)))
        r, done, zero = rows_b[take], done[take], evn[take] == 1
        Bt, P = B[take], np.asarray(PRM)[gidx[take]]
        t_end = np.where(done, np.asarray(T1)[gidx[take]], Bt[:, cont.B_T])
        OUT[r, _C["status"]] = np.where(done, _BURNOUT, np.where(
            zero, _CODE_OF["speed_zero"], _CODE_OF["ground_impact"]))
        OUT[r, _C["n_steps"]] = Bt[:, cont.B_STEPS]
        OUT[r, _C["t"]] = t_end
        OUT[r, _C["x"]] = Bt[:, cont.B_X]
        OUT[r, _C["z"]] = Bt[:, cont.B_Z]
        OUT[r, _C["u"]] = np.where(zero, 0.0, Bt[:, cont.B_U])
        OUT[r, _C["w"]] = np.where(zero, 0.0, Bt[:, cont.B_W])
        OUT[r, _C["mass"]] = np.where(done, np.asarray(M1)[gidx[take]], mass_of(P, t_end))
        OUT[r, _C["error_estimate"]] = Bt[:, cont.B_ERR]
        ends = r[~done]
        impact = OUT[ends, _C["status"]] == _CODE_OF["ground_impact"]
        # ground impacts (the common end short of burn-out) straight from the numbers, in
        # simulate's words; speed zero through simulate's message builder
        cols = [_C[k] for k in ("t", "x", "u", "w")]
        for i, t, x, u, w in zip(ends[impact].tolist(), *OUT[ends[impact]][:, cols].T.tolist()):
            messages[i] = sim.impact_message(t, x, u, w)
        for i in ends[~impact].tolist():
            o = OUT[i]
            end = State(*(float(o[_C[k]]) for k in ("t", "x", "z", "u", "w", "mass")))
            messages[i] = sim._message(Status.SPEED_ZERO, end, int(o[_C["n_steps"]]), "", [])
        for i in rows_b[~take]:
            general(int(i))
    return OUT, messages


# --------------------------------------------------------------------------------------------
# the result


def _nc_int(v: int) -> int | str:
    """An integer attribute for netCDF: as an int32 when it fits (netCDF3, the format written
    without the netCDF4 library, has no 64-bit integers), else as its decimal text."""
    v = int(v)
    return v if -2 ** 31 <= v < 2 ** 31 else str(v)


def _saved_invalid(d: Mapping[str, Any]) -> str | None:
    """The invalid-point policy a saved document records (None if it records none)."""
    v = d.get("invalid")
    if v is None:
        return None
    if not isinstance(v, str) or v not in ("raise", "mark"):
        raise InputError("invalid", v, '"raise" or "mark"')
    return v


@dataclass(frozen=True, eq=False)
class SweepResult:
    """Outcome of a sweep: one row per point.

    Attributes
    ----------
    names : tuple of str
        The swept keys (``section.key``).
    inputs : ndarray, shape (n, len(names))
        The values of each point.
    status : ndarray of str
        ``"burnout"`` when the point reached burn-out, else how it ended (a
        :class:`gravturn.Status` code) or ``"invalid_input"``; ``messages`` says why.
    t, x, z, u, w, mass : ndarray
        End state of each point (burn-out, or where it stopped), SI units; NaN for invalid points.
    n_steps : ndarray of int
    error_estimate : ndarray
        Summed error estimate of the series (NaN for the numeric method and invalid points).
    messages : dict
        Row index -> message, for every point that did not reach burn-out, and the warnings of
        any point that had some (``"warning: ..."``, e.g. a start at nearly rest).
    case, method, tol, max_steps
        What was run.
    shape, coords
        Grid shape and the values along each axis (``grid=True``), else None.
    dispersions, seed
        The Monte Carlo specification, else None.
    timing : dict
        Wall time, points per second, chunks, retried chunks, chunks loaded from ``resume_dir``.
    """

    names: tuple[str, ...]
    inputs: np.ndarray
    status: np.ndarray
    t: np.ndarray
    x: np.ndarray
    z: np.ndarray
    u: np.ndarray
    w: np.ndarray
    mass: np.ndarray
    n_steps: np.ndarray
    error_estimate: np.ndarray
    messages: dict[int, str]
    case: Case
    method: str
    tol: float
    max_steps: int
    shape: tuple[int, ...] | None = None
    coords: dict[str, np.ndarray] | None = None
    dispersions: dict[str, dict[str, Any]] | None = None
    seed: int | None = None
    timing: dict[str, Any] = field(default_factory=dict)
    invalid: str | None = None

    def __len__(self) -> int:
        return int(self.inputs.shape[0])

    @property
    def policy(self) -> str:
        """The invalid-point policy of the run: the one it recorded, else the only one under
        which its points can be (``"mark"`` for a Monte Carlo run or one holding invalid
        points, ``"raise"`` otherwise)."""
        if self.invalid is not None:
            return self.invalid
        return "mark" if self.dispersions is not None or \
            "invalid_input" in set(self.status) else "raise"

    def __repr__(self) -> str:
        """At most 6 lines of 100 characters: points, keys, counts, burn-out z and speed."""
        from .display import sweep_repr
        return sweep_repr(self)

    def _repr_html_(self) -> str:
        """A compact table for Jupyter (:func:`gravturn.display.sweep_html`)."""
        from .display import sweep_html
        return sweep_html(self)

    @property
    def ok(self) -> np.ndarray:
        """Mask of the points that reached burn-out."""
        return self.status == "burnout"

    @property
    def all_invalid(self) -> bool:
        """True when every point was rejected by the case validation (status
        ``"invalid_input"``): a sweep or Monte Carlo run that computed nothing, e.g. because
        its values are outside what the case accepts (the CLI exits non-zero on it)."""
        return bool(len(self)) and bool(np.all(self.status == "invalid_input"))

    @property
    def speed(self) -> np.ndarray:
        """End speed, m/s."""
        return np.hypot(self.u, self.w)

    @property
    def gamma_deg(self) -> np.ndarray:
        """End flight path angle, degrees."""
        return np.degrees(np.arctan2(self.w, self.u))

    def column(self, name: str) -> np.ndarray:
        """An input (``launch.gamma_deg``) or output (``x``, ``speed``, ...) column by name."""
        if name in self.names:
            return self.inputs[:, self.names.index(name)]
        if name in ("speed", "gamma_deg"):
            return getattr(self, name)
        if name in _C:
            return getattr(self, name)
        raise InputError("column", name, "one of " + ", ".join(self.names) + ", " +
                         ", ".join(list(_C) + ["speed", "gamma_deg"]))

    def counts(self) -> dict[str, int]:
        """Number of points by status."""
        names, counts = np.unique(self.status, return_counts=True)
        return {str(k): int(v) for k, v in zip(names, counts)}

    def summary(self) -> dict[str, Any]:
        """Statistics of the end state over the points that reached burn-out: mean, standard
        deviation, min, 5 / 50 / 95 % percentiles, max of x, z, u, w, speed, gamma_deg."""
        ok = self.ok
        out: dict[str, Any] = {"points": len(self), "counts": self.counts()}
        stats = {}
        for name, unit in (("x", "m"), ("z", "m"), ("u", "m/s"), ("w", "m/s"), ("speed", "m/s"),
                           ("gamma_deg", "deg")):
            a = self.column(name)[ok]
            if a.size == 0:
                continue
            p5, p50, p95 = np.percentile(a, [5, 50, 95])
            stats[name] = {"unit": unit, "mean": float(a.mean()),
                           "std": float(a.std(ddof=1)) if a.size > 1 else 0.0,
                           "min": float(a.min()), "p5": float(p5), "p50": float(p50),
                           "p95": float(p95), "max": float(a.max())}
        out["stats"] = stats
        return out

    # ---- exports ----------------------------------------------------------------------

    def to_dict(self) -> dict[str, Any]:
        """Plain data (JSON-ready; NaN as null) that :meth:`from_dict` reads back."""
        def arr(a):
            return [None if isinstance(v, float) and not math.isfinite(v) else v
                    for v in np.asarray(a).tolist()]
        return {
            "kind": "gravturn.sweep", "version": 1,
            "case": case_to_dict(self.case), "method": self.method, "tol": self.tol,
            "max_steps": self.max_steps, "names": list(self.names),
            "inputs": {k: arr(self.inputs[:, j]) for j, k in enumerate(self.names)},
            "grid": None if self.shape is None else {
                "shape": list(self.shape), "coords": {k: arr(v) for k, v in self.coords.items()}},
            "dispersions": self.dispersions, "seed": self.seed,
            "results": {"status": [str(s) for s in self.status], "t": arr(self.t),
                        "x": arr(self.x), "z": arr(self.z), "u": arr(self.u), "w": arr(self.w),
                        "mass": arr(self.mass), "n_steps": arr(self.n_steps),
                        "error_estimate": arr(self.error_estimate)},
            "messages": {str(k): v for k, v in sorted(self.messages.items())},
            "summary": self.summary(), "timing": self.timing,
            **({} if self.invalid is None else {"invalid": self.invalid}),
        }

    def to_json(self, path: str | os.PathLike | None = None) -> str:
        """JSON text of :meth:`to_dict` (written to ``path`` if given)."""
        text = json.dumps(self.to_dict(), indent=1, allow_nan=False)
        if path is not None:
            Path(path).write_text(text)
        return text

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "SweepResult":
        """Read back :meth:`to_dict` (e.g. a saved JSON file).

        Every field is checked: a document that is not one :meth:`to_dict` writes (ragged
        arrays, an unknown status, a wrong type) raises :class:`InputError` naming the field.
        """
        if not isinstance(d, Mapping) or not isinstance(d.get("kind"), str) or \
                d["kind"] != "gravturn.sweep":
            raise InputError("sweep JSON", type(d).__name__, 'an object with kind "gravturn.sweep"')
        try:
            return cls._from_dict(d)
        except GravturnError:
            raise
        except (RecursionError, MemoryError) as e:
            raise InputError("sweep JSON", type(e).__name__, "a document of gravturn.sweep's "
                             "shape (as written by to_dict)") from None

    @classmethod
    def _from_dict(cls, d: Mapping[str, Any]) -> "SweepResult":
        from .simulate import METHODS

        def bad(name, value, allowed):
            if isinstance(value, str):
                shown = _one_line(value, 60)
            elif isinstance(value, (int, float, type(None))) and not isinstance(value, bool):
                shown = value if not isinstance(value, int) or abs(value) < 10 ** 30 else \
                    _one_line(repr(value), 30)
            else:
                shown = _one_line(repr(value), 60)
            return InputError(f"sweep JSON: {name}", shown, allowed)

        def table(name, v, optional=False):
            if v is None and optional:
                return None
            if not isinstance(v, Mapping):
                raise bad(name, type(v).__name__, "an object")
            return v

        def floats(name, a, n=None, what="one per point"):
            """A list of numbers (null for NaN) as a float array, of length n if given."""
            if not isinstance(a, list):
                raise bad(name, type(a).__name__, "a list of numbers (null for NaN)")
            for t in set(map(type, a)):
                if t not in (int, float, type(None)):
                    raise bad(name, next(v for v in a if type(v) is t), "numbers or null")
            try:
                out = np.array([math.nan if v is None else v for v in a], dtype=float)
            except OverflowError:
                raise bad(name, "a number beyond the float range", "finite numbers") from None
            if n is not None and out.size != n:
                raise bad(name, f"{out.size} values", f"{n} values ({what})")
            return out

        names = d.get("names")
        if not isinstance(names, list) or not names or \
                not all(isinstance(k, str) and k for k in names) or len(set(names)) != len(names):
            raise bad("names", names, "a non-empty list of distinct section.key strings")
        names = tuple(names)
        inputs = table("inputs", d.get("inputs"))
        cols = []
        for k in names:
            if k not in inputs:
                raise bad(f"inputs.{k}", None, "the values of every swept key")
            cols.append(floats(f"inputs.{k}", inputs[k], cols[0].size if cols else None))
        n = cols[0].size
        if n == 0:
            raise bad(f"inputs.{names[0]}", "[]", "at least one point")
        r = table("results", d.get("results"))
        status = r.get("status")
        if not isinstance(status, list) or len(status) != n:
            raise bad("results.status", type(status).__name__ if not isinstance(status, list)
                      else f"{len(status)} values", f"a list of {n} status names")
        unknown = [v for v in status if not isinstance(v, str) or v not in _CODE_OF]
        if unknown:
            raise bad("results.status", unknown[0], "one of " + ", ".join(STATUS_CODES))
        out = {k: floats(f"results.{k}", r.get(k), n)
               for k in ("t", "x", "z", "u", "w", "mass", "n_steps", "error_estimate")}
        steps = out["n_steps"]
        if not np.all((steps >= 0) & (steps == np.floor(steps)) & (steps < 2.0 ** 63)):
            raise bad("results.n_steps", float(steps[~((steps >= 0) & (steps == np.floor(steps))
                                                        & (steps < 2.0 ** 63))][0]),
                      "integers >= 0")
        msgs = table("messages", d.get("messages", {}))
        messages = {}
        for k, v in msgs.items():
            if not (isinstance(k, str) and k.isdigit() and k.isascii() and int(k) < n) or \
                    not isinstance(v, str):
                raise bad(f"messages[{_one_line(repr(k), 20)}]", v if isinstance(v, str) else
                          type(v).__name__, f"a point index 0..{n - 1} -> message text")
            messages[int(k)] = v
        method = d.get("method")
        if not isinstance(method, str) or method not in METHODS:
            raise bad("method", method, "one of " + ", ".join(METHODS))
        tol = d.get("tol")
        if isinstance(tol, bool) or not isinstance(tol, (int, float)) or \
                not (math.isfinite(tol) and tol > 0):
            raise bad("tol", tol, "a positive number")
        max_steps = d.get("max_steps")
        if isinstance(max_steps, bool) or not isinstance(max_steps, int) or \
                not 1 <= max_steps < 2 ** 63:
            raise bad("max_steps", max_steps, "an integer >= 1")
        grid = table("grid", d.get("grid"), optional=True)
        shape = coords = None
        if grid is not None:
            shape = grid.get("shape")
            if not isinstance(shape, list) or len(shape) != len(names) or \
                    not all(type(m) is int and m >= 1 for m in shape) or math.prod(shape) != n:
                raise bad("grid.shape", shape, f"{len(names)} positive integers whose product "
                          f"is the number of points, {n}")
            shape = tuple(shape)
            cgrid = table("grid.coords", grid.get("coords"))
            coords = {}
            for j, k in enumerate(names):
                if k not in cgrid:
                    raise bad(f"grid.coords.{k}", None, "the values along every swept key")
                coords[k] = floats(f"grid.coords.{k}", cgrid[k], shape[j],
                                   f"grid.shape[{j}], one per grid line")
        dispersions = table("dispersions", d.get("dispersions"), optional=True)
        if dispersions is not None:
            for k, v in dispersions.items():
                table(f"dispersions.{k}", v)
            dispersions = {str(k): dict(v) for k, v in dispersions.items()}
        seed = d.get("seed")
        if seed is not None:
            try:
                _check_seed(seed)
            except InputError:
                raise bad("seed", seed, "null or an integer, 0 <= seed < 2**63") from None
        timing = table("timing", d.get("timing"), optional=True)
        case_d = table("case", d.get("case"))
        try:
            case = case_from_dict(copy.deepcopy(dict(case_d)))
        except GravturnError:
            raise
        except Exception as e:  # noqa: BLE001 - a crafted case table: refuse it in one line
            raise bad("case", type(e).__name__, "a case table as gravturn.case_to_dict "
                      "writes it") from None
        return cls(names=names, inputs=np.stack(cols, axis=1),
                   status=np.array(status, dtype=object), t=out["t"], x=out["x"], z=out["z"],
                   u=out["u"], w=out["w"], mass=out["mass"], n_steps=steps.astype(np.int64),
                   error_estimate=out["error_estimate"], messages=messages, case=case,
                   method=method, tol=float(tol), max_steps=max_steps, shape=shape,
                   coords=coords, dispersions=dispersions,
                   seed=None if seed is None else int(seed), timing=dict(timing or {}),
                   invalid=_saved_invalid(d))

    @classmethod
    def from_json(cls, text_or_path: str | os.PathLike) -> "SweepResult":
        """Read a JSON text or file written by :meth:`to_json` (an unreadable file or text
        that is not JSON raises :class:`InputError`)."""
        text = str(text_or_path)
        try:
            if not text.lstrip().startswith("{"):
                text = Path(text_or_path).read_text()
            d = json.loads(text)
        except OSError as e:
            raise InputError("sweep JSON", str(text_or_path)[:80], "a readable JSON file",
                             _one_line(e.strerror or e)) from None
        except (ValueError, RecursionError) as e:  # JSONDecodeError, UnicodeDecodeError
            raise InputError("sweep JSON", str(text_or_path)[:40] if isinstance(
                text_or_path, os.PathLike) else "the text given", "JSON text",
                _one_line(type(e).__name__)) from None
        return cls.from_dict(d)

    def rerun(self, **kwargs: Any) -> "SweepResult":
        """Run the same points again, e.g. after loading a saved result: a grid as the same
        grid, other points zipped, with the run's invalid-point policy (``invalid``, else
        "mark" where the result holds invalid points or is a Monte Carlo run); ``kwargs``
        override the settings."""
        kw = dict(tol=self.tol, method=self.method, max_steps=self.max_steps,
                  invalid=self.policy)
        kw.update(kwargs)
        if self.shape is not None and self.coords is not None:
            params = {k: self.coords[k] for k in self.names}
            res = sweep(self.case, params, grid=True, **kw)
        else:
            params = {k: self.inputs[:, j] for j, k in enumerate(self.names)}
            res = sweep(self.case, params, grid=False, **kw)
        return dataclasses.replace(res, dispersions=self.dispersions, seed=self.seed)

    def to_csv(self, path: str | os.PathLike | None = None) -> str:
        """CSV text, one line per point: the swept values then the outputs; units in the
        header; empty fields for values that do not exist (invalid points)."""
        head = list(self.names) + [f"{n} [{u}]" if u else n for n, u in OUTPUTS] + \
            ["speed [m/s]", "gamma_deg [deg]", "message"]
        lines = [",".join(head)]
        cols = [self.inputs[:, j] for j in range(len(self.names))] + \
            [self.t, self.x, self.z, self.u, self.w, self.mass]
        sp, gm = self.speed, self.gamma_deg

        def num(v: float) -> str:
            return repr(float(v)) if math.isfinite(v) else ""
        for i in range(len(self)):
            row = [num(c[i]) for c in cols[:len(self.names)]]
            row += [str(self.status[i]), str(int(self.n_steps[i]))]
            row += [num(c[i]) for c in cols[len(self.names):]]
            row += [num(self.error_estimate[i]), num(sp[i]), num(gm[i])]
            msg = self.messages.get(i, "").replace('"', "'")
            row.append(f'"{msg}"' if msg else "")
            lines.append(",".join(row))
        text = "\n".join(lines) + "\n"
        if path is not None:
            Path(path).write_text(text)
        return text

    def to_xarray(self):
        """An ``xarray.Dataset`` (needs the ``netcdf`` extra): on a grid, one dimension per key
        with its values as coordinates; else a ``point`` dimension.  The status is stored as
        integer flags with CF ``flag_values`` / ``flag_meanings``.  The attributes ``seed`` and
        ``max_steps`` are integers when they fit in 32 bits (netCDF3 has no wider ones), else
        their decimal text; ``seed`` is -1 when there is none."""
        try:
            import xarray as xr
        except ImportError:
            raise InputError("netCDF export", "xarray not installed",
                             "pip install 'gravturn[netcdf]'") from None
        flags = np.array([_CODE_OF[str(s)] for s in self.status], dtype=np.int32)
        data = {"status": flags, "n_steps": self.n_steps.astype(np.int32), "t": self.t,
                "x": self.x, "z": self.z, "u": self.u, "w": self.w, "mass": self.mass,
                "speed": self.speed, "gamma_deg": self.gamma_deg,
                "error_estimate": self.error_estimate}
        units = dict(OUTPUTS, speed="m/s", gamma_deg="deg")
        if self.shape is not None:
            dims = [k.replace(".", "_") for k in self.names]
            coords = {dk: (dk, self.coords[k], {"long_name": k}) for dk, k in zip(dims, self.names)}
            dvars = {k: (dims, np.asarray(v).reshape(self.shape)) for k, v in data.items()}
        else:
            dims = ["point"]
            coords = {k.replace(".", "_"): ("point", self.inputs[:, j], {"long_name": k})
                      for j, k in enumerate(self.names)}
            dvars = {k: (dims, np.asarray(v)) for k, v in data.items()}
        ds = xr.Dataset(dvars, coords=coords)
        for k in ds.data_vars:
            if units.get(k):
                ds[k].attrs["units"] = units[k]
        ds["status"].attrs.update(flag_values=np.arange(len(STATUS_CODES), dtype=np.int32),
                                  flag_meanings=" ".join(STATUS_CODES))
        ds.attrs.update(title="gravturn sweep", method=self.method, tol=self.tol,
                        max_steps=_nc_int(self.max_steps), case_toml=dumps_toml(self.case),
                        seed=-1 if self.seed is None else _nc_int(self.seed),
                        dispersions=json.dumps(self.dispersions))
        return ds

    def to_netcdf(self, path: str | os.PathLike) -> None:
        """Write :meth:`to_xarray` as netCDF (netCDF4 if installed, else netCDF3 via scipy)."""
        ds = self.to_xarray()
        try:
            ds.to_netcdf(path)
        except OSError as e:
            raise InputError("netCDF path", str(path), "a writable file path", str(e)) from None

    def report(self) -> str:
        """Plain-text summary: counts by status, then the statistics of the end state."""
        s = self.summary()
        head = (f"sweep of {len(self)} points over {', '.join(self.names)} ({self.method}, "
                f"tol {self.tol:g})")
        t = self.timing
        if t.get("seconds"):
            head += f": {t['seconds']:.3g} s, {t['points_per_second']:.4g} points/s"
        lines = [head, "status: " + ", ".join(f"{k} {v}" for k, v in s["counts"].items())]
        if s["stats"]:
            labels = {k: f"{k} [{st['unit']}]" for k, st in s["stats"].items()}
            w = max(len("burn-out"), *(len(v) for v in labels.values()))
            cols = ("mean", "std", "min", "p5", "p50", "p95", "max")
            lines.append(f"{'burn-out':<{w}}" + "".join(f"{q:>16}" for q in cols))
            for k, st in s["stats"].items():
                lines.append(f"{labels[k]:<{w}}" + "".join(f"{st[q]:>16.9g}" for q in cols))
        for i, msg in list(sorted(self.messages.items()))[:5]:
            lines.append(f"point {i}: {msg}")
        if len(self.messages) > 5:
            lines.append(f"... and {len(self.messages) - 5} more points that did not reach burn-out")
        return "\n".join(lines)


# --------------------------------------------------------------------------------------------
# running


def _progress(enabled: bool | None, total: int):
    if enabled is not None:
        enabled = _checks.flag("progress", enabled)
    if enabled is None:
        enabled = sys.stderr.isatty()
    if not enabled:
        return None
    try:
        from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn,
                                   TimeRemainingColumn)
        from rich.console import Console
    except ImportError:
        return None
    p = Progress(TextColumn("sweep"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(),
                 console=Console(stderr=True), transient=True)
    p.start()
    task = p.add_task("sweep", total=total)
    return p, task


#: Format of a resume directory (manifest and chunks); another format is not read.
_FORMAT = "gravturn.sweep.chunks/2"


def _sha256(*parts: bytes | str) -> str:
    h = hashlib.sha256()
    for p in parts:
        h.update(p.encode() if isinstance(p, str) else p)
        h.update(b"\0")
    return h.hexdigest()


def _canonical(d: Mapping[str, Any]) -> str:
    return json.dumps(d, sort_keys=True, separators=(",", ":"), allow_nan=False)


def _fsync_dir(root: Path) -> None:
    """Make a rename in ``root`` durable (where the platform can: not on Windows)."""
    try:
        fd = os.open(root, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _write_atomic(root: Path, name: str, write: Callable[[Any], None],
                  replace: bool = True) -> bool:
    """Write ``root/name`` whole or not at all: a temporary file of a unique name in ``root``,
    flushed and fsynced, then renamed over ``name`` (``replace``) or linked to it only if
    ``name`` does not exist yet (then False when it already did), and the directory fsynced.
    Concurrent writers never share a temporary file."""
    fd, tmp = tempfile.mkstemp(dir=root, prefix=f".{name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        if replace:
            os.replace(tmp, root / name)
        else:
            try:
                os.link(tmp, root / name)
            except FileExistsError:
                return False
            finally:
                os.unlink(tmp)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    _fsync_dir(root)
    return True


def _one_line(text: str, limit: int = 120) -> str:
    text = " ".join(str(text).split())
    return text if len(text) <= limit else text[:limit - 3] + "..."


class _Store:
    """Chunks written to a directory with a manifest (resumable sweeps).

    The manifest describes the sweep; every chunk file carries, besides its results, the
    fingerprint of its sweep and of its bounds, and a sha256 checksum of its content.  A chunk
    is used only if it reads, verifies and holds plausible values (status codes and step
    counts that exist, message keys that are rows of the chunk); any other chunk is run again,
    with a :class:`RuntimeWarning` naming it and the reason.  Files are written atomically
    (unique temporary file, fsync, rename, fsync of the directory), so that concurrent sweeps
    on one directory never collide and a killed sweep leaves whole files or none.
    """

    def __init__(self, root: Path, manifest: dict[str, Any], old: dict[str, Any] | None):
        self.root = root
        self.fingerprint = manifest["fingerprint"]
        data = json.dumps(manifest, indent=1).encode()
        if old is None:
            if not _write_atomic(root, "manifest.json", lambda f: f.write(data), replace=False):
                # another sweep created it meanwhile: it must be this same sweep
                _check_manifest(root, manifest, _read_manifest(root, warn=False))
        elif old.get("fingerprint") != manifest["fingerprint"]:  # unreadable or an older format
            _write_atomic(root, "manifest.json", lambda f: f.write(data))

    def path(self, k: int) -> Path:
        return self.root / f"chunk-{k:07d}.npz"

    def check_places(self, nchunks: int) -> None:
        """Refuse, before any computation, a directory in which a chunk cannot be written (a
        directory or another non-file in a chunk's place)."""
        for k in range(nchunks):
            p = self.path(k)
            if p.exists() and not p.is_file() and not p.is_symlink():
                raise InputError("resume_dir", str(self.root), "a directory whose chunk files "
                                 "can be written", f"{p.name} is a directory or a device; "
                                 "remove it")

    def chunk_fingerprint(self, k: int, a: int, b: int) -> str:
        return _sha256(self.fingerprint, f"chunk {k}: rows {a}:{b}")

    @staticmethod
    def _checksum(fp: str, out: np.ndarray, msg_text: str) -> str:
        return _sha256(fp, np.ascontiguousarray(out, dtype="<f8").tobytes(), msg_text)

    def load(self, k: int, a: int, b: int) -> tuple[np.ndarray, dict[int, str]] | None:
        """The chunk ``k`` (rows ``a:b``) if it is there and verifies, else None (with a
        warning when a file was there but not used)."""
        p = self.path(k)
        if not p.exists():
            return None
        got, reason = self._read(p, self.chunk_fingerprint(k, a, b), b - a)
        if got is None:
            warnings.warn(f"resume_dir {self.root}: {p.name} {reason}; it is run again",
                          RuntimeWarning, stacklevel=2)
        return got

    def _read(self, p: Path, fp: str, n: int):
        try:
            with open(p, "rb") as f:
                if f.read(4) != b"PK\x03\x04":
                    return None, "is not an .npz archive (empty, or another kind of file)"
                f.seek(0)
                with np.load(f, allow_pickle=False) as z:
                    files = set(z.files)
                    need = {"format", "fingerprint", "sha256", "out", "messages"}
                    if not need <= files:
                        return None, ("is not a chunk of this gravturn format (no " +
                                      ", ".join(sorted(need - files)) + ")")
                    fmt, fp_got = str(z["format"]), str(z["fingerprint"])
                    sha, out, msg_text = str(z["sha256"]), z["out"], str(z["messages"])
        except Exception as e:  # noqa: BLE001 - truncated, empty, bad CRC, not a zip, ...
            return None, f"cannot be read ({type(e).__name__}: {_one_line(e, 80)})"
        if fmt != _FORMAT:
            return None, f"is of another format ({_one_line(fmt, 40)!r})"
        if fp_got != fp:
            return None, "belongs to another sweep or chunk (its fingerprint differs)"
        if out.dtype != np.float64 or out.shape != (n, N_OUT):
            return None, f"holds an array of the wrong shape or type ({out.dtype}, {out.shape})"
        if self._checksum(fp, out, msg_text) != sha:
            return None, "does not match its checksum (damaged)"
        st, steps = out[:, _C["status"]], out[:, _C["n_steps"]]
        if not (np.all((st >= 0) & (st < len(STATUS_CODES)) & (st == np.floor(st))) and
                np.all(np.isfinite(steps) & (steps >= 0) & (steps == np.floor(steps)))):
            return None, "holds status codes or step counts that do not exist"
        done = st == _CODE_OF["burnout"]  # a burn-out is a finite state after >= 1 step
        states = out[done][:, [_C[k] for k in ("t", "x", "z", "u", "w", "mass")]]
        if not np.all(np.isfinite(states)) or np.any(out[done, _C["n_steps"]] < 1):
            return None, "holds a burn-out with no step or a non-finite end state"
        try:
            raw = json.loads(msg_text)
            msg = {int(i): m for i, m in raw.items()}
            if not all(type(i) is str and i == str(int(i)) for i in raw) or \
                    not all(0 <= i < n and isinstance(m, str) for i, m in msg.items()):
                raise ValueError
        except (ValueError, TypeError, AttributeError, RecursionError):
            return None, "holds messages that are not row -> text"
        return (out, msg), None

    def save(self, k: int, a: int, b: int, out: np.ndarray, messages: dict[int, str]) -> None:
        fp = self.chunk_fingerprint(k, a, b)
        out = np.ascontiguousarray(out, dtype="<f8")
        msg_text = json.dumps({str(i): m for i, m in sorted(messages.items())})

        def write(f):
            np.savez(f, format=np.array(_FORMAT), fingerprint=np.array(fp),
                     sha256=np.array(self._checksum(fp, out, msg_text)), out=out,
                     messages=np.array(msg_text))
        try:
            _write_atomic(self.root, self.path(k).name, write)
        except OSError as e:
            raise InputError("resume_dir", str(self.root), "a writable directory",
                             _one_line(e)) from None


#: The largest manifest.json read (bytes): a real one is a few kB.
_MANIFEST_MAX = 1 << 20


def _read_manifest(root: Path, warn: bool = True) -> dict[str, Any] | None:
    """The manifest of ``root``: None if absent; ``{}`` if unreadable or of another format
    (it is then replaced: the chunks verify by themselves)."""
    p = root / "manifest.json"
    try:
        if p.exists() and not p.is_file():
            raise IsADirectoryError(f"{p.name} is not a regular file")
        with open(p, "rb") as f:
            raw = f.read(_MANIFEST_MAX + 1)  # a manifest is a few kB; never read a device whole
    except FileNotFoundError:
        return None
    except OSError as e:
        raise InputError("resume_dir", str(root), "a readable directory", _one_line(e)) from None
    try:
        if len(raw) > _MANIFEST_MAX:
            raise ValueError("too large")
        old = json.loads(raw.decode("utf-8"))
        if not isinstance(old, dict) or old.get("format") != _FORMAT:
            raise ValueError("another format")
    except (ValueError, RecursionError):
        if warn:
            warnings.warn(f"resume_dir {root}: manifest.json is unreadable or of another "
                          "format; it is replaced (each chunk is verified on its own)",
                          RuntimeWarning, stacklevel=3)
        return {}
    return old


def _check_manifest(root: Path, manifest: dict[str, Any], old: dict[str, Any] | None) -> None:
    """Refuse, with the reason, a directory whose manifest describes another sweep."""
    if not old or old.get("fingerprint") == manifest["fingerprint"]:
        return
    words = {"case": "the case", "names": "the swept keys", "values_sha256": "the points",
             "n": "the number of points", "chunk_size": "chunk_size", "tol": "tol",
             "method": "method", "max_steps": "max_steps"}
    diff = [w for k, w in words.items() if old.get(k) != manifest.get(k)]
    for k in ("chunk_size", "tol", "method", "max_steps"):
        if k in diff:
            diff[diff.index(k)] = f"{k} ({_one_line(repr(old.get(k)), 30)} there, " \
                                  f"{manifest.get(k)!r} here)"
    raise InputError("resume_dir", str(root),
                     "an empty directory or one holding this same sweep",
                     "its manifest.json describes another sweep; different: " +
                     (", ".join(diff) if diff else "the fingerprint"))


def _check_resume_dir(resume_dir: Any) -> Path | None:
    if resume_dir is None:
        return None
    try:
        path = os.fspath(resume_dir)
    except TypeError:
        path = None
    if not isinstance(path, str) or not path.strip():
        raise InputError("resume_dir", resume_dir if path is None else path,
                         "the path of a directory (a non-empty str or os.PathLike)")
    return Path(path)


def _check_client(client: Any) -> None:
    if client is None:
        return
    try:
        from distributed import Client
    except ImportError:
        raise InputError("client", type(client).__name__,
                         "a dask.distributed.Client (pip install 'gravturn[dask]')") from None
    if not isinstance(client, Client):
        raise InputError("client", type(client).__name__, "a dask.distributed.Client")


def _key_range(key: str):
    """``(lo, hi, lo_open, hi_open, floor)`` of a sweep key's own allowed range, from the
    model's range tables (what the case validation checks each value against), or None for a
    key without one."""
    from . import model as m
    section, name = key.rsplit(".", 1)
    if section.startswith("stage."):
        if ".schedule." in section:
            table, sec = m._SCHED_RANGES, "schedule"
        elif name in SCHEMA["vehicle"]:
            table, sec = m._VEH_RANGES, "vehicle"
        else:
            table, sec = m._STAGE_RANGES, "stage"
    else:
        sec = section
        table = {"environment": m._ENV_RANGES, "vehicle": m._VEH_RANGES,
                 "launch": dict(m._LAUNCH_RANGES,
                                speed=(0.0, m.MAX_SPEED, False, False, "m/s"))}.get(section, {})
    r = table.get(name)
    if r is None:
        return None
    lo, hi, lo_open, hi_open, _unit = r
    return lo, hi, lo_open, hi_open, m._FLOORS.get((sec, name))


def _point_error(i: int, where: str, inner: str) -> InputError:
    """The InputError of a rejected sweep point ``i``: its values and the case's own words."""
    err = InputError(f"sweep point {i}", where, "values the case accepts", inner)
    err.args = (f"sweep point {i} ({where}): {inner}",)
    return err


def _refuse_out_of_range(case_text: str, names: Sequence[str], values: np.ndarray) -> None:
    """invalid="raise": refuse, before any point runs, the first point (in point order) with a
    swept value outside its key's own range (:func:`_key_range`, open and closed ends and
    floors as the model checks them), with the error the run would give for that point.

    Cross-field checks (``propellant_mass < m0``, a schedule within the burn) are left to
    the run.  A point the case accepts after all is left to the run too (never a refusal
    the run would not make)."""
    bad = np.zeros(values.shape[0], dtype=bool)
    for j, k in enumerate(names):
        r = _key_range(k)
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
        case_from_dict(_point_dict(_base_dict(case_text), names, values[i]))
    except InputError as e:  # the words of run_chunk for this point
        raise _point_error(i, _describe(names, values[i]), str(e)) from None


class _BadPoint(Exception):
    """A chunk ``k`` with a rejected point under invalid="raise" (``err``: its InputError)."""

    def __init__(self, k: int, err: InputError):
        super().__init__(k, err)
        self.k, self.err = k, err


#: Test hook: called with the chunk index before each chunk runs (fault injection).
_before_chunk: Callable[[int], None] | None = None


def _chunk_task(case_text, names, values, tol, method, max_steps, k):
    if _before_chunk is not None:
        _before_chunk(k)
    return run_chunk(case_text, names, values, tol, method, max_steps)


def sweep(case: Case, params: Mapping[str, Any], *, grid: bool = True, tol: float = 1e-12,
          method: str = "III", max_steps: int = 100_000, workers: int | None = None,
          chunk_size: int | None = None, progress: bool | None = None, client: Any = None,
          resume_dir: str | os.PathLike | None = None, invalid: str = "raise",
          retries: int = 2) -> SweepResult:
    """Run many trajectories of ``case`` to burn-out.

    Parameters
    ----------
    case : Case
        The nominal case; each point overrides some of its values.
    params : mapping of str to array_like
        ``{"section.key": values}`` with the keys of ``--set`` (``launch.gamma_deg``,
        ``vehicle.cd``, ``environment.rho0``, ``stage.2.thrust``, ``stage.1.schedule.1.t``,
        ...), SI units, degrees.
    grid : bool
        True: every combination (the Cartesian product, first key slowest).  False: the arrays
        are zipped (equal lengths), one point per index.
    tol, method, max_steps
        As for :func:`gravturn.simulate`.
    workers : int, optional
        Threads of the local run (default: the number of CPUs).  1 runs in this thread.
    chunk_size : int, optional
        Points per chunk (the unit of parallel work, of resumption and of Dask tasks); default
        about a quarter of the points per worker, between 64 and 4096.
    progress : bool, optional
        A rich progress bar on stderr; default: only when stderr is a terminal.
    client : dask.distributed.Client, optional
        Run the chunks on this Dask cluster instead of local threads; results stream back as
        chunks finish, and a chunk whose worker is lost is run again (``retries`` times).
    resume_dir : path, optional
        Write each finished chunk there and skip chunks already written by an earlier run of
        the same sweep.
    invalid : {"raise", "mark"}
        A point whose values the case validation rejects: raise :class:`InputError` naming the
        point (default), or mark it ``"invalid_input"`` with the message and go on.  Under
        ``"raise"`` the first point with a value outside its key's own range is refused
        before any point runs; otherwise the error is that of the first rejected point in
        point order (chunks after a rejecting one are cancelled, those before it finish).
    retries : int
        Times a failed or lost chunk is submitted again (Dask runs).

    Returns
    -------
    SweepResult
        Equal, point for point and bit for bit, to ``gt.simulate`` of each point's case.
    """
    run = _settings(case, method, tol, max_steps, workers, chunk_size, invalid, retries)
    _check_resume_dir(resume_dir)
    _check_client(client)
    grid = _checks.flag("grid", grid)
    names, values, shape, coords = _points(params, grid, case_to_dict(case))
    return _run(case, names, values, shape, coords, progress=progress, client=client,
                resume_dir=resume_dir, **run)


#: The most threads a sweep starts (a thread per core is the useful number; 100000 threads ran,
#: twice as slowly, on the project's 2-core machine).
MAX_WORKERS = 1024


def _settings(case, method, tol, max_steps, workers, chunk_size, invalid, retries) -> dict:
    """The run settings shared by :func:`sweep` and :func:`monte_carlo`, checked and
    normalised (an InputError names the first bad one)."""
    from .simulate import _check_args
    if not isinstance(case, Case):
        raise InputError("case", type(case).__name__, "a gravturn.Case (gt.load_case or gt.preset)")
    method, tol, max_steps, _ = _check_args(case, method, tol, max_steps, None)
    _checks.choice("invalid", invalid, ("raise", "mark"))
    if workers is None:
        workers = os.cpu_count() or 1
    for name, v, lo, hi in (("chunk_size", 1 if chunk_size is None else chunk_size, 1, 10**9),
                            ("retries", retries, 0, 100), ("workers", workers, 1, MAX_WORKERS)):
        _checks.integer(name, v, lo, hi)
    return dict(method=method, tol=tol, max_steps=max_steps, workers=int(workers),
                chunk_size=None if chunk_size is None else int(chunk_size), invalid=invalid,
                retries=int(retries))


def _run(case, names, values, shape, coords, *, tol, method, max_steps, workers, chunk_size,
         progress, client, resume_dir, invalid, retries, dispersions=None, seed=None):
    t_start = time.perf_counter()
    root = _check_resume_dir(resume_dir)
    _check_client(client)
    case_text = dumps_toml(case)
    if invalid == "raise":
        _refuse_out_of_range(case_text, names, values)
    n = values.shape[0]
    old = None
    if root is not None:
        try:
            root.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise InputError("resume_dir", str(root), "a writable directory", _one_line(e)) from None
        old = _read_manifest(root)
        if chunk_size is None and old and isinstance(old.get("chunk_size"), int) and \
                old["chunk_size"] >= 1:
            # the default chunk size depends on the worker count, the results do not: a
            # resume with other workers takes the chunks of the directory
            chunk_size = old["chunk_size"]
    if chunk_size is None:
        chunk_size = min(4096, max(64, -(-n // (4 * (8 if client is not None else workers)))))
    chunk_size = int(chunk_size)
    bounds = [(a, min(a + chunk_size, n)) for a in range(0, n, chunk_size)]
    # column-major: each output column is contiguous, and the result's arrays are views of it
    # (no copy at the end: the peak memory is this array, the points and two index columns)
    OUT = np.empty((n, N_OUT), order="F")
    messages: dict[int, str] = {}
    store = None
    loaded = 0
    todo = list(range(len(bounds)))
    lock = threading.Lock()

    def invalid_error(a: int, out: np.ndarray, msg: dict[int, str]) -> InputError | None:
        """invalid="raise": the InputError of the first rejected point of a chunk."""
        if invalid != "raise":
            return None
        bad = np.nonzero(out[:, _C["status"]] == _INVALID)[0]
        if not bad.size:
            return None
        i = int(bad[0])
        where, inner = msg[i].split(": ", 1) if ": " in msg.get(i, "") else \
            (_describe(names, values[a + i]), msg.get(i, "rejected"))
        return _point_error(a + i, where, inner)  # the case's own words

    first_bad = None
    if root is not None:
        # everything a chunk's numbers depend on (not the workers, nor the invalid policy:
        # that only decides whether a rejected point raises, on loaded chunks as on new ones)
        spec = {"format": _FORMAT, "case": case_text, "names": list(names),
                "values_sha256": _sha256(np.ascontiguousarray(values, dtype="<f8").tobytes()),
                "n": n, "chunk_size": chunk_size, "tol": tol, "method": method,
                "max_steps": max_steps}
        manifest = dict(spec, fingerprint=_sha256(_canonical(spec)))
        _check_manifest(root, manifest, old)
        store = _Store(root, manifest, old)
        store.check_places(len(bounds))
        todo = []
        for k, (a, b) in enumerate(bounds):
            got = store.load(k, a, b)
            if got is None:
                todo.append(k)
                continue
            OUT[a:b] = got[0]
            messages.update({a + i: m for i, m in got[1].items()})
            loaded += 1
            if first_bad is None and invalid == "raise" and \
                    (got[0][:, _C["status"]] == _INVALID).any():
                first_bad = k
        if first_bad is not None:  # what a fresh run raises: chunks before it run first
            todo = [k for k in todo if k < first_bad]
    bar = _progress(progress, n)
    done_points = [n - sum(bounds[k][1] - bounds[k][0] for k in todo)]

    def finish(k: int, res: tuple[np.ndarray, dict[int, str]]) -> None:
        a, b = bounds[k]
        out, msg = res
        err = invalid_error(a, out, msg)
        if err is not None:
            raise _BadPoint(k, err)
        if store is not None:
            store.save(k, a, b, out, msg)
        with lock:
            OUT[a:b] = out
            messages.update({a + i: m for i, m in msg.items()})
            done_points[0] += b - a
            if bar is not None:
                bar[0].update(bar[1], completed=done_points[0])

    def task(k):
        a, b = bounds[k]
        return _chunk_task(case_text, names, values[a:b], tol, method, max_steps, k)

    # invalid="raise" reports the first rejected point in point order, whatever the workers,
    # chunk size or resume state: a chunk that rejects a point stops the chunks after it (not
    # yet started ones are cancelled) while every chunk before it finishes, and the smallest
    # rejecting chunk raises (within a chunk, its first rejected point)
    bad: dict[int, InputError] = {}
    retried = 0
    try:
        if client is not None and todo:
            retried = _run_dask(client, todo, bounds, case_text, names, values, tol, method,
                                max_steps, retries, finish, bad)
        elif workers > 1 and len(todo) > 1:
            with cf.ThreadPoolExecutor(max_workers=workers) as ex:
                # each chunk is finished in its worker thread, so that no future holds its
                # results (they would double the memory of the sweep until the end)
                futs = {ex.submit(lambda k: finish(k, task(k)), k): k for k in todo}
                try:
                    for f in cf.as_completed(futs):
                        if f.cancelled():
                            continue
                        try:
                            f.result()
                        except _BadPoint as e:
                            bad[e.k] = e.err
                            for g, j in futs.items():
                                if j > e.k:
                                    g.cancel()
                except BaseException:
                    for f in futs:
                        f.cancel()
                    raise
        else:
            for k in todo:
                try:
                    finish(k, task(k))
                except _BadPoint as e:
                    bad[e.k] = e.err
                    break
    finally:
        if bar is not None:
            bar[0].stop()
    if bad:
        raise bad[min(bad)]
    if first_bad is not None:
        a, b = bounds[first_bad]
        err = invalid_error(a, OUT[a:b], {i - a: m for i, m in messages.items() if a <= i < b})
        if err is not None:
            raise err
    seconds = time.perf_counter() - t_start
    codes = OUT[:, _C["status"]].astype(np.intp)
    status = np.array(STATUS_CODES, dtype=object)[codes]
    inv = codes == _INVALID
    del codes
    if inv.any():
        for j in range(2, N_OUT):
            OUT[inv, j] = math.nan
    del inv
    timing = {"seconds": seconds, "points_per_second": n / seconds if seconds > 0 else math.inf,
              "chunks": len(bounds), "chunks_loaded": loaded, "chunks_retried": retried,
              "workers": "dask" if client is not None else workers}
    col = {k: OUT[:, _C[k]] for k in ("t", "x", "z", "u", "w", "mass", "error_estimate")}
    return SweepResult(names=tuple(names), inputs=values, status=status,
                       n_steps=OUT[:, _C["n_steps"]].astype(np.int64), messages=messages,
                       case=case, method=method, tol=tol, max_steps=max_steps, shape=shape,
                       coords=coords, dispersions=dispersions, seed=seed, timing=timing,
                       invalid=invalid, **col)


def _run_dask(client, todo, bounds, case_text, names, values, tol, method, max_steps, retries,
              finish, bad) -> int:
    """Run the chunks ``todo`` on a Dask cluster; a chunk that rejects a point (invalid=
    "raise") is recorded in ``bad`` and cancels the chunks after it, as the local runs do."""
    try:
        from distributed import as_completed
    except ImportError:
        raise InputError("client", type(client).__name__,
                         "a dask.distributed Client (pip install 'gravturn[dask]')") from None
    attempts = {k: 0 for k in todo}
    retried = 0

    def submit(k):
        a, b = bounds[k]
        return client.submit(_chunk_task, case_text, list(names), values[a:b], tol, method,
                             max_steps, k, pure=False, retries=retries)
    futs = {}
    for k in todo:
        f = submit(k)
        futs[f] = k
    ac = as_completed(list(futs))
    for f in ac:
        k = futs.pop(f)
        if bad and k > min(bad):
            continue  # cancelled: a chunk before it rejects a point
        try:
            res = f.result()
        except GravturnError:
            raise
        except Exception as e:  # noqa: BLE001 - a lost worker (KilledWorker), a transport error
            attempts[k] += 1
            if attempts[k] > retries:
                raise GravturnError(f"sweep: chunk {k} failed {attempts[k]} times on the "
                                    f"cluster: {type(e).__name__}: {e}") from None
            retried += 1
            g = submit(k)
            futs[g] = k
            ac.add(g)
            continue
        try:
            finish(k, res)
        except _BadPoint as e:
            bad[e.k] = e.err
            for g, j in futs.items():
                if j > e.k:
                    g.cancel()
    return retried


# --------------------------------------------------------------------------------------------
# Monte Carlo


def _nominal(base: dict[str, Any], key: str) -> float | None:
    section, name = key.rsplit(".", 1)
    if section == "launch" and name in ("speed", "gamma_deg", "u0", "w0"):
        launch = dict(base.get("launch", {}))
        launch_form(launch, name)  # the nominal in the form asked for, whatever the case's
        v = launch.get(name)
        return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else None
    if section.startswith("stage."):
        t = stage_table(base, section, name, key, key)
    else:
        t = base.get(section, {})
    v = t.get(name)
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else None


def parse_dispersion(key: str, spec: Any, nominal: float | None) -> dict[str, Any]:
    """Normalise a dispersion spec: ``("normal", sigma)`` (about the nominal value),
    ``("normal", mean, sigma)``, ``("uniform", low, high)``, the same as a dict
    (``{"dist": "normal", "sigma": 0.5}``), or the CLI text ``normal:0.5`` /
    ``normal:85:0.5`` / ``uniform:84:86``."""
    field_ = f"dispersion of {key}"
    if isinstance(spec, str):
        parts = spec.split(":")
        try:
            spec = (parts[0].strip(),) + tuple(float(p) for p in parts[1:])
        except ValueError:
            raise InputError(field_, spec, "normal:SIGMA, normal:MEAN:SIGMA or uniform:LOW:HIGH") from None
    if isinstance(spec, Mapping):
        d = dict(spec)
    elif isinstance(spec, (tuple, list)) and spec and isinstance(spec[0], str):
        kind, nums = spec[0], list(spec[1:])
        if kind not in ("normal", "uniform"):
            raise InputError(f"{field_}: dist", kind, '"normal" or "uniform"')
        if kind == "normal" and len(nums) == 1:
            d = {"dist": "normal", "sigma": nums[0]}
        elif kind == "normal" and len(nums) == 2:
            d = {"dist": "normal", "mean": nums[0], "sigma": nums[1]}
        elif kind == "uniform" and len(nums) == 2:
            d = {"dist": "uniform", "low": nums[0], "high": nums[1]}
        else:
            raise InputError(field_, spec, "(\"normal\", sigma), (\"normal\", mean, sigma) or "
                             "(\"uniform\", low, high)")
    else:
        raise InputError(field_, spec, "(\"normal\", sigma), (\"normal\", mean, sigma) or "
                         "(\"uniform\", low, high)")
    dist = d.get("dist")
    allowed = {"normal": {"dist", "mean", "sigma"}, "uniform": {"dist", "low", "high"}}
    if dist not in allowed:
        raise InputError(f"{field_}: dist", dist, '"normal" or "uniform"')
    extra = set(d) - allowed[dist]
    if extra:
        raise InputError(f"{field_}: {sorted(extra)[0]}", d[sorted(extra)[0]],
                         "keys " + ", ".join(sorted(allowed[dist])))

    def num(name: str) -> float:
        return _checks.real(f"{field_}: {name}", d.get(name), allowed="a finite number") + 0.0
    if dist == "normal":
        if "mean" not in d:
            if nominal is None:
                raise InputError(f"{field_}: mean", None,
                                 "a mean: the case has no nominal value for this key")
            d["mean"] = nominal
        mean, sigma = num("mean"), num("sigma")
        if sigma < 0:
            raise InputError(f"{field_}: sigma", sigma, "sigma >= 0")
        return {"dist": "normal", "mean": mean, "sigma": sigma}
    lo, hi = num("low"), num("high")
    if not lo <= hi:
        raise InputError(f"{field_}: low/high", [lo, hi], "low <= high")
    if not math.isfinite(hi - lo):
        raise InputError(f"{field_}: low/high", [lo, hi],
                         "a finite width high - low (numpy cannot sample a wider interval)")
    return {"dist": "uniform", "low": lo, "high": hi}


#: Seeds accepted by :func:`monte_carlo` (numpy's generators take any; netCDF and JSON readers
#: take 64-bit integers): 0 <= seed < 2**63.
SEED_LIMIT = 2 ** 63


def _check_seed(seed: Any) -> None:
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)) or \
            not 0 <= int(seed) < SEED_LIMIT:
        shown = seed if isinstance(seed, (int, np.integer)) and abs(int(seed)) < 10 ** 30 \
            else _one_line(repr(seed), 40)
        raise InputError("seed", shown, "an integer, 0 <= seed < 2**63")


def _dispersion_pairs(dispersions: Any) -> list[tuple[str, Any]]:
    """The (key, spec) pairs of a mapping or of a sequence of pairs (the order and repeats of
    a command line); a key given twice is refused, as a repeated ``--param`` is."""
    shape = 'a non-empty mapping {"section.key": spec} or a sequence of (key, spec) pairs'
    if isinstance(dispersions, Mapping):
        pairs = list(dispersions.items())
    elif isinstance(dispersions, (list, tuple)) and \
            all(isinstance(p, (list, tuple)) and len(p) == 2 for p in dispersions):
        pairs = [(k, spec) for k, spec in dispersions]
    else:
        raise InputError("dispersions", type(dispersions).__name__, shape)
    if not pairs:
        raise InputError("dispersions", "empty", shape)
    seen = set()
    for k, _ in pairs:
        if isinstance(k, str) and k in seen:
            raise InputError("dispersions", k, "each key once", "a repeated key")
        if isinstance(k, str):
            seen.add(k)
    return pairs


def monte_carlo(case: Case, dispersions: Mapping[str, Any] | Sequence[tuple[str, Any]], *,
                samples: int, seed: int = 0,
                tol: float = 1e-12, method: str = "III", max_steps: int = 100_000,
                workers: int | None = None, chunk_size: int | None = None,
                progress: bool | None = None, client: Any = None, resume_dir: str | os.PathLike | None = None,
                invalid: str = "mark", retries: int = 2) -> SweepResult:
    """A sweep over sampled dispersions (Monte Carlo).

    Parameters
    ----------
    dispersions : mapping of str to spec, or sequence of (str, spec) pairs
        ``{"vehicle.thrust": ("normal", 2000.0), "launch.gamma_deg": ("uniform", 84, 86)}``;
        a normal spec without a mean is centred on the case's nominal value
        (see :func:`parse_dispersion`).  As pairs (e.g. the ``--disperse`` options in the
        order given) a key given twice is refused.
    samples : int
        Number of points.
    seed : int, default 0
        Seed of :func:`numpy.random.default_rng`, ``0 <= seed < 2**63``; the same seed gives
        the same points (the CLI's ``--seed`` has the same default).  Keys are sampled in
        the order given.
    invalid : {"mark", "raise"}
        A sample the case validation rejects (a negative drag coefficient from a wide normal,
        say) is marked ``"invalid_input"`` by default and left out of the statistics.

    Other Parameters
    ----------------
    tol, method, max_steps, workers, chunk_size, progress, client, resume_dir, retries
        As in :func:`sweep`.

    Returns
    -------
    SweepResult
        One row per sample; ``result.summary()`` gives the statistics.
    """
    run = _settings(case, method, tol, max_steps, workers, chunk_size, invalid, retries)
    _check_resume_dir(resume_dir)
    _check_client(client)
    samples = _checks.integer("samples", samples, 1, 2**62, allowed="an integer >= 1")
    _check_seed(seed)
    pairs = _dispersion_pairs(dispersions)
    _check_memory("samples", int(samples), len(pairs))
    base = case_to_dict(case)
    specs = {}
    for k, spec in pairs:
        _check_key(k, base)
        specs[k] = parse_dispersion(k, spec, _nominal(base, k))
    rng = np.random.default_rng(int(seed))
    cols = {}
    for k, s in specs.items():
        if s["dist"] == "normal":
            cols[k] = rng.normal(s["mean"], s["sigma"], int(samples))
        else:
            cols[k] = rng.uniform(s["low"], s["high"], int(samples))
    names, values, _, _ = _points(cols, False, base)
    return _run(case, names, values, None, None, progress=progress, client=client,
                resume_dir=resume_dir, dispersions=specs, seed=int(seed), **run)


def parse_values(spec: str, field_: str = "--param") -> np.ndarray:
    """Values of a CLI ``--param KEY=SPEC``: ``LO:HI:N`` (N evenly spaced values, ends
    included), ``a,b,c`` (a list) or one number."""
    text = spec.strip()
    try:
        if ":" in text:
            parts = text.split(":")
            if len(parts) != 3:
                raise ValueError
            lo, hi, k = float(parts[0]), float(parts[1]), int(parts[2])
            if k < 1 or not (math.isfinite(lo) and math.isfinite(hi)):
                raise ValueError
            _check_memory(field_, k)
            return np.linspace(lo, hi, k)
        vals = np.array([float(p) for p in text.split(",")], dtype=float)
        if not np.isfinite(vals).all():
            raise ValueError
        return vals
    except InputError:
        raise
    except ValueError:
        raise InputError(field_, spec, "LO:HI:N (N >= 1 evenly spaced values), a,b,c or one "
                         "finite number") from None
