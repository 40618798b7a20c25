"""The points of a sweep of :mod:`.plan_family`'s family: the keys it takes, each stage's fields
at every point (a swept key's values, the case's own otherwise, the mass at ignition that
follows from the previous stage) and the checks of the case on arrays -- every field's range
and floor, each vehicle's and each stage's own checks, the masses at ignition that follow
from the previous stages -- so that the points accepted are exactly those the case accepts
(tests/test_sweep_plan.py draws them with hypothesis).
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from ..caseio.build import launch_of
from ..caseio.launch import LIFTOFF_KEYS
from ..errors import InputError
from ..flight.launch import launch_warnings
from ..model import Case
from ..model.case import acting_thrust_negative
from ..model.checks import FLOORS, MAX_BURN_TIME, MIN_BURN_TIME
from ..model.environment import ENV_RANGES
from ..model.launch import LAUNCH_RANGES, velocity_components
from ..model import Stage
from ..model.stage import SCHEDULE_QUANTITIES, STAGE_RANGES
from ..model.vehicle import VEHICLE_RANGES
from .family import in_range
from .points import point_dict
from .stage_intervals import intervals_at

__all__ = ["PLAN_VEHICLE_KEYS", "PLAN_LAUNCH_KEYS", "LAUNCH_FIELDS", "is_plan_key",
           "plan_fields", "launches", "fields_at", "accepted"]

#: The vehicle fields of a stage the family sweeps (the exit area too where the case's is not
#: zero: whether it is zero decides the arc's formulation, one kernel a link).
PLAN_VEHICLE_KEYS = tuple(VEHICLE_RANGES)
#: The launch keys the family sweeps: a regular start's velocity and the lift-off's numbers
#: (not the launch time and position).
PLAN_LAUNCH_KEYS = ("speed", "gamma_deg", "u0", "w0", "rail_length", "rail_release_speed",
                    "kick_time", "kick_speed", "kick_deg")
#: The fields of a Launch each point's chain reads (:func:`launches`).
LAUNCH_FIELDS = ("u0", "w0", "gamma_deg", "rail_length", "rail_release_speed", "kick_time",
                 "kick_speed", "kick_deg")


def is_plan_key(key: str, base: dict[str, Any]) -> bool:
    """Whether ``key`` is one the family sweeps for the case dict ``base``: an environment
    number of the exponential atmosphere, a vehicle number of a ``[vehicle]`` case, a vehicle
    or stage number (``jettison_mass``, ``coast_time``, ``coast_cd``, ...) of a stage but an
    engine quantity its schedule or pitch program gives knots of (the vehicle's value is the
    first knot), a launch velocity or lift-off number (:data:`PLAN_LAUNCH_KEYS`)."""
    section, _, name = key.rpartition(".")
    if section == "environment":
        return name in ENV_RANGES
    if section == "launch":
        return name in PLAN_LAUNCH_KEYS
    if section == "vehicle":
        return "stage" not in base and name in PLAN_VEHICLE_KEYS and (
            name != "exit_area" or bool(base["vehicle"].get("exit_area")))
    if section.startswith("stage.") and section.count(".") == 1:
        table = base["stage"][int(section.split(".")[1]) - 1]
        if name == "exit_area" and not table.get("exit_area"):
            return False  # (a nozzle where the case has none: another formulation)
        pitched = table.get("pitch") and table.get("pitch_angle", "alpha_deg") == name
        if name in SCHEDULE_QUANTITIES and (pitched or any(
                name in e for e in table.get("schedule") or ())):
            return False  # (the first knot of a schedule or pitch program: each point's case)
        return name in PLAN_VEHICLE_KEYS or name in STAGE_RANGES
    return False


def plan_fields(case: Case, base: dict[str, Any], names: Sequence[str],
                values: np.ndarray) -> tuple[list[dict], dict]:
    """Each stage's fields (its vehicle's and its own) and the environment's at every point:
    the column of ``values`` for a swept key, the case's own value otherwise; a later stage's
    mass at ignition, where its table does not give it, the previous stage's burn-out mass
    less its jettisoned mass (``gravturn.case_from_dict``'s, the same operations)."""
    stages = []
    for st in case.stages:
        v = st.vehicle
        d: dict[str, Any] = {k: float(getattr(v, k)) for k in PLAN_VEHICLE_KEYS}
        d.update({k: getattr(st, k) for k in STAGE_RANGES})
        stages.append(d)
    env = {k: float(getattr(case.environment, k)) for k in ENV_RANGES}
    for j, key in enumerate(names):
        section, _, name = key.rpartition(".")
        col = np.asarray(values[:, j], dtype=float)
        if section == "launch":
            continue  # (:func:`launches`)
        if section == "environment":
            env[name] = col
        else:
            stages[0 if section == "vehicle" else int(section.split(".")[1]) - 1][name] = col
    tables = base.get("stage", [{}])
    for j in range(1, len(stages)):
        if "m0" not in tables[j] and f"stage.{j + 1}.m0" not in names:
            prev = stages[j - 1]
            with np.errstate(all="ignore"):  # (inf - inf: a NaN, which the checks refuse)
                stages[j]["m0"] = (prev["m0"] - prev["propellant_mass"]) - prev["jettison_mass"]
    return stages, env


def launches(case: Case, base: dict[str, Any], names: Sequence[str],
             values: np.ndarray) -> tuple[np.ndarray, dict]:
    """Every point's launch, validated as its case validates it
    (:func:`gravturn.caseio.build.launch_of` of the ``[launch]`` table with the point's launch
    keys, once a distinct combination): which points have a valid one of the case's lift-off
    form and no warning of its own (a regular start below 1 m/s: simulate's), and each
    :data:`LAUNCH_FIELDS` field at every point (an array; NaN where the launch has none) or,
    no launch key swept, the case's own."""
    la = case.launch
    n = values.shape[0]
    keys = [j for j, k in enumerate(names) if k.startswith("launch.")]
    if not keys:
        return np.ones(n, dtype=bool), {f: getattr(la, f) for f in LAUNCH_FIELDS}
    lnames = [names[j] for j in keys]
    given = {k for k, v in base.get("launch", {}).items() if v is not None}
    only = LIFTOFF_KEYS + (("gamma_deg",) if la.mode == "rail" and la.speed == 0.0 else ())
    if all(k.split(".")[1] in only and k.split(".")[1] in given for k in lnames):
        return _liftoff_numbers(la, lnames, values[:, keys])
    bits = np.ascontiguousarray(values[:, keys]).view(np.int64)  # (-0.0 apart from 0.0)
    _, first, where = np.unique(bits, axis=0, return_index=True, return_inverse=True)
    table = {"launch": base.get("launch", {})}
    ok, got = np.zeros(first.size, dtype=bool), np.full((first.size, len(LAUNCH_FIELDS)), np.nan)
    for u, i in enumerate(first.tolist()):
        try:
            lu = launch_of(point_dict(table, lnames, values[i, keys]))
        except InputError:
            continue
        ok[u] = lu.mode == la.mode and not launch_warnings(lu)  # (a start nearly at rest)
        got[u] = [np.nan if getattr(lu, f) is None else getattr(lu, f) for f in LAUNCH_FIELDS]
    where = where.ravel()
    return ok[where], {f: got[where, c] for c, f in enumerate(LAUNCH_FIELDS)}


# (The lift-off numbers, caseio.launch.LIFTOFF_KEYS, a launch checks by their ranges alone, the
# case's own form given: the kick's, the rail's, and the release speed against the start
# speed; so is the angle of a rail from rest, against the rail's bounds too.)


def _liftoff_numbers(la, lnames: list[str], cols: np.ndarray) -> tuple[np.ndarray, dict]:
    """:func:`launches` where only lift-off numbers the case's launch gives are swept: their
    ranges on arrays (``gravturn.Launch``'s checks of them, :func:`.family.in_range`), the
    release speed above the start speed; every other field the case's."""
    ok = np.ones(cols.shape[0], dtype=bool)
    fields = {f: getattr(la, f) for f in LAUNCH_FIELDS}
    for j, key in enumerate(lnames):
        name = key.split(".")[1]
        col = np.asarray(cols[:, j], dtype=float)
        ok &= in_range(col, LAUNCH_RANGES[name], None)
        if name == "rail_release_speed":
            ok &= ~(col <= la.speed)
        if name == "gamma_deg":  # (a rail from rest: Launch's 0 < gamma_deg < 180)
            ok &= (col > 0.0) & (col < 180.0)
            fields["u0"], fields["w0"] = _at_rest(col, ok)
        fields[name] = col
    return ok, fields


def _at_rest(gamma_deg: np.ndarray, ok: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The velocity components of a start from rest along each angle ``gamma_deg`` (NaN where
    not ``ok``): ``Launch.from_speed``'s zeros, their signs the direction's (once a distinct
    angle)."""
    u0, w0 = np.full(gamma_deg.shape, np.nan), np.full(gamma_deg.shape, np.nan)
    angles, where = np.unique(gamma_deg[ok], return_inverse=True)
    uw = np.array([velocity_components(0.0, a) for a in angles.tolist()]).reshape(-1, 2)
    u0[ok], w0[ok] = uw[where.ravel(), 0], uw[where.ravel(), 1]
    return u0, w0


def fields_at(stages: list[dict], env: dict, rows: np.ndarray, launch: dict | None = None):
    """The fields of :func:`plan_fields` (and of :func:`launches`, if given) at the points
    ``rows``."""
    def at(d):
        return {k: x[rows] if isinstance(x, np.ndarray) else x for k, x in d.items()}
    out = ([at(st) for st in stages], at(env))
    return out if launch is None else out + (at(launch),)


def _vehicle_ok(st: dict, n: int) -> np.ndarray:
    """:class:`gravturn.Vehicle`'s checks of every point: the fields' ranges and floors, the
    propellant below the mass at ignition, the burn time within its limits."""
    ok = np.ones(n, dtype=bool)
    for name in PLAN_VEHICLE_KEYS:
        ok &= in_range(np.asarray(st[name], dtype=float), VEHICLE_RANGES[name],
                       FLOORS.get(("vehicle", name)))
    with np.errstate(all="ignore"):
        ok &= np.asarray(st["propellant_mass"] < st["m0"])
        burn = np.asarray(st["propellant_mass"] / st["mass_flow"])
        ok &= (burn >= MIN_BURN_TIME) & (burn <= MAX_BURN_TIME)
    return ok


def _stage_ok(stage: Stage, st: dict, n: int) -> np.ndarray:
    """:class:`gravturn.Stage`'s checks of every point: its fields' ranges (a coast's
    aerodynamics where given), the jettisoned mass below the burn-out mass, the propellant
    exhausted after the schedule's and the pitch program's last entries (in the case's last
    interval, :func:`.stage_intervals.intervals_at`) and within the burn-time limit."""
    ok = np.ones(n, dtype=bool)
    for name, rule in STAGE_RANGES.items():
        if st[name] is not None:
            ok &= in_range(np.asarray(st[name], dtype=float), rule, None)
    with np.errstate(all="ignore"):
        ok &= np.asarray(st["jettison_mass"] < st["m0"] - st["propellant_mass"])
        iv = intervals_at(stage, st, n)
        ok &= iv.same & (iv.ends[-1] <= MAX_BURN_TIME)
    return ok


def accepted(stages: list[dict], env: dict, n: int, case: Case) -> np.ndarray:
    """The points (of ``n``) whose stages and environment the case accepts, and whose coasts
    and nozzles are the case's (a coast time or an exit area swept to or from zero changes the
    flight plan or the formulation: not flown here).  ``case`` is the family's."""
    ok = np.ones(n, dtype=bool)
    for name, rule in ENV_RANGES.items():
        ok &= in_range(np.asarray(env[name], dtype=float), rule,
                       FLOORS.get(("environment", name)))
    if case.stages[0].vehicle.exit_area:  # (gravturn.Case: the first stage's thrust acting
        p = case.environment.pressure(case.launch.z0, case.launch.z0)  # at launch >= 0)
        ok &= ~np.asarray(acting_thrust_negative(stages[0]["thrust"], p,
                                                 stages[0]["exit_area"]))
    for j, st in enumerate(stages):
        ok &= _vehicle_ok(st, n) & _stage_ok(case.stages[j], st, n)
        # (a nozzle at every point or at none, as the case's: one formulation)
        ok &= np.asarray(st["exit_area"] != 0.0) == bool(case.stages[j].vehicle.exit_area)
        ok &= np.asarray(st["coast_time"] > 0.0) == (case.stages[j].coast_time > 0.0)
        if j > 0:  # (gravturn.Case: the mass at ignition follows from the previous stage)
            prev = stages[j - 1]
            with np.errstate(all="ignore"):
                avail = (prev["m0"] - prev["propellant_mass"]) - prev["jettison_mass"]
                ok &= ~np.asarray(abs(st["m0"] - avail) > 1e-9 * avail)
    return np.broadcast_to(ok, (n,)).copy()
