"""Case files (TOML), built-in presets and ``--set`` overrides.

A case file has three tables, SI units, angles in degrees::

    [environment]
    g = 9.81
    rho0 = 1.225          # kg/m^3 at the launch altitude z0
    scale_height = 2.6e4  # m
    [vehicle]
    m0 = 7.77e5
    thrust = 1.555e7
    mass_flow = 2.029e3
    propellant_mass = 2.841e5
    area = 37.6
    cd = 0.15
    cl = 0.10
    alpha_deg = 2.0
    eps_deg = 0.0
    [launch]
    t0 = 0.0
    x0 = 0.0
    z0 = 0.0
    speed = 50.0          # m/s; alternatively u0 and w0
    gamma_deg = 80.0      # flight path angle at t0

An optional top-level ``name`` (a string) labels the case; :func:`dumps_toml` escapes its control
characters, so any name round-trips.  Unknown tables or keys are errors.  A case file is a regular
file of at most 1 MiB (:data:`MAX_CASE_BYTES`); errors name stage keys as ``--set`` and sweeps
do (``stage.2.mass_flow``, ``stage.1.schedule.2.t``).
Missing keys take the defaults listed in :data:`SCHEMA` (``None`` marks a required key).

Lift-off (``[launch]``): ``rail_length`` or ``rail_release_speed`` with ``gamma_deg`` for a launch
rail; ``kick_time`` or ``kick_speed`` with ``kick_deg`` for a vertical rise from rest and a
pitch-over kick; ``speed = 0`` without ``gamma_deg`` for the analytic start from rest at gamma*.

Several stages replace ``[vehicle]`` by ``[[stage]]`` tables (the vehicle keys, ``m0`` optional
after the first, plus ``jettison_mass``, ``coast_time`` and ``[[stage.schedule]]`` entries with
``t`` (s after ignition) and any of ``thrust``, ``mass_flow``, ``alpha_deg``, ``eps_deg``).
A stage's ``interpolate = "linear"`` makes its schedule piecewise-linear (default ``"step"``);
``pitch = [[t, deg], ...]`` is a pitch program of ``pitch_angle`` (``"alpha_deg"``, the
default, or ``"eps_deg"``): knots of that angle (see :class:`gravturn.Stage`).

Events (:class:`gravturn.Event`) to locate on every flight of the case are ``[[event]]`` tables
with ``kind`` (required: apogee, altitude, vertical_speed, path_angle) and any of ``value``,
``direction`` (both, rising, falling), ``terminal`` (true/false) and ``name``; errors name them
``event.N.key``::

    [[event]]
    kind = "altitude"
    value = 10000.0
    terminal = true
"""

from __future__ import annotations

import functools
import math
import os
import stat
import tomllib
import warnings
from pathlib import Path
from typing import Any, Iterable

from .errors import MISSING, CaseFileError, InputError
from .model import EVENT_KINDS, Case, Environment, Launch, ScheduleEntry, Stage, Vehicle
from .presets import PRESETS, preset_dict

__all__ = ["load_case", "preset", "case_from_dict", "case_to_dict", "dumps_toml",
           "apply_overrides", "parse_override", "stage_table", "SCHEMA", "preset_names"]

REQUIRED = None
#: Allowed keys of each table with their defaults (``REQUIRED`` marks a key that must be given).
SCHEMA: dict[str, dict[str, Any]] = {
    "environment": {"g": 9.81, "rho0": 1.225, "scale_height": 2.6e4},
    "vehicle": {"m0": REQUIRED, "thrust": REQUIRED, "mass_flow": REQUIRED,
                "propellant_mass": REQUIRED, "area": REQUIRED, "cd": 0.0, "cl": 0.0,
                "alpha_deg": 0.0, "eps_deg": 0.0},
    "launch": {"t0": 0.0, "x0": 0.0, "z0": 0.0, "speed": None, "gamma_deg": None,
               "u0": None, "w0": None, "rail_length": None, "rail_release_speed": None,
               "kick_time": None, "kick_speed": None, "kick_deg": None},
}
#: Keys of a ``[[stage]]`` table: the vehicle's plus staging ones (``m0`` may be omitted after
#: the first stage: it is the previous stage's burn-out mass less its jettisoned mass).
#: A stage's own coast aerodynamics (None: the stage vehicle's; see gravturn.Stage).
COAST_KEYS = ("coast_area", "coast_cd", "coast_cl", "coast_alpha_deg")
STAGE_KEYS: dict[str, Any] = dict(SCHEMA["vehicle"], jettison_mass=0.0, coast_time=0.0,
                                  coast_area=None, coast_cd=None, coast_cl=None,
                                  coast_alpha_deg=None, schedule=None, interpolate="step",
                                  pitch=None, pitch_angle="alpha_deg")
