"""The flight plan of a family of cases on arrays: stages, their coasts and a lift-off phase
flown as one chain of arcs for every point (:mod:`.chain`), with the kernel inputs and the
hand-over between arcs that :func:`gravturn.flight.fly` gives that point (the same
operations, element by element: each stage's packing, burn time and burn-out mass, the
coasts after the jettisons, the direction gamma* from rest, the rail's parameters, the kick's
turn, the arcs' ends in each method's variable).

The family: one stage or several, with step or linear schedules and pitch programs or
without (an arc a schedule's interval, :mod:`.stage_intervals`), each with its coast or
none, a regular start, a start from rest, a launch rail or a vertical rise and kick, either
earth, either atmosphere, nozzle exit areas or none, with the case's events or none; methods
III, I and II (the round earth's and the layered air's: III); sweeps over the numbers of the
vehicle or the stages (``vehicle.thrust``, ``stage.2.cd``, ``stage.1.jettison_mass``,
``stage.1.coast_time``, ...) and of the environment, the launch as the case gives it.  The
points' values are checked on arrays as the case checks them (:mod:`.plan_checks`); a point
whose case would be refused, whose lift-off would be (no direction from rest, a rail the
vehicle cannot climb), that never leaves the rail or the rise, whose thrust acting turns
negative (simulate's warning), that reaches a terminal event of the case's in its lift-off
phase (on the rail, in the rise, at the release or the kick: simulate's rules there) or
whose coasts differ from the case's (a coast time swept to or from zero) is not flown here:
the caller runs it through :func:`gravturn.simulate`, for its message and its events.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .. import events as ev
from ..dynamics import (I_ATM, I_CAE, I_M0, I_RCOS, I_RSIN, I_RX, I_RZ,
                        I_SAE, Aerodynamics, ArcEngine, cos_sin_deg_each, mass_of,
                        pack_arc, thrust_losses, with_gamma_star)
from ..flight.layers import with_switching
from ..flight.launch import (GAMMA_STAR_TOL_DEG, Rail, Rise, liftoff_of,
                             near_resonance, release_checks)
from ..layout import EV_RAIL_DISTANCE, EV_SPEED, METHOD_III, RAIL, REST
from ..model import Case
from ..model.stage import SCHEDULE_QUANTITIES
from ..series import continuation as cont
from ..series.kernels import arc_code
from ..series.liftoff import gamma_star
from .chain import Link, arc_jobs, s_of
from .family import pack_env
from .stage_intervals import intervals_at

__all__ = ["chain_flies", "PlanFlights", "plan_links"]


def chain_flies(case: Case) -> bool:
    """Whether the chain of this module flies ``case``'s points: stages (schedules and pitch
    programs but a lift-off on a varying first interval, which simulate refuses), either
    earth, either atmosphere, exit areas or none, events of the case's or none; a start from
    rest, on a rail, in a vertical rise, or a regular one of several stages or coasts at
    1 m/s or more (a slower one is warned about: simulate's; one stage without a coast from a
    regular start is :mod:`.family`'s, simulate's lean path)."""
    la = case.launch
    if la.mode == "regular" and (case.single_stage or la.speed < 1.0):
        return False  # (simulate's lean path, the family of .family; a warned start)
    first = case.stages[0].intervals()[0][2]
    if la.mode != "regular" and any(first[q + "_rate"] for q in SCHEDULE_QUANTITIES):
        return False  # (a lift-off on a varying interval: simulate refuses it)
    return True


class PlanFlights(NamedTuple):
    """The chain of the points flown (``rows``) and which of the points asked for they are."""

    links: list[Link]
    rows: np.ndarray   # the points (of those asked for) the chain flies
    y0: np.ndarray     # (k, 4) their launch states
    warnings: dict     # row (of those flown) -> the flight's warnings (simulate's), if any


def _weight(case: Case, e: dict, k: int) -> np.ndarray:
    """The weight per unit mass at the launch point of every point,
    ``Environment.weight_at(z0)``: ``g`` on the flat earth, the round earth's own number."""
    env = case.environment
    return _col(env.weight_at(case.launch.z0) if env.round else e["g"], k)


