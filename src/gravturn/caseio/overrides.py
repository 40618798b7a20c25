"""``--set`` overrides: ``section.key=value`` strings parsed and applied to a raw case dict, and
the ``stage.N`` and ``stage.N.schedule.M`` tables they (and sweep keys) address.
"""

from __future__ import annotations

import tomllib
import warnings
from typing import Any, Iterable

from ..errors import InputError
from .launch import check_one_launch_form, launch_form
from .schema import SCHEMA

__all__ = ["parse_override", "apply_overrides", "stage_table"]

#: The value of ``--set section.key=`` (empty): remove the key.
_REMOVE = type("_Remove", (), {"__repr__": lambda self: "''"})()


def parse_override(item: str) -> tuple[str, str, Any]:
    """Split ``section.key=value`` into (section, key, value); the value is read as TOML.

    ``stage.N.key=value`` addresses the N-th ``[[stage]]`` table (section ``"stage.N"``),
    ``stage.N.schedule.M.key=value`` the M-th ``[[stage.schedule]]`` entry of it.  An
    empty value (``launch.kick_speed=``) removes a key the case has, with a warning that says
    so (a shell variable that expanded to nothing must not drop a key silently), and is refused
    for a key the case does not have; a launch key of the other velocity form converts the
    launch to that form (see :func:`launch_form`).
    """
    if not isinstance(item, str) or "=" not in item or "." not in item.split("=", 1)[0]:
        raise InputError("--set", item, "section.key=VALUE, e.g. vehicle.cd=0.2")
    lhs, raw = item.split("=", 1)
    section, key = (part.strip() for part in lhs.rsplit(".", 1))
    raw = raw.strip()
    if raw == "":
        return section, key, _REMOVE
    if len(raw) > 1000:
        raise InputError(f"--set {section}.{key}", raw, "a value of at most 1000 characters")
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except (tomllib.TOMLDecodeError, ValueError, RecursionError):
        hint = (f"a word is a string: quote it, --set '{section}.{key}=\"{raw}\"'"
                if raw.replace("_", "").isalnum() and not raw[0].isdigit() else None)
        raise InputError(f"--set {section}.{key}", raw,
                         "a TOML value: a number (1.5, 2e3), true/false or a quoted string",
                         hint) from None
    return section, key, value


def stage_table(d: dict[str, Any], section: str, name: str, field_: str,
                value: Any) -> dict[str, Any]:
    """The table of a raw case dict that a ``stage.N`` or ``stage.N.schedule.M`` section names.

    Parameters
    ----------
    d : dict
        A raw case dict (as read from TOML).
    section : str
        ``"stage.N"`` (the N-th ``[[stage]]`` table) or ``"stage.N.schedule.M"`` (the M-th
        ``[[stage.schedule]]`` entry of that stage), counted from 1.
    name : str
        The key to be set in that table (``"cd"``), for the messages.
    field_, value
        The field and value an error names (``"--set stage.2.cd"`` and the value given,
        ``"sweep key stage.2.cd"`` and the key).

    Returns
    -------
    dict
        The table itself (not a copy), to set a key in.

    Raises
    ------
    InputError
        A case without ``[[stage]]`` tables (use ``vehicle.KEY``), an N or M out of range or
        not a number, or a malformed section.
    """
    parts = section.split(".")
    stages = d.get("stage")
    if not isinstance(stages, list) or not stages:
        raise InputError(field_, value, f"vehicle.{name}", "this case has no [[stage]] "
                         "tables: its one stage is the [vehicle] table")
    n = len(stages)
    if len(parts) not in (2, 4) or (len(parts) == 4 and parts[2] != "schedule"):
        raise InputError(field_, value, "stage.N.KEY or stage.N.schedule.M.KEY")
    if not parts[1].isdigit() or not 1 <= int(parts[1]) <= n:
        raise InputError(field_, value, f"stage.N.key with 1 <= N <= {n} (the case's "
                         f"[[stage]] tables)")
    table = stages[int(parts[1]) - 1]
    if len(parts) == 2:
        return table
    sched = table.get("schedule") if isinstance(table, dict) else None
    m = len(sched) if isinstance(sched, list) else 0
    if m == 0:
        raise InputError(field_, value, f"stage.N.schedule.M.{name} of a stage with "
                         "[[stage.schedule]] entries", f"stage {parts[1]} has none; add them "
                         "in the case file")
    if not parts[3].isdigit() or not 1 <= int(parts[3]) <= m:
        raise InputError(field_, value, f"stage.{parts[1]}.schedule.M.{name} with "
                         f"1 <= M <= {m} (stage {parts[1]}'s [[stage.schedule]] entries)")
    return sched[int(parts[3]) - 1]


def apply_overrides(d: dict[str, Any], overrides: Iterable[str]) -> dict[str, Any]:
    """Apply ``section.key=value`` strings to a raw case dict (in place) and return it.

    Sections are the tables (``environment``, ``vehicle``, ``launch``), ``stage.N`` (the N-th
    ``[[stage]]`` table) and ``stage.N.schedule.M`` (its M-th ``[[stage.schedule]]`` entry,
    which must exist: an override changes an entry's key, it does not add entries).
    """
    parsed = [parse_override(item) for item in overrides]
    check_one_launch_form((f"{s_}.{k}" for s_, k, v in parsed if v is not _REMOVE), "--set")
    for section, key, value in parsed:
        if section == "launch" and key in ("speed", "gamma_deg", "u0", "w0") and \
                value is not _REMOVE and isinstance(d.get("launch"), dict):
            try:
                launch_form(d["launch"], key)
            except (TypeError, ValueError, OverflowError):
                pass  # the file's own launch values are bad: its validation names them
        if section == "stage" or section.startswith("stage."):
            table = stage_table(d, section, key, f"--set {section}.{key}", value)
        elif section not in SCHEMA:
            raise InputError(f"--set {section}.{key}", value,
                             "a key of one of the tables " + ", ".join(SCHEMA) + " or stage.N")
        else:
            table = d.setdefault(section, {})
        if not isinstance(table, dict):
            raise InputError(section, table, "a TOML table")
        if value is _REMOVE:
            if key not in table:
                raise InputError(f"--set {section}.{key}", "",
                                 f"a value; an empty value removes a key, and the case has no "
                                 f"{section}.{key}")
            del table[key]
            warnings.warn(f"--set {section}.{key}= removes {section}.{key} from the case "
                          f"(its default applies, if it has one)", UserWarning, stacklevel=3)
            continue
        table[key] = value
    return d