SCHEDULE_KEYS = ("t", "thrust", "mass_flow", "alpha_deg", "eps_deg")
#: Keys of an ``[[event]]`` table (the fields of :class:`gravturn.Event`; ``kind`` required).
EVENT_KEYS = ("kind", "value", "direction", "terminal", "name")
_TOP_LEVEL = {"name", "stage", "event"}
#: Largest case file read, bytes (a case file is a few hundred bytes; ``/dev/zero`` or a
#: mistaken multi-gigabyte path must not be read until memory runs out).
MAX_CASE_BYTES = 1 << 20


def preset_names() -> tuple[str, ...]:
    """Names of the built-in presets."""
    return tuple(PRESETS)


def _overrides(overrides: Any) -> tuple[str, ...]:
    """``overrides`` as a tuple of strings, or an InputError naming the argument."""
    allowed = "a list or tuple of 'section.key=value' strings (e.g. ['vehicle.cd=0.2'])"
    if isinstance(overrides, (str, bytes, dict)):
        raise InputError("overrides", overrides, allowed)
    try:
        return tuple(overrides)
    except TypeError:  # not iterable (None, a number)
        raise InputError("overrides", overrides, allowed) from None


def preset(name: str, overrides: Iterable[str] = ()) -> Case:
    """A built-in case by name, with optional ``--set`` overrides.

    Parameters
    ----------
    name : str
        One of :func:`preset_names` (see :mod:`gravturn.presets`).
    overrides : sequence of str, optional
        ``section.key=value`` strings, as ``--set`` takes them.

    Returns
    -------
    Case
        The validated case.

    Raises
    ------
    InputError
        For an unknown name, overrides that are not a list of strings, or an invalid value.
    """
    if not isinstance(name, str) or name not in PRESETS:
        raise InputError("preset", name, "one of " + ", ".join(PRESETS))
    overrides = _overrides(overrides)
    d = preset_dict(name)
    return case_from_dict(apply_overrides(d, overrides), source=f"preset {name}")


def load_case(path: str | Path, overrides: Iterable[str] = ()) -> Case:
    """Read a TOML case file, apply ``section.key=value`` overrides, validate, return a Case.

    Parameters
    ----------
    path : str or os.PathLike
        A regular file of UTF-8 TOML text, at most :data:`MAX_CASE_BYTES` (1 MiB).
    overrides : sequence of str, optional
        ``section.key=value`` strings, as ``--set`` takes them.

    Returns
    -------
    Case
        The validated case, named after the file unless it has a ``name``.

    Raises
    ------
    CaseFileError
        A file that is missing, not a regular file (a directory, a device, a pipe), larger than
        the cap, not UTF-8, or not TOML.
    InputError
        A path or overrides of the wrong type, or a case that does not validate.
    """
    if not isinstance(path, (str, os.PathLike)) or isinstance(path, bytes):
        raise InputError("path", path, "a str or os.PathLike path of a TOML case file")
    overrides = _overrides(overrides)
    p = Path(path)
    data = _read_capped(p)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise CaseFileError(str(p), f"not UTF-8 text ({e.reason} at byte {e.start})") from None
    return loads_case(text, overrides, source=str(p))


