"""The keys of a flight of several arcs (stages, coasts) and the chain rule from each to the
packed quantities of every arc of the flight plan (:func:`gravturn.flight.plan`): the
sensitivities of multi-stage flights, method III.

A key is ``launch.<key>``, ``environment.<key>`` (:data:`~.keys.KEY_UNITS`) or
``stage.K.<key>`` (:data:`STAGE_KEY_UNITS`).  Each stage's mass at ignition is
``m0_1 = stage.1.m0`` and ``m0_{K+1} = m0_K - propellant_mass_K - jettison_mass_K``: a later
stage's ``m0`` follows from the previous stage and is no key of its own (:func:`point_of`
makes the cases of that convention).  An arc's quantities are those of
:func:`gravturn.dynamics.pack_arc`; a burn lasts ``propellant_mass / mass_flow``, a coast
``coast_time`` and flies with the stage's aerodynamics unless its ``coast_*`` values are
given (:meth:`gravturn.Stage.coast_aerodynamics`).

The air beyond the paper's (:mod:`gravturn.model.atmosphere`): in the standard atmosphere
``kA = area/2`` (the layer's density factor is the density itself) and a burn's thrust loses
``xa pb e (1 + a dH)``, ``xa`` the stage's exit area (0 on a coast), ``pb`` the layer's base
pressure (the kernel forms the product, so ``stage.K.exit_area`` moves ``xa`` by 1 in every
layer); in the exponential atmosphere with an exit area the loss is ``pa rho/rho0``, ``pa =
exit_area p0``.  :func:`check_air_key` refuses the keys the case's air has not (``rho0``,
``scale_height`` and ``p0`` in the standard atmosphere; an exit area or ``p0`` where the
stage, or every stage, has no exit area: its kernel has no loss term to carry the
derivative).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from ..caseio import case_from_dict, case_to_dict
from ..errors import InputError
from ..model import Case
from ..sweeps.points import check_key, point_dict
from .schedule_keys import (SCHEDULE_KEY_UNITS, VARYING_PARAMS, aero_chain, interval_chains,
                            loss_chain, schedule_key)

__all__ = ["PARAMS", "STAGE_KEY_UNITS", "ArcChain", "FlightChain", "canonical", "check_air_key",
           "staged_names",
           "flight_chain", "point_of", "unit_of"]

#: The parameters of method III's kernel an arc's chain gives, in the kernel's order, then
#: those of its formulation on an arc of a linear schedule (``VARYING``) besides them.
PARAMS = ("T", "c", "m0", "kA", "A", "B", "cae", "sae", "g", "ell", "z0", "mu", "R",
          "om", "pa", "xa") + VARYING_PARAMS

#: The differentiable keys of a stage (``stage.K.<key>``) and their units.
STAGE_KEY_UNITS = {
    "m0": "kg", "thrust": "N", "mass_flow": "kg/s", "propellant_mass": "kg", "area": "m^2",
    "cd": "1", "cl": "1", "alpha_deg": "deg", "eps_deg": "deg", "jettison_mass": "kg",
    "coast_time": "s", "coast_area": "m^2", "coast_cd": "1", "coast_cl": "1",
    "coast_alpha_deg": "deg", "exit_area": "m^2",
}

_DEG = math.pi / 180.0


@dataclass(frozen=True)
class ArcChain:
    """How the keys move one arc of the plan.

    Attributes
    ----------
    params : ndarray, shape (len(PARAMS), n)
        ``d(PARAMS[i])/d(key j)`` of the arc's packed quantities.
    length : ndarray, shape (n,)
        ``d(arc length)/d(key j)``: the burn time ``propellant_mass / mass_flow``, or the coast
        time.
    """

    params: np.ndarray
    length: np.ndarray


@dataclass(frozen=True)
class FlightChain:
    """How the keys move the flight: the launch state and time, and each arc.

    Attributes
    ----------
    y0 : ndarray, shape (4, n)
        ``d(x, z, u, w at launch)/d(key j)``.
    start : ndarray, shape (n,)
        ``d(launch.t0)/d(key j)``.
    arcs : tuple of ArcChain
        One per arc of :func:`gravturn.flight.plan`, in order.
    """

    y0: np.ndarray
    start: np.ndarray
    arcs: tuple[ArcChain, ...]


def canonical(key: str, base: dict[str, Any], case: Case, launch_units: dict[str, str]) -> str:
    """``key`` checked as a differentiable key of the flight of several arcs ``case`` (its
    case dict ``base``; ``launch_units``: the launch and environment keys and their units), or
    a one-line InputError that says why not."""
    section, _, name = key.rpartition(".")
    n = len(case.stages)
    if section == "vehicle" and name in STAGE_KEY_UNITS:
        raise InputError("wrt", key, f"stage.K.{name} with K = 1..{n} (this case flies {n} "
                         f"stage(s) from [[stage]] tables: name the stage)")
    allowed = ("a numeric key this slice differentiates: " + ", ".join(launch_units) +
               ", stage.K." + ", stage.K.".join(STAGE_KEY_UNITS) + ", stage.K.schedule.N." +
               ", stage.K.schedule.N.".join(SCHEDULE_KEY_UNITS))
    try:
        check_key(key, base)
    except InputError:
        raise InputError("wrt", key, allowed) from None
    if ".schedule." in key:  # (an entry that exists, a key of its table: check_key)
        return schedule_key(key, case)
    if key in launch_units and not key.startswith("vehicle."):
        return check_air_key(key, case, key)
    parts = key.split(".")
    if len(parts) != 3 or parts[0] != "stage" or name not in STAGE_KEY_UNITS:
        raise InputError("wrt", key, allowed)
    k = int(parts[1])
    if name == "m0" and k > 1:
        raise InputError("wrt", key, f"stage.1.m0, stage.{k - 1}.propellant_mass or "
                         f"stage.{k - 1}.jettison_mass (a later stage's m0 is no key of its "
                         f"own: it is m1 - jettison_mass of the stage before)")
    if name == "coast_time" and case.stages[k - 1].coast_time == 0.0:
        raise InputError("wrt", key, f"the coast_time of a stage that coasts (stage {k} has "
                         f"no coast arc, so only a one-sided derivative at coast_time = 0)")
    return check_air_key(f"stage.{k}.{name}", case, key)


def check_air_key(name: str, case: Case, key: str) -> str:
    """The canonical key ``name`` (given as ``key``) if the air of ``case`` has it, else a
    one-line InputError (module docstring): ``environment.rho0`` and ``scale_height`` are
    the exponential atmosphere's, ``environment.p0`` the exponential atmosphere's with an
    exit area, an exit area key that of a stage with an exit area."""
    env = case.environment
    section, _, field = name.rpartition(".")
    if env.us76 and name in ("environment.rho0", "environment.scale_height",
                             "environment.p0"):
        raise InputError("wrt", key, "a key of the standard atmosphere's case: rho0, "
                         "scale_height and p0 are the exponential atmosphere's (us76 fixes "
                         "its density and pressure)")
    if name == "environment.p0" and not any(st.vehicle.exit_area for st in case.stages):
        raise InputError("wrt", key, "environment.p0 in a case with an exit_area (p0 acts "
                         "only through the thrust lost to ambient pressure: none here)")
    if field == "exit_area":
        k = 1 if section == "vehicle" else int(section.split(".")[1])
        if not case.stages[k - 1].vehicle.exit_area:
            where = "this stage" if case.single_stage else f"stage {k}"
            raise InputError("wrt", key, f"the exit_area of a stage with a nozzle exit area "
                             f"({where} has exit_area = 0: its flight has no thrust-loss "
                             f"term whose derivative the kernel carries)")
    return name


def staged_names(names: Sequence[str]) -> tuple[str, ...]:
    """The canonical ``names`` with a one-stage case's ``vehicle.<key>`` written
    ``stage.1.<key>``, as a flight of arcs names its stages' keys."""
    return tuple(f"stage.1.{n[len('vehicle.'):]}" if n.startswith("vehicle.") else n
                 for n in names)


