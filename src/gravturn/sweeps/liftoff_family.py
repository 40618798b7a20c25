"""The family (:mod:`.family`) of a one-stage case with a lift-off phase -- the analytic start
from rest (the paper's launch), a launch rail, a vertical rise ended by a pitch-over kick --
as a chain of two arcs for every point (:mod:`.chain`): the lift-off arc, then free flight to
burn-out, with the kernel inputs and the hand-over that :func:`gravturn.flight.fly` gives
that point (the same operations, element by element: the direction gamma* from rest, the
rail's parameters, the kick's turn, the arcs' ends in each method's variable).

The family is a flat earth with the exponential atmosphere and no exit area, methods III, I
and II, and sweeps over vehicle and environment numbers (the launch as the case gives it).
A point whose lift-off would be refused (no direction from rest, a rail the vehicle cannot
climb) or not left before burn-out is not flown here: the caller runs it through
:func:`gravturn.simulate`, for its message.  A start from rest near resonance is flown, with
simulate's warning.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .. import events as ev
from ..dynamics import (I_C, I_DC, I_GCOS, I_GSIN, I_GSTAR, I_M0, I_RCOS, I_RSIN, I_RX, I_RZ,
                        I_T0, Aerodynamics, ArcEngine, pack_arc)
from ..flight.launch import (GAMMA_STAR_TOL_DEG, NEAR_RESONANCE, Rail, Rise, liftoff_of,
                             near_resonance)
from ..layout import EV_RAIL_DISTANCE, EV_SPEED, METHOD_III, RAIL, REST
from ..model import Case, cos_sin_deg
from ..series import continuation as cont
from ..series.liftoff import gamma_star
from .chain import Link, jobs, s_of

__all__ = ["fits", "LiftoffFlights", "liftoff_links"]


def fits(case: Case) -> bool:
    """Whether the chain of this module flies ``case``'s points: one stage without schedule or
    coast, a lift-off phase (from rest, a rail, a vertical rise), a flat earth, the
    exponential atmosphere, no exit area, no events of its own."""
    st = case.stages
    return (len(st) == 1 and not st[0].schedule and not st[0].pitch and st[0].coast_time == 0.0
            and case.launch.mode in ("rest", "rail", "kick") and not case.environment.round
            and not case.layered_air and not case.events)


class LiftoffFlights(NamedTuple):
    """The chain of the points flown (``rows``) and which of the points asked for they are."""

    links: list[Link]
    rows: np.ndarray   # the points (of those asked for) the chain flies
    y0: np.ndarray     # (k, 4) their launch states
    warnings: dict     # row (of those flown) -> the flight's warnings (simulate's), if any


def _free_prm(case: Case, v: dict, e: dict, k: int) -> np.ndarray:
    """The stage's packed parameters, one row a point, as the flight plan packs them
    (:func:`gravturn.flight.plan.stage_arcs`: ignition at ``launch.t0``)."""
    la = case.launch
    prm = pack_arc(_Env(e["g"], e["rho0"], e["scale_height"]),
                   ArcEngine(v["thrust"], v["mass_flow"], v["alpha_deg"], v["eps_deg"]),
                   Aerodynamics(v["area"], v["cd"], v["cl"]),
                   m_start=v["m0"], t_start=la.t0 + 0.0, x_ref=la.x0, z_ref=la.z0)
    return np.broadcast_to(prm, (k, prm.shape[-1])).copy() if prm.ndim == 1 else prm


class _Env(NamedTuple):
    """The flat earth's exponential atmosphere, one value or one per point."""

    g: object
    rho0: object
    scale_height: object
    round: bool = False
    us76: bool = False


