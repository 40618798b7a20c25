"""A raw case dict (as read from TOML) validated into a :class:`gravturn.Case`: its tables, its
``[[stage]]`` tables with their schedules and pitch programs, and its ``[[event]]`` tables.
An error names its key as ``--set`` and sweeps do (``stage.2.mass_flow``, ``event.1.value``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ..errors import MISSING, InputError
from ..model import (EVENT_KINDS, Case, Environment, Event, Launch, ScheduleEntry, Stage,
                     Vehicle)
from .launch import launch_from_table
from .schema import COAST_KEYS, EVENT_KEYS, REQUIRED, SCHEDULE_KEYS, SCHEMA, STAGE_KEYS, TOP_LEVEL_KEYS

__all__ = ["case_from_dict", "launch_of"]


def case_from_dict(d: dict[str, Any], *, source: str = "<dict>") -> Case:
    """Validate a raw case dict (as read from TOML) and build the Case."""
    if not isinstance(d, dict):
        raise InputError("case", type(d).__name__, "a table of tables")
    for key in d:
        if key not in SCHEMA and key not in TOP_LEVEL_KEYS:
            raise InputError(key, d[key], "the tables " + ", ".join(SCHEMA) + ", [[stage]], "
                             "[[event]] and the key name",
                             "unknown table or top-level key")
    name = d.get("name", "")
    if not isinstance(name, str):
        raise InputError("name", name, "a string")
    env = _environment(d)
    launch = launch_of(d)
    events = _events(d["event"]) if "event" in d else ()
    if "stage" in d:
        if "vehicle" in d:
            raise InputError("vehicle/stage", "both given",
                             "either a [vehicle] table or [[stage]] tables, not both")
        stages = _stages(d["stage"])
        return Case(environment=env, stages=stages, launch=launch, name=name or Path(source).stem,
                    events=events)
    veh = Vehicle(**_table(d, "vehicle"))
    return Case(environment=env, vehicle=veh, launch=launch, name=name or Path(source).stem,
                events=events)


def launch_of(d: dict[str, Any]) -> Launch:
    """The validated Launch of a raw case dict (its ``[launch]`` table with the defaults
    filled in), as :func:`case_from_dict` builds it."""
    return launch_from_table(_table(d, "launch"), has_table="launch" in d)


def _table(d: dict[str, Any], section: str) -> dict[str, Any]:
    """The keys of the table ``section`` of :data:`SCHEMA`, with its defaults filled in."""
    t = d.get(section, {})
    if not isinstance(t, dict):
        raise InputError(section, t, f"a table [{section}]")
    allowed = SCHEMA[section]
    _refuse_unknown(t, allowed, section)
    out = {}
    for key, default in allowed.items():
        if key in t:
            out[key] = t[key]
        elif default is REQUIRED and section == "vehicle":
            raise InputError(f"{section}.{key}", MISSING, "a value (required key)")
        elif default is not None:
            out[key] = default
    return out


#: The environment keys refused whatever their value, by the earth or atmosphere that makes
#: them meaningless: ``g`` on a round earth (its gravity is ``mu / r^2``), ``rho0``,
#: ``scale_height``, ``p0`` in the standard atmosphere.
REFUSED_KEYS = {("earth", "round"): ("g",),
                ("atmosphere", "us76"): ("rho0", "scale_height", "p0")}


def _environment(d: dict[str, Any]) -> Environment:
    """The ``[environment]`` table as an Environment: ``g`` refused with a round earth (its
    gravity is ``mu / r^2``) and ``rho0``, ``scale_height``, ``p0`` with the standard
    atmosphere, whatever their values."""
    t = _table(d, "environment")
    raw = d.get("environment", {})
    if t["earth"] == "round" and "g" in raw:
        raise InputError("environment.g", raw["g"], 'no g with environment.earth = "round"',
                         "gravity is mu / r^2 there: give mu and radius; --set "
                         "environment.g= removes it")
    if t["atmosphere"] == "us76":  # given at all, even at its default value
        for key in REFUSED_KEYS[("atmosphere", "us76")]:
            if key in raw:
                raise InputError(f"environment.{key}", raw[key],
                                 f'no {key} with environment.atmosphere = "us76"',
                                 "the standard atmosphere gives density and pressure at every "
                                 f"altitude; --set environment.{key}= removes it")
    return Environment(**t)


def _refuse_unknown(t: dict[str, Any], allowed: Any, label: str) -> None:
    """An InputError naming ``label.key`` for the first key of ``t`` not in ``allowed``."""
    for key in t:
        if key not in allowed:
            raise InputError(f"{label}.{key}", t[key], "one of the keys " + ", ".join(allowed),
                             "unknown key")


def _events(raw: Any) -> tuple[Event, ...]:
    """The ``[[event]]`` tables as :class:`gravturn.Event` objects (errors name ``event.N.key``)."""
    if not isinstance(raw, list) or not all(isinstance(t, dict) for t in raw):
        raise InputError("event", raw if not isinstance(raw, (list, dict)) else type(raw).__name__,
                         "[[event]] tables with kind and any of value, direction, terminal, name")
    out = []
    for k, t in enumerate(raw):
        label = f"event.{k + 1}"
        _refuse_unknown(t, EVENT_KEYS, label)
        if "kind" not in t:
            raise InputError(f"{label}.kind", MISSING,
                             "apogee, altitude, vertical_speed or path_angle (required)")
        if t["kind"] in EVENT_KINDS and t["kind"] != "apogee" and "value" not in t:
            # (as --event KIND=VALUE requires it)
            raise InputError(f"{label}.value", MISSING,
                             f"the level the {t['kind']} crosses (m, m/s or deg; required)")
        try:
            out.append(Event(**t))
        except InputError as e:
            raise _relabel(e, "event.", f"{label}.") from None
    return tuple(out)


def _stages(raw: Any) -> tuple[Stage, ...]:
    """The ``[[stage]]`` tables as Stage objects (errors name ``stage.N.key``)."""
    if not isinstance(raw, list) or not raw or not all(isinstance(t, dict) for t in raw):
        raise InputError("stage", raw, "one or more [[stage]] tables")
    stages: list[Stage] = []
    for k, t in enumerate(raw):
        label = f"stage.{k + 1}"  # the key syntax of --set and sweeps: stage.2.mass_flow
        _refuse_unknown(t, STAGE_KEYS, label)
        veh = _stage_vehicle(t, label, stages[-1] if stages else None)
        sched = _schedule(t.get("schedule") or [], label)
        if "pitch_angle" in t and "pitch" not in t:
            raise InputError(f"{label}.pitch_angle", t["pitch_angle"],
                             "a pitch_angle only with a pitch table (pitch = [[t, deg], ...])")
        try:
            stages.append(Stage(vehicle=veh, schedule=sched,
                                interpolate=t.get("interpolate", "step"),
                                pitch=t.get("pitch", ()),
                                pitch_angle=t.get("pitch_angle", "alpha_deg"),
                                jettison_mass=t.get("jettison_mass", 0.0),
                                coast_time=t.get("coast_time", 0.0),
                                **{k: t[k] for k in COAST_KEYS if k in t}))
        except InputError as e:
            raise _relabel(e, "stage.", f"{label}.") from None
    return tuple(stages)


def _stage_vehicle(t: dict[str, Any], label: str, prev: Stage | None) -> Vehicle:
    """The Vehicle of a ``[[stage]]`` table; its ``m0``, if not given, is the previous stage's
    burn-out mass less its jettisoned mass."""
    vk = {key: t[key] for key in SCHEMA["vehicle"] if key in t}
    if "m0" not in vk and prev is not None:
        vk["m0"] = prev.vehicle.m1 - prev.jettison_mass
    for key, default in SCHEMA["vehicle"].items():
        if key not in vk:
            if default is REQUIRED:
                raise InputError(f"{label}.{key}", MISSING, "a value (required key)")
            vk[key] = default
    try:
        return Vehicle(**vk)
    except InputError as e:
        raise _relabel(e, "vehicle.", f"{label}.") from None


def _schedule(raw: Any, label: str) -> tuple[ScheduleEntry, ...]:
    """The ``[[stage.schedule]]`` entries of a stage (errors name ``stage.N.schedule.M.key``)."""
    if not isinstance(raw, list):
        raise InputError(f"{label}.schedule", raw, "a list of [[stage.schedule]] tables")
    sched = []
    for j, entry in enumerate(raw):
        if not isinstance(entry, dict):
            raise InputError(f"{label}.schedule.{j + 1}", entry,
                             "a table with t and any of thrust, mass_flow, alpha_deg, eps_deg")
        _refuse_unknown(entry, SCHEDULE_KEYS, f"{label}.schedule.{j + 1}")
        if "t" not in entry:
            raise InputError(f"{label}.schedule.{j + 1}.t", MISSING,
                             "the time after ignition, s (required)")
        try:
            sched.append(ScheduleEntry(**entry))
        except InputError as e:
            raise _relabel(e, "schedule", f"{label}.schedule.{j + 1}") from None
    return tuple(sched)


def _relabel(e: InputError, old: str, new: str) -> InputError:
    """``e`` with the field's prefix ``old`` replaced by ``new`` (the stage's index)."""
    field_ = new + e.field[len(old):] if e.field.startswith(old) else f"{new}: {e.field}"
    return InputError(field_, e.value, e.allowed, e.reason)