def unit_of(name: str, launch_units: dict[str, str]) -> str:
    """The unit of the canonical key ``name``."""
    if name.startswith("stage."):
        units = SCHEDULE_KEY_UNITS if ".schedule." in name else STAGE_KEY_UNITS
        return units[name.rsplit(".", 1)[1]]
    return launch_units[name]


def point_of(case: Case, keys: Sequence[str], row: Sequence[float]) -> Case:
    """``case`` with ``keys[j] = row[j]`` applied and validated, each later stage's ``m0``
    following from the stage before (:func:`gravturn.sweeps.points.point_case` keeps it as
    written, which a change of ``stage.1.propellant_mass`` makes invalid)."""
    d = case_to_dict(case)
    for t in d.get("stage", [])[1:]:
        t.pop("m0", None)
    return case_from_dict(point_dict(d, keys, row), source=case.name)


class _Seeds:
    """``d(base quantity)/d(key j)`` for every base quantity (a canonical key name): the unit
    vector of its key, zero for the others."""

    def __init__(self, names: Sequence[str]):
        self.n = len(names)
        self._of = {name: np.eye(self.n)[j] for j, name in enumerate(names)}
        self._zero = np.zeros(self.n)

    def __call__(self, name: str) -> np.ndarray:
        return self._of.get(name, self._zero)