def _read_capped(p: Path) -> bytes:
    """The bytes of a regular file of at most MAX_CASE_BYTES, or a CaseFileError.

    The file is opened without blocking (a FIFO is refused, not waited on) and checked with
    ``fstat`` on the open descriptor, so that what is read is what was checked.
    """
    try:
        fd = os.open(p, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0))
    except FileNotFoundError:
        raise CaseFileError(str(p), "no such file") from None
    except IsADirectoryError:
        raise CaseFileError(str(p), "is a directory, not a case file") from None
    except (OSError, ValueError) as e:  # ValueError: a NUL byte in the path
        raise CaseFileError(str(p), getattr(e, "strerror", None) or str(e)) from None
    try:
        st = os.fstat(fd)
        if stat.S_ISDIR(st.st_mode):
            raise CaseFileError(str(p), "is a directory, not a case file")
        if not stat.S_ISREG(st.st_mode):
            raise CaseFileError(str(p), "not a regular file (a device, pipe or socket); "
                                "a case file is a regular TOML file")
        if st.st_size > MAX_CASE_BYTES:
            raise CaseFileError(str(p), f"{st.st_size} bytes, larger than the "
                                f"{MAX_CASE_BYTES} bytes a case file may have")
        with os.fdopen(fd, "rb", closefd=False) as f:
            data = f.read(MAX_CASE_BYTES + 1)  # the size may have changed since fstat
    except OSError as e:
        raise CaseFileError(str(p), e.strerror or str(e)) from None
    finally:
        os.close(fd)
    if len(data) > MAX_CASE_BYTES:
        raise CaseFileError(str(p), f"larger than the {MAX_CASE_BYTES} bytes a case file may have")
    return data


def loads_case(text: str, overrides: Iterable[str] = (), *, source: str = "<string>") -> Case:
    """Parse TOML text as a case (see :func:`load_case`).

    Parameters
    ----------
    text : str
        The TOML text, at most :data:`MAX_CASE_BYTES` characters.
    overrides : sequence of str, optional
        ``section.key=value`` strings, as ``--set`` takes them.
    source : str, optional
        Where the text came from, for messages and the default name.

    Returns
    -------
    Case
        The validated case.

    Raises
    ------
    CaseFileError
        Text that is not TOML (including nesting deeper than the parser can follow and integers
        of more than 4300 digits).
    InputError
        Arguments of the wrong type, or a case that does not validate.
    """
    if not isinstance(text, str):
        raise InputError("text", text if text is None else type(text).__name__,
                         "a str of TOML text (use load_case for a path)")
    if not isinstance(source, str):
        raise InputError("source", source, "a str naming where the text came from")
    overrides = _overrides(overrides)
    if len(text) > MAX_CASE_BYTES:
        raise CaseFileError(source, f"{len(text)} characters, more than the {MAX_CASE_BYTES} "
                            "a case file may have")
    d = _parse_toml(text, source)
    return case_from_dict(apply_overrides(d, overrides), source=source)


def _parse_toml(text: str, source: str) -> dict[str, Any]:
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise CaseFileError(source, f"invalid TOML: {e}") from None
    except RecursionError:
        raise CaseFileError(source, "invalid case file: arrays or tables nested too deeply "
                            "for the parser (a case file nests at most 3 levels)") from None
    except ValueError as e:  # an integer of more than 4300 digits (int_max_str_digits)
        raise CaseFileError(source, f"invalid TOML value: {str(e).split(':')[0]}") from None




@functools.lru_cache(maxsize=256)
def _polar_of(u0: float, w0: float) -> tuple[float, float | None]:
    """Speed and flight path angle of the launch velocity ``(u0, w0)``: the shortest decimals
    from which :meth:`gravturn.Launch.from_speed` gives back exactly ``(u0, w0)`` (so that a
    case written ``speed = 40.0, gamma_deg = 86.5`` and stored as components, because
    ``hypot(u0, w0)`` is 39.99999999999999, is swept at speed 40 and 86.5 degrees), else
    ``hypot`` and ``atan2``."""
    from .model import Launch
    s0, g0 = math.hypot(u0, w0), math.degrees(math.atan2(w0, u0))
    if s0 == 0.0:
        return 0.0, None
    cands = [(ds + dg, float(f"{s0:.{ds}g}"), float(f"{g0:.{dg}g}"))
             for ds in range(1, 18) for dg in range(1, 18)]
    for _, sc, gc in sorted(cands, key=lambda c: c[0]):
        try:
            la = Launch.from_speed(speed=sc, gamma_deg=gc)
        except InputError:
            continue
        if (la.u0, la.w0) == (u0, w0):
            return sc, gc
    return s0, g0


