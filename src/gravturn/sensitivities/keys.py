"""The case keys a sensitivity is taken with respect to, and the chain rule from each to the
quantities of the variational kernel: the analytic derivatives of the packing
(:func:`gravturn.dynamics.pack_arc`) and of the launch state, and the motion of the burn time
and of the launch time.

A key has the syntax of the sweeps (``section.key``, checked by
:func:`gravturn.sweeps.points.check_key`); ``stage.1.<vehicle key>`` names the vehicle key
of the one stage too.  Each differentiable key of a one-stage flight has a
:class:`KeyChain`: the derivatives of the kernel's parameters and initial state
(:data:`INTERNAL`) with respect to it, and those of the burn time ``t1 - t0`` and of ``t0``;
a flight of several arcs (stages, coasts) names its stages' keys ``stage.K.<key>``, checked
and chained arc by arc in :mod:`.stage_keys`.  Derivatives are per unit of the key itself
(per degree for a ``*_deg`` key).

In the air beyond the paper's (:mod:`.stage_keys`' docstring): ``vehicle.exit_area`` moves
the exponential atmosphere's ``pa = exit_area p0`` by ``p0`` and ``environment.p0`` moves it
by the exit area; in the standard atmosphere the exit area is the kernel's ``xa`` and
``vehicle.area`` moves ``kA = area/2`` by 1/2 (no ``rho0``), the launch altitude moves the
state only (the layers are fixed in altitude: no ``z0``), and the keys that air has not are
refused (:func:`~.stage_keys.check_air_key`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Sequence

from ..caseio import case_to_dict, check_one_launch_form
from ..errors import InputError
from ..memo import memo_of
from ..model import Case, cos_sin_deg
from ..sweeps.points import check_key
from .liftoff_keys import liftoff_key
from .stage_keys import canonical, check_air_key

__all__ = ["INTERNAL", "KEY_UNITS", "LAUNCH_UNITS", "KeyChain", "chain_of", "check_wrt",
           "internal_wrt", "key_table"]

#: The quantities of method III's variational kernel, in the kernel's order: its parameters
#: (:func:`gravturn.series.formulations.method_iii`) and its state (initial values).
INTERNAL = ("T", "c", "m0", "kA", "A", "B", "cae", "sae", "g", "ell", "z0", "mu", "R", "om",
            "pa", "xa", "x", "z", "u", "w")

#: The differentiable keys and their units.
KEY_UNITS = {
    "launch.t0": "s", "launch.x0": "m", "launch.z0": "m", "launch.speed": "m/s",
    "launch.gamma_deg": "deg", "launch.u0": "m/s", "launch.w0": "m/s",
    "vehicle.m0": "kg", "vehicle.thrust": "N", "vehicle.mass_flow": "kg/s",
    "vehicle.propellant_mass": "kg", "vehicle.area": "m^2", "vehicle.cd": "1",
    "vehicle.cl": "1", "vehicle.alpha_deg": "deg", "vehicle.eps_deg": "deg",
    "environment.g": "m/s^2", "environment.rho0": "kg/m^3", "environment.scale_height": "m",
    "environment.mu": "m^3/s^2", "environment.radius": "m", "environment.rotation_rate": "rad/s",
    "vehicle.exit_area": "m^2", "environment.p0": "Pa",
}

#: The keys of the launch and the environment: those of a flight of several arcs besides its
#: ``stage.K.<key>`` (:mod:`.stage_keys`).
LAUNCH_UNITS = {k: u for k, u in KEY_UNITS.items() if not k.startswith("vehicle.")}

_DEG = math.pi / 180.0


@dataclass(frozen=True)
class KeyChain:
    """How one case key moves the flight.

    Attributes
    ----------
    key : str
        The key as given.
    unit : str
        Its unit.
    internal : tuple of (str, float)
        ``(name, d(name)/d(key))`` for each quantity of :data:`INTERNAL` it moves.
    burn : float
        ``d(t1 - t0)/d(key)``: the motion of the burn time (propellant_mass / mass_flow).
    start : float
        ``d(t0)/d(key)``: the motion of the launch time (the flight is autonomous in t - t0).
    """

    key: str
    unit: str
    internal: tuple[tuple[str, float], ...]
    burn: float = 0.0
    start: float = 0.0


def key_table(case: Case) -> dict[str, tuple]:
    """``key: (internal, burn, start)`` of every differentiable key of ``case``."""
    v, env, la = case.vehicle, case.environment, case.launch
    ca, sa = cos_sin_deg(v.alpha_deg)
    cae, sae = cos_sin_deg(v.alpha_deg + v.eps_deg)
    A, B = v.cd * ca + v.cl * sa, v.cl * ca - v.cd * sa
    tb, c, V = case.burn_time, v.mass_flow, la.speed or 1.0  # (at rest no speed key)
    attitude = (("cae", -sae * _DEG), ("sae", cae * _DEG))
    us76 = env.us76
    return {
        "launch.t0": ((), 0.0, 1.0),
        "launch.x0": ((("x", 1.0),), 0.0, 0.0),
        # the density's reference moves (the standard's layers do not)
        "launch.z0": ((("z", 1.0),) + (() if us76 else (("z0", 1.0),)), 0.0, 0.0),
        "launch.speed": ((("u", la.u0 / V), ("w", la.w0 / V)), 0.0, 0.0),
        "launch.gamma_deg": ((("u", -la.w0 * _DEG), ("w", la.u0 * _DEG)), 0.0, 0.0),
        "launch.u0": ((("u", 1.0),), 0.0, 0.0),
        "launch.w0": ((("w", 1.0),), 0.0, 0.0),
        "vehicle.m0": ((("m0", 1.0),), 0.0, 0.0),
        "vehicle.thrust": ((("T", 1.0),), 0.0, 0.0),
        "vehicle.mass_flow": ((("c", 1.0),), -tb / c, 0.0),
        "vehicle.propellant_mass": ((), 1.0 / c, 0.0),
        "vehicle.area": ((("kA", 0.5 if us76 else 0.5 * env.rho0),), 0.0, 0.0),
        "vehicle.cd": ((("A", ca), ("B", -sa)), 0.0, 0.0),
        "vehicle.cl": ((("A", sa), ("B", ca)), 0.0, 0.0),
        "vehicle.alpha_deg": ((("A", B * _DEG), ("B", -A * _DEG)) + attitude, 0.0, 0.0),
        "vehicle.eps_deg": (attitude, 0.0, 0.0),
        "environment.g": ((("g", 1.0),), 0.0, 0.0),
        "environment.rho0": ((("kA", 0.5 * v.area),), 0.0, 0.0),
        "environment.scale_height": ((("ell", 1.0),), 0.0, 0.0),
        # the round earth's (gravturn.series.formulations.method_iii_round)
        "environment.mu": ((("mu", 1.0),), 0.0, 0.0),
        "environment.radius": ((("R", 1.0),), 0.0, 0.0),
        "environment.rotation_rate": ((("om", 1.0),), 0.0, 0.0),
        # the thrust lost to ambient pressure (exp.: pa = exit_area p0; us76: xa, 1 per m^2)
        "vehicle.exit_area": ((("xa", 1.0),) if us76 else (("pa", env.p0),), 0.0, 0.0),
        "environment.p0": ((("pa", v.exit_area),), 0.0, 0.0),
    }


def _canonical(key: str, base: dict[str, Any], case: Case) -> str:
    """``key`` checked as a sweep key of the case dict ``base`` (of ``case``), its
    ``stage.1.`` form (a one-stage case written with a stage table) as the ``vehicle.`` key it
    stands for, and as a key of the case's air (:func:`~.stage_keys.check_air_key`)."""
    return check_air_key(_sweep_key(key, base), case, key)