def _table(code: int, prm: np.ndarray, stop: tuple | None) -> np.ndarray:
    """The arc's events (the ground, the speed's zero, the arc's own stop) linearised for
    ``code``, one table a point (:func:`gravturn.flight.arcs.run_arc`'s)."""
    _, _, table = ev.build((), series=True)
    if stop is not None:
        table = np.vstack([table, [stop[0], stop[1], stop[2], 1.0]])
    if code >= METHOD_III:  # physical variables: the forms read only the rail's slots
        one = cont.linearize_events(table, code, prm[0])
        return np.broadcast_to(one, (prm.shape[0],) + one.shape).copy()
    return np.array([cont.linearize_events(table, code, p) for p in prm])


def _cos_sin(v: dict, k: int) -> tuple[list, list]:
    """``cos_sin_deg(alpha + eps)`` of every point, as Python floats (the trigonometry once a
    distinct angle)."""
    ae = np.broadcast_to(np.asarray(v["alpha_deg"], dtype=float) +
                         np.asarray(v["eps_deg"], dtype=float), (k,))
    angles, where = np.unique(ae, return_inverse=True)
    cs = np.array([cos_sin_deg(a) for a in angles.tolist()]).reshape(-1, 2)[where.ravel()]
    return cs[:, 0].tolist(), cs[:, 1].tolist()


def _rest(case: Case, v: dict, e: dict, prm: np.ndarray) -> tuple:
    """The start from rest's parameters (gamma* of each point,
    :func:`gravturn.flight.launch.rest_direction` and
    :func:`gravturn.dynamics.with_gamma_star`), the points it flies (not where gamma* is
    refused) and their warnings (:func:`gravturn.flight.launch.near_resonance`, by point)."""
    k = prm.shape[0]
    rprm = prm.copy()
    ok = np.ones(k, dtype=bool)
    warnings: dict[int, list[str]] = {}
    la = case.launch
    T, M0, G = (np.broadcast_to(np.asarray(x, dtype=float), (k,)).tolist() for x in
                (v["thrust"], v["m0"], e["g"]))
    GS = np.empty((k, 3))
    for i, (t, m0, g, cae, sae) in enumerate(zip(T, M0, G, *_cos_sin(v, k))):
        gs = None if g == 0.0 else gamma_star(t, m0, g, cae, sae)
        if gs is None:
            ok[i] = False
            continue
        gstar, lam, _ = gs
        n = round(lam)
        if n >= 1 and abs(lam - n) < 1e-9 and sae != 0.0 or (  # (resonant: refused)
                la.gamma_deg is not None and
                abs(la.gamma_deg - math.degrees(gstar)) > GAMMA_STAR_TOL_DEG):
            ok[i] = False
            continue
        if n >= 1 and abs(lam - n) < NEAR_RESONANCE:
            warnings[i] = near_resonance(lam)
        c, s = math.cos(gstar), math.sin(gstar)
        if abs(c) < 1e-15:
            c, s = 0.0, math.copysign(1.0, s)
        GS[i] = gstar, c, s
    rprm[ok, I_GSTAR], rprm[ok, I_GCOS], rprm[ok, I_GSIN] = GS[ok].T
    return rprm, ok, warnings


def _climbs(case: Case, v: dict, e: dict, prm: np.ndarray, gamma_deg: float) -> np.ndarray:
    """The points whose vehicle accelerates on the rail (or in the vertical rise) from its
    launch state: :func:`gravturn.flight.launch.check_rail`'s test, the same operations."""
    la = case.launch
    k = prm.shape[0]
    if math.hypot(la.u0, la.w0) != 0.0:
        return np.ones(k, dtype=bool)
    s = la.t0 - prm[:, I_T0]
    m = prm[:, I_M0] - (prm[:, I_C] + 0.5 * prm[:, I_DC] * s) * s
    along = np.broadcast_to(np.asarray(v["thrust"], dtype=float), (k,)) * \
        np.array(_cos_sin(v, k)[0])
    weight = m * np.broadcast_to(np.asarray(e["g"], dtype=float), (k,)) * \
        cos_sin_deg(gamma_deg)[1]
    return along > weight