def launch_form(launch: dict[str, Any], name: str) -> None:
    """Put the launch table in the form of the key ``launch.name`` (in place): speed and
    gamma_deg for those keys, u0 and w0 for these, converting the velocity of the case
    (whatever form the file or :func:`case_to_dict` wrote it in), so that a swept or
    ``--set`` key overrides the case's launch velocity instead of colliding with it."""
    if name in ("speed", "gamma_deg") and ("u0" in launch or "w0" in launch):
        s, g = _polar_of(float(launch.pop("u0", 0.0)), float(launch.pop("w0", 0.0)))
        launch["speed"] = s
        if g is not None:
            launch["gamma_deg"] = g
    elif name in ("u0", "w0") and ("speed" in launch or "gamma_deg" in launch):
        from .model import Launch
        s, g = launch.pop("speed", 0.0), launch.pop("gamma_deg", None)
        u0 = w0 = 0.0
        if g is not None and s > 0.0:
            la = Launch.from_speed(speed=s, gamma_deg=g)
            u0, w0 = la.u0, la.w0
        launch["u0"], launch["w0"] = u0, w0


#: The two forms of the launch velocity (a case gives one of them).
LAUNCH_FORMS = (("speed", "gamma_deg"), ("u0", "w0"))


def check_one_launch_form(keys: Iterable[str], what: str) -> None:
    """Refuse keys of both launch-velocity forms together (which one wins would depend on
    their order): ``launch.speed``/``launch.gamma_deg`` with ``launch.u0``/``launch.w0``."""
    keys = list(keys)
    polar = [k for k in keys if k in ("launch.speed", "launch.gamma_deg")]
    cart = [k for k in keys if k in ("launch.u0", "launch.w0")]
    if polar and cart:
        raise InputError(what, f"{polar[0]} and {cart[0]}",
                         "keys of one launch form: speed and gamma_deg, or u0 and w0")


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
        raise InputError(f"--set {section}.{key}", raw,
                         "a TOML value: a number (1.5, 2e3), true/false or a quoted string") from None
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


def _table(d: dict[str, Any], section: str) -> dict[str, Any]:
    t = d.get(section, {})
    if not isinstance(t, dict):
        raise InputError(section, t, f"a table [{section}]")
    allowed = SCHEMA[section]
    for key in t:
        if key not in allowed:
            raise InputError(f"{section}.{key}", t[key], "one of the keys " + ", ".join(allowed),
                             "unknown key")
    out = {}
    for key, default in allowed.items():
        if key in t:
            out[key] = t[key]
        elif default is REQUIRED and section == "vehicle":
            raise InputError(f"{section}.{key}", MISSING, "a value (required key)")
        elif default is not None:
            out[key] = default
    return out


def case_from_dict(d: dict[str, Any], *, source: str = "<dict>") -> Case:
    """Validate a raw case dict (as read from TOML) and build the Case."""
    if not isinstance(d, dict):
        raise InputError("case", type(d).__name__, "a table of tables")
    for key in d:
        if key not in SCHEMA and key not in _TOP_LEVEL:
            raise InputError(key, d[key], "the tables " + ", ".join(SCHEMA) + ", [[stage]], "
                             "[[event]] and the key name",
                             "unknown table or top-level key")
    name = d.get("name", "")
    if not isinstance(name, str):
        raise InputError("name", name, "a string")
    env = Environment(**_table(d, "environment"))
    launch = _launch(_table(d, "launch"), has_table="launch" in d)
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