def _sweep_key(key: str, base: dict[str, Any]) -> str:
    """:func:`_canonical` but the air's check."""
    allowed = "a numeric case key this slice differentiates: " + ", ".join(KEY_UNITS)
    section, _, name = key.rpartition(".")
    if section == "stage.1" and f"vehicle.{name}" in KEY_UNITS:
        return f"vehicle.{name}"  # (the one stage: the case is checked to have one)
    try:
        check_key(key, base)
    except InputError:
        raise InputError("wrt", key, allowed) from None
    if key not in KEY_UNITS:
        raise InputError("wrt", key, allowed)
    round_earth = base.get("environment", {}).get("earth") == "round"
    if key in _EARTH_KEYS[not round_earth]:
        raise InputError("wrt", key, "a key of the case's earth: " + (
            "environment.mu, environment.radius, environment.rotation_rate (no g on a round "
            "earth)" if round_earth else "environment.g (mu, radius and rotation_rate are a "
            "round earth's)"))
    return key


#: The earth keys of a flat earth (False) and of a round one (True).
_EARTH_KEYS = {False: ("environment.g",),
               True: ("environment.mu", "environment.radius", "environment.rotation_rate")}


def check_wrt(case: Case, wrt: Any) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """``wrt`` (a key or a sequence of keys) checked: ``(keys as given, their canonical
    names)``, or an InputError naming the first key that is not a differentiable numeric key
    of ``case`` (or a key twice, or the two forms of the launch velocity mixed)."""
    if isinstance(wrt, str):
        wrt = (wrt,)
    if not isinstance(wrt, Sequence) or not wrt or \
            not all(isinstance(k, str) for k in wrt):
        raise InputError("wrt", wrt, 'case keys, e.g. ["vehicle.thrust", "launch.gamma_deg"]')
    keys = tuple(wrt)
    if len(set(keys)) != len(keys):
        raise InputError("wrt", list(keys), "each key once")
    memo = memo_of(case)
    names = memo.get(("wrt", keys))  # (the case dict costs ~50 us: checked once per case)
    if names is None:
        names = memo[("wrt", keys)] = _names(case, keys)
    return keys, names


def _names(case: Case, keys: tuple[str, ...]) -> tuple[str, ...]:
    base = case_to_dict(case)
    if case.single_stage:  # (a rail's, a kick's own keys first: .liftoff_keys)
        names = tuple(liftoff_key(k, case) or _canonical(k, base, case) for k in keys)
    else:  # a flight of several arcs: its stages' keys by number
        names = tuple(liftoff_key(k, case) or canonical(k, base, case, LAUNCH_UNITS)
                      for k in keys)
    if len(set(names)) != len(names):
        raise InputError("wrt", list(keys), "each key once (stage.1.X is vehicle.X)")
    check_one_launch_form(names, "wrt")
    return names


def chain_of(case: Case, keys: Sequence[str], names: Sequence[str]) -> tuple[KeyChain, ...]:
    """The :class:`KeyChain` of each key (``names``: their canonical forms, from
    :func:`check_wrt`)."""
    memo = memo_of(case)
    key = ("chains", tuple(keys), tuple(names))
    chains = memo.get(key)  # (the case's key table is made once per case and keys)
    if chains is None:
        table = key_table(case)
        chains = memo[key] = tuple(KeyChain(k, KEY_UNITS[n], *table[n])
                                   for k, n in zip(keys, names))
    return chains


def internal_wrt(chains: Sequence[KeyChain]) -> tuple[str, ...]:
    """The quantities of :data:`INTERNAL` the keys move, in the kernel's order (one compiled
    kernel per set, whatever the order of the keys)."""
    used = {name for ch in chains for name, _ in ch.internal}
    return tuple(q for q in INTERNAL if q in used)