def _col(x, k: int) -> np.ndarray:
    """A field's values at the ``k`` points (a float array)."""
    return np.broadcast_to(np.asarray(x, dtype=float), (k,))


class _Arc(NamedTuple):
    """One arc of the flight plan at every point: a stage's interval or a coast."""

    prm: np.ndarray       # (k, n_params)
    t_a: np.ndarray       # its start, s
    t_b: np.ndarray       # its end, s
    m_end: np.ndarray | None  # a stage's burn-out mass at its last interval's end
    stage: int | None     # the stage of a burn, None for a coast
    thrust: float | np.ndarray  # the thrust and its rate at the start (an exit area's check)
    thrust_rate: float


def _stage_arcs(case: Case, j: int, st: dict, e: dict, t_ign: np.ndarray, k: int):
    """Stage ``j``'s burn: its intervals' arcs ignited at ``t_ign`` (one a point) and the end
    of the burn (:func:`gravturn.flight.plan.stage_arcs`, ``Stage.intervals`` and
    ``Stage.mass_at``: the same operations; the points are accepted ones, whose propellant
    runs out in the case's last interval, :func:`.plan_checks.accepted`)."""
    la = case.launch
    iv = intervals_at(case.stages[j], st, k)
    out = []
    for i, (ta, tb, p, m) in enumerate(zip(iv.starts, iv.ends, iv.params, iv.masses)):
        prm = pack_arc(pack_env(case, e), ArcEngine.of(p, st["exit_area"]),
                       Aerodynamics(st["area"], st["cd"], st["cl"]),
                       m_start=m, t_start=t_ign + ta, x_ref=la.x0, z_ref=la.z0)
        prm = np.broadcast_to(prm, (k, prm.shape[-1])).copy() if prm.ndim == 1 else prm
        last = i == len(iv.starts) - 1
        out.append(_Arc(prm, t_ign + ta, t_ign + tb, iv.m_end if last else None, j,
                        p["thrust"], p["thrust_rate"]))
    return out, out[-1].t_b


def _coast_prm(case: Case, st: dict, e: dict, t: np.ndarray, k: int) -> np.ndarray:
    """The packed parameters of the coast after a stage (from ``t``): its aerodynamics
    (``Stage.coast_aerodynamics``: the ``coast_*`` values, else the vehicle's), no thrust, the
    mass after the jettison (:func:`gravturn.flight.plan.plan`'s)."""
    la = case.launch

    def pick(own, mine):
        return st[own] if st[mine] is None else st[mine]
    prm = pack_arc(pack_env(case, e),
                   ArcEngine(0.0, 0.0, pick("alpha_deg", "coast_alpha_deg"), st["eps_deg"]),
                   Aerodynamics(pick("area", "coast_area"), pick("cd", "coast_cd"),
                                pick("cl", "coast_cl")),
                   m_start=(_col(st["m0"], k) - st["propellant_mass"]) - st["jettison_mass"],
                   t_start=t, x_ref=la.x0, z_ref=la.z0)
    return np.broadcast_to(prm, (k, prm.shape[-1])).copy() if prm.ndim == 1 else prm


