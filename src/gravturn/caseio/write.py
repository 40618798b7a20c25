"""A case written back: :func:`case_to_dict` (the raw dict, the inverse of
:func:`~gravturn.caseio.case_from_dict`) and :func:`dumps_toml` (TOML text that reads back to an
equal case).
"""

from __future__ import annotations

import math
from typing import Any

from ..errors import InputError
from ..model import Case, Stage, Vehicle
from .launch import launch_to_table
from .schema import COAST_KEYS, SCHEDULE_KEYS

__all__ = ["case_to_dict", "dumps_toml"]


def _vehicle_dict(v: Vehicle) -> dict[str, Any]:
    return {"m0": v.m0, "thrust": v.thrust, "mass_flow": v.mass_flow,
            "propellant_mass": v.propellant_mass, "area": v.area, "cd": v.cd, "cl": v.cl,
            "alpha_deg": v.alpha_deg, "eps_deg": v.eps_deg,
            **({"exit_area": v.exit_area} if v.exit_area else {})}


def _stage_dict(s_: Stage, prev: Stage | None) -> dict[str, Any]:
    """The ``[[stage]]`` table of a stage (with its ``[[stage.schedule]]`` entries); a later
    stage's without ``m0`` where it is, to rounding, the one that follows from the stage
    before ``prev`` (so that the table read back with an override of an earlier stage's
    masses is that case, not a refused one)."""
    t = _vehicle_dict(s_.vehicle)
    derived = None if prev is None else prev.vehicle.m1 - prev.jettison_mass
    if derived is not None and abs(t["m0"] - derived) <= 1e-12 * derived:  # (to rounding)
        del t["m0"]
    t["jettison_mass"] = s_.jettison_mass
    t["coast_time"] = s_.coast_time
    t.update({k: getattr(s_, k) for k in COAST_KEYS if getattr(s_, k) is not None})
    if s_.interpolate != "step":
        t["interpolate"] = s_.interpolate
    if s_.pitch:
        t["pitch"] = [list(row) for row in s_.pitch]
        t["pitch_angle"] = s_.pitch_angle
    if s_.schedule:
        t["schedule"] = [{k: getattr(en, k) for k in SCHEDULE_KEYS
                          if getattr(en, k) is not None} for en in s_.schedule]
    return t


def _environment_dict(e) -> dict[str, Any]:
    """The ``[environment]`` table: the flat earth's with the paper's atmosphere as it always
    was, the round earth's with its own keys (and no ``g``), the standard atmosphere's without
    ``rho0``, ``scale_height`` and ``p0``."""
    d: dict[str, Any] = {"g": e.g} if not e.round else {"earth": e.earth}
    if e.us76:
        d["atmosphere"] = e.atmosphere
    else:
        d.update(rho0=e.rho0, scale_height=e.scale_height)
        if e.p0 != 101325.0:
            d["p0"] = e.p0
    if e.round:
        d.update(mu=e.mu, radius=e.radius, rotation_rate=e.rotation_rate)
    return d


def case_to_dict(case: Case) -> dict[str, Any]:
    """The raw dict of a case, the inverse of :func:`~gravturn.caseio.case_from_dict`
    (round-trips)."""
    if not isinstance(case, Case):
        raise InputError("case", type(case).__name__, "a gravturn.Case")
    e = case.environment
    d: dict[str, Any] = {
        "name": case.name,
        "environment": _environment_dict(e),
        "launch": launch_to_table(case.launch),
    }
    st = case.stages
    if len(st) == 1 and not st[0].schedule and not st[0].pitch and not st[0].jettison_mass \
            and not st[0].coast_time and all(getattr(st[0], k) is None for k in COAST_KEYS):
        d["vehicle"] = _vehicle_dict(case.vehicle)
    else:
        d["stage"] = [_stage_dict(s_, st[k - 1] if k else None) for k, s_ in enumerate(st)]
    if case.events:
        d["event"] = [{"kind": e.kind, "value": e.value, "direction": e.direction,
                       "terminal": e.terminal, "name": e.name} for e in case.events]
    return d


_TOML_ESCAPES = {"\\": "\\\\", '"': '\\"', "\b": "\\b", "\t": "\\t", "\n": "\\n",
                 "\f": "\\f", "\r": "\\r"}


def _is_control(c: str) -> bool:
    """True for the characters a TOML basic string must escape (U+0000-U+001F, U+007F)."""
    return ord(c) < 0x20 or ord(c) == 0x7F


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        f = float(v)
        if not math.isfinite(f):
            raise InputError("value", v, "a finite number")
        return repr(f)
    if isinstance(v, list):  # a pitch table: rows of numbers
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, str):
        return '"' + "".join(_TOML_ESCAPES.get(c) or (f"\\u{ord(c):04x}" if _is_control(c) else c)
                             for c in v) + '"'
    raise InputError("value", type(v).__name__, "a number, bool or str to write as TOML")


def dumps_toml(case: Case) -> str:
    """The case as TOML text that :func:`~gravturn.caseio.loads_case` reads back to an equal
    case."""
    d = case_to_dict(case)
    lines = [f"name = {_toml_value(d.pop('name'))}"]
    stages = d.pop("stage", None)
    events = d.pop("event", None)
    for section, table in d.items():
        lines.append(f"\n[{section}]")
        lines.extend(f"{k} = {_toml_value(v)}" for k, v in table.items())
    for t in stages or ():
        lines.append("\n[[stage]]")
        sched = t.pop("schedule", None)
        lines.extend(f"{k} = {_toml_value(v)}" for k, v in t.items())
        for en in sched or ():
            lines.append("[[stage.schedule]]")
            lines.extend(f"{k} = {_toml_value(v)}" for k, v in en.items())
    for t in events or ():
        lines.append("\n[[event]]")
        lines.extend(f"{k} = {_toml_value(v)}" for k, v in t.items())
    return "\n".join(lines) + "\n"
