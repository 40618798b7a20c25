"""The points of a sweep that differ in vehicle and environment numbers (and the launch
velocity) validated and packed all at once: the case checks and the packing of the kernel
inputs (:func:`gravturn.dynamics.pack_arc`, the job, the event table) written on arrays for
one family of cases -- one stage without schedule, a regular start, a series method, either
earth, either atmosphere, an exit area or none -- so
that a sweep or a Monte Carlo over ``vehicle.thrust``, ``vehicle.cd``,
``environment.scale_height``, ... runs on the batch loop at the cost of a sweep over launch
angles, without a case object per point.

Every accepted point gets the very kernel inputs :func:`gravturn.simulate` of that point
would use (the same operations, element by element; tests/test_sweep_family.py checks bit
equality and that the accepted points are exactly those the case accepts).  A point the
checks reject is left to the caller, which runs it through the case's own validation for its
message.
"""

from __future__ import annotations

from typing import NamedTuple, Sequence

import numpy as np

from .. import events as ev
from ..caseio.build import REFUSED_KEYS
from ..dynamics import Aerodynamics, ArcEngine, pack_arc
from ..flight.layers import start_layers, with_switching
from ..layout import I_LAYER, J_FLOOR, J_S1, METHOD_I, METHOD_II, METHOD_III
from ..model import Case
from ..model.case import acting_thrust_negative
from ..model.atmosphere import layer_index
from ..model.checks import FLOORS, MAX_BURN_TIME, MIN_BURN_TIME
from ..model.launch import velocity_components
from ..model.environment import ENV_RANGES
from ..model.vehicle import VEHICLE_RANGES
from ..series import continuation as cont
from ..series.variables import floors
from .stage_intervals import intervals_at

__all__ = ["FAMILY_RANGES", "is_family_key", "FamilyInputs", "family_fields", "fields_at",
           "in_range", "accepted", "refused_keys", "family_inputs", "PackEnv", "pack_env"]

#: The sections and fields whose values the family packs on arrays, with their ranges.
#: (not the exit area, whose value decides the kernel: thrust against ambient pressure flies
#: the layered atmosphere's; a case's own exit area is packed for every point)
FAMILY_RANGES = {"vehicle": {k: r for k, r in VEHICLE_RANGES.items() if k != "exit_area"},
                 "environment": ENV_RANGES}


def is_family_key(key: str) -> bool:
    """True for a ``section.field`` key of :data:`FAMILY_RANGES`."""
    section, _, name = key.partition(".")
    return name in FAMILY_RANGES.get(section, ())


def family_fields(case: Case, names: Sequence[str], values: np.ndarray) -> dict[str, dict]:
    """The fields of every point, by section: the column of ``values`` for a swept key (a
    float array, one value per point), the case's own value (a float) otherwise."""
    out = {sec: {f: float(getattr(getattr(case, sec), f)) for f in ranges}
           for sec, ranges in FAMILY_RANGES.items()}
    for j, key in enumerate(names):
        if is_family_key(key):
            section, _, name = key.partition(".")
            out[section][name] = np.asarray(values[:, j], dtype=float)
    return out


def fields_at(fields: dict[str, dict], rows: np.ndarray) -> tuple[dict, dict]:
    """The vehicle's and the environment's fields at the points ``rows``: a swept field's
    values there, the case's own value otherwise."""
    return tuple({k: x[rows] if isinstance(x, np.ndarray) else x for k, x in
                  fields[sec].items()} for sec in ("vehicle", "environment"))


def in_range(v, rule, floor) -> np.ndarray:
    """The points whose value passes :func:`gravturn.model.checks.check_field` (finite, in
    the rule's range, at least the floor)."""
    lo, hi, lo_open, hi_open, _ = rule
    ok = np.isfinite(v)
    with np.errstate(invalid="ignore"):
        if lo is not None:
            ok &= (v > lo) if lo_open else (v >= lo)
        if hi is not None:
            ok &= (v < hi) if hi_open else (v <= hi)
        if floor is not None:
            ok &= v >= floor
    return ok


def refused_keys(case: Case, names: Sequence[str]) -> bool:
    """Whether a key of ``names`` is one the environment of ``case`` refuses whatever its
    value (``environment.g`` on a round earth; ``rho0``, ``scale_height`` in the standard
    atmosphere: :func:`gravturn.case_from_dict`): the family does not take such a sweep, so
    that each point's own case says why it is refused."""
    env = case.environment
    refused = {f"environment.{k}" for (field, value), keys in REFUSED_KEYS.items()
               if getattr(env, field) == value for k in keys}
    return any(k in refused for k in names)


def accepted(fields: dict[str, dict], n: int, case: Case) -> np.ndarray:
    """The points (of ``n``) whose vehicle and environment the case accepts: every field's
    range (:data:`FAMILY_RANGES`, :data:`~gravturn.model.checks.FLOORS`), the vehicle's
    own checks (propellant below the mass at ignition, burn time within
    ``MIN_BURN_TIME .. MAX_BURN_TIME``) and, with an exit area, the case's (the thrust
    acting at launch, ``thrust - p(z0) exit_area``, not negative; ``case`` the family's)."""
    ok = np.ones(n, dtype=bool)
    for section, ranges in FAMILY_RANGES.items():
        for name, rule in ranges.items():
            ok &= in_range(np.asarray(fields[section][name], dtype=float), rule,
                            FLOORS.get((section, name)))
    v = fields["vehicle"]
    with np.errstate(all="ignore"):
        ok &= np.asarray(v["propellant_mass"] < v["m0"])
        burn = np.asarray(v["propellant_mass"] / v["mass_flow"])
        ok &= (burn >= MIN_BURN_TIME) & (burn <= MAX_BURN_TIME)
        ae = case.vehicle.exit_area
        if ae:  # (the case's test of the thrust acting at launch, point by point)
            p = case.environment.pressure(case.launch.z0, case.launch.z0)
            ok &= ~np.asarray(acting_thrust_negative(v["thrust"], p, ae))
    return np.broadcast_to(ok, (n,)).copy()