def liftoff_links(case: Case, v: dict, e: dict, code: int, tol: float,
                  order: int) -> LiftoffFlights:
    """The two links of the points whose vehicle ``v`` and environment ``e`` are given (the
    fields of :func:`.family.family_fields` taken at those points, one value or an array),
    flown by ``code`` at ``tol`` (series ``order``): the lift-off arc, then free flight."""
    la = case.launch
    k = max(np.size(x) for x in (*v.values(), *e.values()))
    prm = _free_prm(case, v, e, k)
    m0, left, c = (np.broadcast_to(np.asarray(v[n], dtype=float), (k,))
                   for n in ("m0", "propellant_mass", "mass_flow"))
    burn = 0.0 + 2.0 * left / (c + np.sqrt(np.maximum(c * c + 2.0 * 0.0 * left, 0.0)))
    t1 = la.t0 + burn  # (the plan's burn-out, Stage.intervals' operations)
    form = liftoff_of(la)
    if isinstance(form, (Rail, Rise)):
        lprm = prm.copy()
        cr, sr = cos_sin_deg(form.gamma_deg)
        lprm[:, I_RCOS], lprm[:, I_RSIN], lprm[:, I_RX], lprm[:, I_RZ] = cr, sr, la.x0, la.z0
        ok = _climbs(case, v, e, prm, form.gamma_deg)
        stop, t_stop = _stop(form), t1
        if isinstance(form, Rise) and form.kick_speed is None:
            kick_at = la.t0 + form.kick_time
            ok &= kick_at < t1  # (a kick after burn-out: the rise is never left)
            t_stop = np.minimum(t1, kick_at)
        lcode = RAIL
        turn = 90.0 - form.kick_deg if isinstance(form, Rise) else None
    else:
        lprm, ok, warned = _rest(case, v, e, prm)
        stop, t_stop, lcode, turn = None, t1, REST, None
    rows = np.flatnonzero(ok)
    position = np.cumsum(ok) - 1  # (a point's row among those flown)
    warnings = {int(position[i]): w for i, w in warned.items()} if lcode == REST else {}
    prm, lprm, t1, t_stop = prm[rows], lprm[rows], t1[rows], np.broadcast_to(t_stop, (k,))[rows]
    m0, m_end = m0[rows], (m0 - c * burn - 0.5 * 0.0 * burn * burn)[rows]  # Stage.mass_at's
    lift = Link(lcode, cont.arc_kernel_address(lcode, order, lprm[0]) if rows.size else 0, 0,
                lprm, _table(lcode, lprm, stop),
                jobs(lcode, lprm, s_of(lcode, t_stop, lprm), tol, order, True), t_stop,
                stop=2 if stop is not None else -1,
                done_goes_on=isinstance(form, Rise) and form.kick_speed is None,
                one_segment=lcode == REST, turn_deg=turn)
    # free flight to burn-out: the end in tau or mu exactly at the stage's burn-out mass, in t
    # at its time (gravturn.flight.runner's end_at)
    s1 = {METHOD_III: None, 1: 1.0 - m_end / m0, 2: m_end / m0}[code]
    if s1 is None:
        s1 = s_of(code, t1, prm)
    free = Link(code, cont.arc_kernel_address(code, order, prm[0]) if rows.size else 0,
                cont.lane_kernel_address(code, order) if rows.size else 0, prm,
                _table(code, prm, None), jobs(code, prm, s1, tol, order, lcode != REST), t1)
    y0 = np.tile([la.x0, la.z0, la.u0, la.w0], (rows.size, 1)).astype(float)
    return LiftoffFlights([lift, free], rows, y0, warnings)


def _stop(form: Rail | Rise) -> tuple | None:
    """The rail's or the rise's own terminal event ``(type, level, direction)``, if any (a
    kick at a time ends the rise at that time instead)."""
    if isinstance(form, Rail):
        return (EV_SPEED, form.release_speed, 1.0) if form.release_speed is not None \
            else (EV_RAIL_DISTANCE, form.length, 1.0)
    return (EV_SPEED, form.kick_speed, 1.0) if form.kick_speed is not None else None