def _table(code: int, prm: np.ndarray, table: np.ndarray, stop: tuple | None) -> np.ndarray:
    """The arc's events (``table``: the ground, the speed's zero and the case's events,
    :func:`gravturn.events.build`; then the arc's own stop ``(type, levels, direction)``, a
    level a point; in the standard atmosphere its layer's switching events) linearised for
    ``code``, one table a point (:func:`gravturn.flight.arcs.run_arc`'s and
    :func:`~gravturn.flight.layers.arc_event_table`'s; the switching levels are the start
    layer's, set when the arc is flown).  In physical variables the forms read only the
    levels and the rail's slots: one table a distinct stop level and rail."""
    k = prm.shape[0]
    levels = np.zeros(k) if stop is None else _col(stop[1], k)
    if code >= METHOD_III:
        key = np.column_stack([levels, prm[:, [I_RCOS, I_RSIN, I_RX, I_RZ]]])
        _, first, where = np.unique(key, axis=0, return_index=True, return_inverse=True)
    else:
        first, where = np.arange(k), np.arange(k)
    out = []
    for i in first.tolist():
        t = table if stop is None else np.vstack([table, [stop[0], levels[i], stop[2], 1.0]])
        out.append(cont.linearize_events(with_switching(t, prm[i]), code, prm[i]))
    return np.array(out)[where.ravel()]


def _rest(case: Case, st: dict, e: dict, prm: np.ndarray, gamma_deg) -> tuple:
    """The start from rest's parameters (gamma* of each point,
    :func:`gravturn.flight.launch.rest_direction` and
    :func:`gravturn.dynamics.with_gamma_star`; ``gamma_deg``: each point's launch angle, NaN
    where none is given), the points it flies (not where gamma* is refused) and their warnings
    (:func:`gravturn.flight.launch.near_resonance`, by point)."""
    k = prm.shape[0]
    rprm = prm.copy()
    ok = np.ones(k, dtype=bool)
    warnings: dict[int, list[str]] = {}
    la = case.launch
    thrust = _col(st["thrust"], k).tolist()
    if case.layered_air:  # (rest_balance: the thrust acting at the launch point)
        thrust = (np.asarray(thrust) - thrust_losses(prm, la.z0)).tolist()
    for i, (t, m0, g, cae, sae, given) in enumerate(zip(
            thrust, _col(st["m0"], k).tolist(), _weight(case, e, k).tolist(),
            prm[:, I_CAE].tolist(), prm[:, I_SAE].tolist(), _col(gamma_deg, k).tolist())):
        gs = None if g == 0.0 else gamma_star(t, m0, g, cae, sae)
        if gs is None:
            ok[i] = False
            continue
        gstar, lam, _ = gs
        n = round(lam)
        if n >= 1 and abs(lam - n) < 1e-9 and sae != 0.0 or (  # (resonant: refused)
                given == given and abs(given - math.degrees(gstar)) > GAMMA_STAR_TOL_DEG):
            ok[i] = False
            continue
        if w := near_resonance(lam):
            warnings[i] = w
        rprm[i] = with_gamma_star(prm[i], gstar)
    return rprm, ok, warnings


def _climbs(case: Case, st: dict, e: dict, prm: np.ndarray, launch: dict,
            sin_rail: np.ndarray) -> np.ndarray:
    """The points whose vehicle accelerates on the rail (or in the vertical rise) from its
    launch state (``launch``'s velocity; ``sin_rail``: the sine of each point's rail angle):
    :func:`gravturn.flight.launch.check_rail`'s test, the same operations."""
    la = case.launch
    k = prm.shape[0]
    m = mass_of(prm, la.t0)
    thrust = _col(st["thrust"], k)
    if np.any(st["exit_area"]):  # (the engine's thrust less exit_area p(z) at launch)
        thrust = thrust - st["exit_area"] * case.environment.pressure(la.z0, la.z0)
    along = thrust * prm[:, I_CAE]  # (cos(alpha + eps), packed)
    u0, w0 = _col(launch["u0"], k), _col(launch["w0"], k)
    moving = (u0 != 0.0) | (w0 != 0.0)  # (check_rail's hypot(u0, w0) != 0, exactly)
    return moving | (along > m * _weight(case, e, k) * sin_rail)


def _stop(form: Rail | Rise, launch: dict) -> tuple | None:
    """The rail's or the rise's own terminal event ``(type, levels, direction)`` (a level a
    point, ``launch``'s), if any (a kick at a time ends the rise at that time instead)."""
    if isinstance(form, Rail):
        return (EV_SPEED, launch["rail_release_speed"], 1.0) \
            if form.release_speed is not None else (EV_RAIL_DISTANCE, launch["rail_length"], 1.0)
    return (EV_SPEED, launch["kick_speed"], 1.0) if form.kick_speed is not None else None