class FamilyInputs(NamedTuple):
    """The batch loop's inputs of the accepted points: one row each."""

    prm: np.ndarray  # (k, N_PARAMS) packed parameters
    job: np.ndarray  # (k, JOB_SIZE) job vectors
    events: np.ndarray  # (k, n_events, EV_COLUMNS) linearised event tables
    t1: np.ndarray  # (k,) burn-out times, s
    m1: np.ndarray  # (k,) burn-out masses, kg


def family_inputs(case: Case, fields: dict[str, dict], rows: np.ndarray, code: int,
                  job: np.ndarray, polar: np.ndarray) -> FamilyInputs:
    """The kernel inputs of the points ``rows`` (accepted ones) of the family of ``case``,
    with the operations of :func:`gravturn.prepared.prepare` (``job``: the case's own job
    vector, the template whose end and floors each point replaces; ``polar``: the points'
    launch speeds and path angles in degrees, two columns, whose vertical speed's sign decides
    the layer of the standard atmosphere a launch exactly on a boundary starts in).  On
    either earth, in either atmosphere, with the case's exit area (the round earth's, the
    standard atmosphere's and the exit area's kernels are method III's)."""
    v, e = fields_at(fields, rows)
    k = rows.size
    la, env = case.launch, case.environment
    prm = pack_arc(pack_env(case, e),
                   ArcEngine(v["thrust"], v["mass_flow"], v["alpha_deg"], v["eps_deg"],
                             exit_area=case.vehicle.exit_area),
                   Aerodynamics(v["area"], v["cd"], v["cl"]),
                   m_start=v["m0"], t_start=la.t0, x_ref=la.x0, z_ref=la.z0)
    if prm.shape != (k, prm.shape[-1]):  # (every field one value: one row for all points)
        prm = np.broadcast_to(prm, (k, prm.shape[-1])).copy()
    m0, left = v["m0"], v["propellant_mass"]
    burn = intervals_at(case.stages[0], v, k).ends[-1]  # (Stage.intervals' exhaustion)
    s1 = {METHOD_III: burn, METHOD_I: left / m0, METHOD_II: (m0 - left) / m0}[code]
    JOB = np.tile(job, (k, 1))
    JOB[:, J_S1] = s1
    JOB[:, J_FLOOR:J_FLOOR + 4] = floors(code, prm)
    table = with_switching(ev.build(case.events, series=True)[2], prm[0])
    t1 = la.t0 + np.broadcast_to(burn, (k,))
    if code == METHOD_III:  # method III's linear forms read no parameter
        one = cont.linearize_events(table, code, prm[0])
        if env.us76:  # (the switching levels of pack_arc's layer, every point's but below)
            cont.set_layer(prm[0].copy(), one, int(prm[0, I_LAYER]))
        EVT = np.broadcast_to(one, (k,) + one.shape).copy()
    else:
        EVT = np.array([cont.linearize_events(table, code, p) for p in prm])
    if env.us76:
        _start_layers(prm, EVT, la, (polar, t1))
    m1 = np.broadcast_to(m0 - left, (k,)).astype(float)
    return FamilyInputs(prm, JOB, EVT, t1, m1)


def _start_layers(prm: np.ndarray, EVT: np.ndarray, la, ends: tuple) -> None:
    """The points whose launch ``la`` starts in another layer of the standard atmosphere than
    pack_arc's (``layer_index(z0)``: the one above a boundary) moved there, parameters and
    events, in place: on a boundary, the launches downwards
    (:func:`gravturn.flight.layers.start_layers`, ``ends = (polar, t1)``: the points'
    launch speeds and angles, and burn-out times)."""
    if layer_index(la.z0, True) == layer_index(la.z0, False):
        return  # (not on a boundary: every point starts in pack_arc's layer)
    polar, t1 = ends
    Y = np.array([(la.x0, la.z0, *velocity_components(float(s), float(g))) for s, g in polar])
    for i, layer in enumerate(start_layers(Y, la.t0, t1).tolist()):
        if layer != int(prm[i, I_LAYER]):
            cont.set_layer(prm[i], EVT[i], layer)


class PackEnv(NamedTuple):
    """The environment fields pack_arc reads: the atmosphere's numbers, one value or one per
    point, and the case's earth and air."""

    g: object
    rho0: object
    scale_height: object
    round: bool
    mu: float
    radius: float
    rotation_rate: float
    us76: bool
    p0: float


def pack_env(case: Case, e: dict) -> PackEnv:
    """The environment of the points whose atmosphere numbers are ``e`` (``g``, ``rho0``,
    ``scale_height``: one value or an array), the rest the case's."""
    env = case.environment
    return PackEnv(e["g"], e["rho0"], e["scale_height"], env.round, env.mu, env.radius,
                   env.rotation_rate, env.us76, env.p0)