def _events(raw: Any) -> tuple:
    """The ``[[event]]`` tables as :class:`gravturn.Event` objects (errors name ``event.N.key``)."""
    from .events import Event
    if not isinstance(raw, list) or not all(isinstance(t, dict) for t in raw):
        raise InputError("event", raw if not isinstance(raw, (list, dict)) else type(raw).__name__,
                         "[[event]] tables with kind and any of value, direction, terminal, name")
    out = []
    for k, t in enumerate(raw):
        label = f"event.{k + 1}"
        for key in t:
            if key not in EVENT_KEYS:
                raise InputError(f"{label}.{key}", t[key], "one of the keys " + ", ".join(EVENT_KEYS),
                                 "unknown key")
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
    if not isinstance(raw, list) or not raw or not all(isinstance(t, dict) for t in raw):
        raise InputError("stage", raw, "one or more [[stage]] tables")
    stages: list[Stage] = []
    for k, t in enumerate(raw):
        label = f"stage.{k + 1}"  # the key syntax of --set and sweeps: stage.2.mass_flow
        for key in t:
            if key not in STAGE_KEYS:
                raise InputError(f"{label}.{key}", t[key], "one of the keys " + ", ".join(STAGE_KEYS),
                                 "unknown key")
        vk = {key: t[key] for key in SCHEMA["vehicle"] if key in t}
        if "m0" not in vk and stages:
            prev = stages[-1]
            vk["m0"] = prev.vehicle.m1 - prev.jettison_mass
        for key, default in SCHEMA["vehicle"].items():
            if key not in vk:
                if default is REQUIRED:
                    raise InputError(f"{label}.{key}", MISSING, "a value (required key)")
                vk[key] = default
        try:
            veh = Vehicle(**vk)
        except InputError as e:
            raise _relabel(e, "vehicle.", f"{label}.") from None
        sched = []
        raw_sched = t.get("schedule") or []
        if not isinstance(raw_sched, list):
            raise InputError(f"{label}.schedule", raw_sched, "a list of [[stage.schedule]] tables")
        for j, entry in enumerate(raw_sched):
            if not isinstance(entry, dict):
                raise InputError(f"{label}.schedule.{j + 1}", entry,
                                 "a table with t and any of thrust, mass_flow, alpha_deg, eps_deg")
            for key in entry:
                if key not in SCHEDULE_KEYS:
                    raise InputError(f"{label}.schedule.{j + 1}.{key}", entry[key],
                                     "one of the keys " + ", ".join(SCHEDULE_KEYS), "unknown key")
            if "t" not in entry:
                raise InputError(f"{label}.schedule.{j + 1}.t", MISSING,
                                 "the time after ignition, s (required)")
            try:
                sched.append(ScheduleEntry(**entry))
            except InputError as e:
                raise _relabel(e, "schedule", f"{label}.schedule.{j + 1}") from None
        if "pitch_angle" in t and "pitch" not in t:
            raise InputError(f"{label}.pitch_angle", t["pitch_angle"],
                             "a pitch_angle only with a pitch table (pitch = [[t, deg], ...])")
        try:
            stages.append(Stage(vehicle=veh, schedule=tuple(sched),
                                interpolate=t.get("interpolate", "step"),
                                pitch=t.get("pitch", ()),
                                pitch_angle=t.get("pitch_angle", "alpha_deg"),
                                jettison_mass=t.get("jettison_mass", 0.0),
                                coast_time=t.get("coast_time", 0.0),
                                **{k: t[k] for k in COAST_KEYS if k in t}))
        except InputError as e:
            raise _relabel(e, "stage.", f"{label}.") from None
    return tuple(stages)


def _relabel(e: InputError, old: str, new: str) -> InputError:
    """``e`` with the field's prefix ``old`` replaced by ``new`` (the stage's index)."""
    field_ = new + e.field[len(old):] if e.field.startswith(old) else f"{new}: {e.field}"
    return InputError(field_, e.value, e.allowed, e.reason)