class _Liftoff(NamedTuple):
    """The lift-off arc of every point (on the first stage's first arc) before the points it
    does not fly are dropped."""

    code: int
    prm: np.ndarray
    ok: np.ndarray
    stop: tuple | None
    t_stop: np.ndarray
    goes_on: bool
    turn: np.ndarray | None
    warnings: dict


def _liftoff(case: Case, st: dict, e: dict, prm: np.ndarray, t1: np.ndarray,
             launch: dict) -> _Liftoff:
    """The lift-off arc flown from the launch on the first stage's first arc (``prm``, its
    burn-out at ``t1``; ``launch``: each point's launch fields): from rest (one segment along
    gamma*), on the rail or in the vertical rise to the release, the kick speed or the kick
    time (a kick after burn-out: the rise is never left, not flown here)."""
    la = case.launch
    k = prm.shape[0]
    form = liftoff_of(la)
    if not isinstance(form, (Rail, Rise)):
        lprm, ok, warned = _rest(case, st, e, prm, launch["gamma_deg"])
        return _Liftoff(REST, lprm, ok, None, t1, False, None, warned)
    lprm = prm.copy()
    cr, sr = cos_sin_deg_each(_col(launch["gamma_deg"], k))
    lprm[:, I_RCOS], lprm[:, I_RSIN], lprm[:, I_RX], lprm[:, I_RZ] = cr, sr, la.x0, la.z0
    ok = _climbs(case, st, e, prm, launch, sr)
    t_stop, goes_on = t1, False
    if isinstance(form, Rise) and form.kick_speed is None:
        kick_at = la.t0 + _col(launch["kick_time"], k)
        ok &= kick_at < t1  # (a kick after burn-out: the rise is never left)
        t_stop, goes_on = np.minimum(t1, kick_at), True
    turn = 90.0 - _col(launch["kick_deg"], k) if isinstance(form, Rise) else None
    return _Liftoff(RAIL, lprm, ok, _stop(form, launch), t_stop, goes_on, turn, {})


def _link(code: int, prm: np.ndarray, s1: np.ndarray, t_stop: np.ndarray, first: bool,
          series: tuple, stop_event: tuple | None = None, **how) -> Link:
    """The link of an arc of ``code`` (its kernels, events and jobs) to ``s1`` (its time
    ``t_stop``) with the series' ``(tol, order, event table)`` (the table:
    :func:`gravturn.events.build` of the case's events); ``stop_event``: its own terminal
    event ``(type, levels, direction)``, if any (the row after the table's); ``how``: its
    hand-over (:class:`~.chain.Link`)."""
    tol, order, table = series
    # (the lift-off arcs, the rail's and the rest's, have no lanes, nor the standard
    # atmosphere's, whose layers the lanes do not switch)
    lanes = code in (1, 2, 3) and prm[0, I_ATM] != 2.0
    return Link(code, cont.arc_kernel_address(code, order, prm[0]),
                cont.lane_kernel_address(arc_code(code, prm[0]), order) if lanes else 0,
                prm, _table(code, prm, table, stop_event),
                arc_jobs(code, prm, s1, tol, order, first), t_stop,
                stop=-1 if stop_event is None else table.shape[0],
                case_events=table.shape[0] - 2, **how)


def _acting(stages: list[dict], arc: _Arc, rows: np.ndarray, k: int, start: bool,
            end: bool) -> dict:
    """The checks of the thrust acting on a burn arc of a stage with an exit area, at its
    start and its end (:class:`~.chain.Link`'s ``thrust``...; none for a coast or without an
    exit area: the thrust acting is then the thrust)."""
    if arc.stage is None or not np.any(stages[arc.stage]["exit_area"]):
        return {}
    return {"thrust": _col(arc.thrust, k)[rows], "thrust_rate": arc.thrust_rate,
            "t_a": arc.t_a[rows], "check_start": start, "check_end": end}