def _burn(d: _Seeds, case: Case, k: int, d_m0: np.ndarray) -> tuple[dict, np.ndarray]:
    """The chain of stage ``k``'s burn (its packed quantities, its length)."""
    v, s = case.stages[k].vehicle, f"stage.{k + 1}."
    dq = tuple(d(s + q) for q in ("area", "cd", "cl", "alpha_deg", "eps_deg"))
    q = aero_chain(d, case.environment, (v.area, v.cd, v.cl), (v.alpha_deg, v.eps_deg), dq)
    q.update(T=d(s + "thrust"), c=d(s + "mass_flow"), m0=d_m0,
             **loss_chain(d, case.environment, v.exit_area, s))  # (a coast's: none)
    tb = v.propellant_mass / v.mass_flow
    return q, d(s + "propellant_mass") / v.mass_flow - tb / v.mass_flow * d(s + "mass_flow")


def _coast(d: _Seeds, case: Case, k: int, d_m0: np.ndarray) -> tuple[dict, np.ndarray]:
    """The chain of stage ``k``'s coast: no thrust or flow (their derivatives zero), the mass
    after jettison, the coast's aerodynamics (a ``coast_*`` value, or the stage's own)."""
    st, s = case.stages[k], f"stage.{k + 1}."
    c = st.coast_aerodynamics()
    own = {"area": st.coast_area, "cd": st.coast_cd, "cl": st.coast_cl,
           "alpha_deg": st.coast_alpha_deg}
    dq = tuple(d(s + "coast_" + q) + (d(s + q) if own[q] is None else 0.0)
               for q in ("area", "cd", "cl", "alpha_deg")) + (d(s + "eps_deg"),)
    q = aero_chain(d, case.environment, (c["area"], c["cd"], c["cl"]),
                   (c["alpha_deg"], c["eps_deg"]), dq)
    q["m0"] = d_m0 - d(s + "propellant_mass") - d(s + "jettison_mass")
    return q, d(s + "coast_time")


def flight_chain(case: Case, names: Sequence[str], arcs: Sequence[Any],
                 launch_table: dict[str, tuple]) -> FlightChain:
    """The :class:`FlightChain` of the canonical keys ``names`` (:func:`canonical`) for the
    planned ``arcs`` of ``case`` (:func:`gravturn.flight.plan`: a burn per stage, then its
    coast if any); ``launch_table``: the launch and environment keys' ``(internal, burn,
    start)`` (:func:`gravturn.sensitivities.keys.key_table`)."""
    d = _Seeds(names)
    n = d.n
    y0, start = np.zeros((4, n)), np.zeros(n)
    z_ref = np.zeros(n)
    for j, name in enumerate(names):
        if name.startswith("launch."):
            internal, _, t0 = launch_table[name]
            start[j] = t0
            for q, dq in internal:
                if q == "z0":
                    z_ref[j] += dq
                else:
                    y0["xzuw".index(q), j] += dq
    common = {"g": d("environment.g"), "ell": d("environment.scale_height"), "z0": z_ref,
              "mu": d("environment.mu"), "R": d("environment.radius"),
              "om": d("environment.rotation_rate")}  # (the round earth's: 0 on a flat one)
    m0 = [d("stage.1.m0")]
    for k, st in enumerate(case.stages[:-1]):
        s = f"stage.{k + 1}."
        m0.append(m0[k] - d(s + "propellant_mass") - d(s + "jettison_mass"))
    out, scheduled = [], {}
    for arc in arcs:
        st = case.stages[arc.stage]
        if arc.kind == "burn" and (st.schedule or st.pitch):  # an arc per interval, in order
            q, length = scheduled.setdefault(arc.stage, interval_chains(
                d, case, arc.stage, m0[arc.stage])).pop(0)
        else:
            q, length = (_burn if arc.kind == "burn" else _coast)(d, case, arc.stage,
                                                                 m0[arc.stage])
        q.update(common)
        zero = np.zeros(n)
        out.append(ArcChain(np.array([q.get(p, zero) for p in PARAMS]), length))
    return FlightChain(y0, start, tuple(out))