def _launch(t: dict[str, Any], has_table: bool = True) -> Launch:
    has_polar = "speed" in t or "gamma_deg" in t
    has_comp = "u0" in t or "w0" in t
    common = {k: t[k] for k in ("t0", "x0", "z0")}
    common.update({k: t[k] for k in ("rail_length", "rail_release_speed", "kick_time",
                                     "kick_speed", "kick_deg") if k in t})
    if "kick_deg" in t and not has_polar and not has_comp:
        t = dict(t, speed=0.0)
        has_polar = True
    if has_polar and has_comp:
        given = [k for k in ("speed", "gamma_deg", "u0", "w0") if k in t]
        raise InputError("launch." + "/".join(given), [t[k] for k in given],
                         "either speed (and gamma_deg) or u0 and w0, not both")
    if has_comp:
        for k in ("u0", "w0"):
            if k not in t:
                raise InputError(f"launch.{k}", MISSING, "u0 and w0 given together (m/s)")
        return Launch(u0=t["u0"], w0=t["w0"], gamma_deg=None, **common)
    if "speed" not in t and ("rail_length" in t or "rail_release_speed" in t):
        t = dict(t, speed=0.0)
    if "speed" not in t:
        if not has_table:
            raise InputError("launch", MISSING, "a [launch] table with speed and gamma_deg, "
                             "or u0 and w0 (m/s, deg)")
        raise InputError("launch.speed", MISSING, "speed (0 <= speed <= 1e5 m/s) and gamma_deg, "
                         "or u0 and w0", "the launch velocity must be given")
    return Launch.from_speed(speed=t["speed"], gamma_deg=t.get("gamma_deg"), **common)


def _vehicle_dict(v: Vehicle) -> dict[str, Any]:
    return {"m0": v.m0, "thrust": v.thrust, "mass_flow": v.mass_flow,
            "propellant_mass": v.propellant_mass, "area": v.area, "cd": v.cd, "cl": v.cl,
            "alpha_deg": v.alpha_deg, "eps_deg": v.eps_deg}


def case_to_dict(case: Case) -> dict[str, Any]:
    """The raw dict of a case, the inverse of :func:`case_from_dict` (round-trips)."""
    if not isinstance(case, Case):
        raise InputError("case", type(case).__name__, "a gravturn.Case")
    e, v, l = case.environment, case.vehicle, case.launch
    launch: dict[str, Any] = {"t0": l.t0, "x0": l.x0, "z0": l.z0}
    for k in ("rail_length", "rail_release_speed", "kick_time", "kick_speed", "kick_deg"):
        if getattr(l, k) is not None:
            launch[k] = getattr(l, k)
    if l.speed > 0.0:
        polar = Launch.from_speed(speed=l.speed, gamma_deg=l.gamma_deg)
        if (polar.u0, polar.w0) == (l.u0, l.w0):
            launch.update(speed=l.speed, gamma_deg=l.gamma_deg)
        else:
            launch.update(u0=l.u0, w0=l.w0)
    else:
        launch["speed"] = 0.0
        if l.gamma_deg is not None and l.kick_deg is None:
            launch["gamma_deg"] = l.gamma_deg
    d: dict[str, Any] = {
        "name": case.name,
        "environment": {"g": e.g, "rho0": e.rho0, "scale_height": e.scale_height},
        "launch": launch,
    }
    st = case.stages
    if len(st) == 1 and not st[0].schedule and not st[0].pitch and not st[0].jettison_mass \
            and not st[0].coast_time and all(getattr(st[0], k) is None for k in COAST_KEYS):
        d["vehicle"] = _vehicle_dict(v)
    else:
        stages = []
        for s_ in st:
            t = _vehicle_dict(s_.vehicle)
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
            stages.append(t)
        d["stage"] = stages
    if case.events:
        d["event"] = [{"kind": e.kind, "value": e.value, "direction": e.direction,
                       "terminal": e.terminal, "name": e.name} for e in case.events]
    return d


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


_TOML_ESCAPES = {"\\": "\\\\", '"': '\\"', "\b": "\\b", "\t": "\\t", "\n": "\\n",
                 "\f": "\\f", "\r": "\\r"}


def _is_control(c: str) -> bool:
    """True for the characters a TOML basic string must escape (U+0000-U+001F, U+007F)."""
    return ord(c) < 0x20 or ord(c) == 0x7F


def dumps_toml(case: Case) -> str:
    """The case as TOML text that :func:`loads_case` reads back to an equal case."""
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