def plan_links(case: Case, stages: list[dict], e: dict, launch: dict, k: int, code: int,
               tol: float, order: int) -> PlanFlights:
    """The links of the ``k`` points (accepted ones, :func:`.plan_checks.accepted`) whose
    stages ``stages`` (each stage's fields, one value or an array:
    :func:`.plan_checks.plan_fields` at those points), environment ``e`` and
    launch fields ``launch`` (:func:`.plan_checks.launches`) are given, flown by ``code`` at
    ``tol`` (series ``order``): the lift-off arc (if any), then each stage's burn and coast.
    No link where no point is flown."""
    la = case.launch
    if k == 0:
        return PlanFlights([], np.zeros(0, dtype=np.int64), np.zeros((0, 4)), {})
    t_ign = np.full(k, la.t0)
    arcs: list[_Arc] = []
    for j, st in enumerate(stages):
        burns, t_b = _stage_arcs(case, j, st, e, t_ign, k)
        arcs += burns
        t_ign = t_b
        if case.stages[j].coast_time > 0.0:
            t_ign = t_b + st["coast_time"]
            arcs.append(_Arc(_coast_prm(case, st, e, t_b, k), t_b, t_ign, None, None, 0.0, 0.0))
    lift = None if la.mode == "regular" else _liftoff(case, stages[0], e, arcs[0].prm,
                                                      arcs[0].t_b, launch)
    ok = np.ones(k, dtype=bool) if lift is None else lift.ok
    rows = np.flatnonzero(ok)
    if rows.size == 0:
        return PlanFlights([], rows, np.zeros((0, 4)), {})
    links = []
    series = (tol, order, ev.build(case.events, series=True)[2])
    if lift is not None:  # (on the first stage's first arc: the arc's start checked there)
        lprm = lift.prm[rows]
        links.append(_link(lift.code, lprm, s_of(lift.code, _col(lift.t_stop, k)[rows], lprm),
                           _col(lift.t_stop, k)[rows], True, series,
                           stop_event=None if lift.stop is None else
                           (lift.stop[0], _col(lift.stop[1], k)[rows], lift.stop[2]),
                           done_goes_on=lift.goes_on,
                           turn_deg=None if lift.turn is None else lift.turn[rows],
                           release_events=() if lift.code != RAIL else
                           release_checks(case.events, liftoff_of(la)),
                           **_acting(stages, arcs[0], rows, k, start=True, end=False)))
    first = lift is None or lift.code != REST  # (a new state after a release or a kick)
    for j, arc in enumerate(arcs):
        prm, t_b = arc.prm[rows], arc.t_b[rows]
        arc_code = code if arc.stage is not None else METHOD_III  # (coasts fly method III)
        # a stage's end in tau or mu exactly at its burn-out mass, in t at its time
        # (gravturn.flight.runner's end_at)
        s1 = s_of(arc_code, t_b, prm) if arc_code == METHOD_III or arc.m_end is None else \
            (1.0 - arc.m_end[rows] / prm[:, I_M0] if code == 1 else
             arc.m_end[rows] / prm[:, I_M0])
        links.append(_link(arc_code, prm, s1, t_b, first, series,
                           done_goes_on=j < len(arcs) - 1,  # (the next arc at its end)
                           **_acting(stages, arc, rows, k, start=not (j == 0 and links),
                                     end=True)))
        first = False
    position = np.cumsum(ok) - 1  # (a point's row among those flown)
    warnings = {} if lift is None else {int(position[i]): w for i, w in lift.warnings.items()
                                        if ok[i]}
    y0 = np.column_stack([np.full(k, la.x0), np.full(k, la.z0), _col(launch["u0"], k),
                          _col(launch["w0"], k)])[rows]
    return PlanFlights(links, rows, y0, warnings)
