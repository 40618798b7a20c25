"""The runner: the arcs of the flight plan folded, one after the other, into a
:class:`~gravturn.trajectory.FlightOutput`; the lift-off phase (rail, vertical rise, start from
rest) is flown at the start of the first burn arcs."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .. import events as ev
from .._reference import MIN_RTOL
from ..dynamics import I_GSTAR, I_M0, I_VARY, mass_of, thrust_loss, with_gamma_star
from ..model import Case, cos_sin_deg
from ..series import continuation as cont
from ..series import liftoff as series_liftoff
from ..trajectory import FlightOutput, PhaseSpan, State, Status
from .arcs import Arc, ArcResult, Integration, run_layers
from .launch import (FromRest, Rail, Regular, Rise, check_rail, launch_warnings, liftoff_of,
                     near_resonance, rail_prm, refuse_varying_liftoff, release_checks,
                     rest_balance, rest_direction, rest_radius, thrust_warning, turned,
                     until_text)
from .pieces import Piece
from .plan import PlannedArc, plan

__all__ = ["fly"]


class _Flight:
    """The state folded over the plan's arcs by :func:`fly` (one flight, never shared)."""

    def __init__(self, case: Case, method: str, tol: float, max_steps: int, user_events: tuple):
        la = case.launch
        self.case, self.method, self.tol, self.user_events = case, method, tol, user_events
        self.how = Integration(method, tol, user_events)
        self.t = la.t0
        self.y = np.array([la.x0, la.z0, la.u0, la.w0], dtype=float)
        self.left, self.steps = max_steps, 0
        self.pieces: list[Piece] = []
        self.phases: list[PhaseSpan] = []
        self.recs: list[tuple[float, str, bool]] = []
        self.stage_burnouts: list[State] = []
        self.figures: list[tuple[str, float]] = []  # the lift-off's figures, in the order found
        self.status: Status | None = None
        self.stop_name = ""
        self.liftoff = liftoff_of(la)
        self.kick_at = la.t0 + la.kick_time if la.kick_time is not None else math.inf
        self.fresh = True  # the next arc starts a new state (the flight, a kick, a release)
        self.burnout: State | None = None
        self.stage = -1  # the stage whose burn is being flown
        self.phase_start: State | None = None
        self.phase_steps0 = 0
        self.warnings: list[str] = []  # the flight's own (a negative acting thrust)

    def state(self, prm: np.ndarray) -> State:
        y = self.y
        return State(float(self.t), float(y[0]), float(y[1]), float(y[2]), float(y[3]),
                     float(mass_of(prm, self.t)))

    def run(self, prm: np.ndarray, t_stop: float, *, code: int | None = None,
            stops: tuple = (), end_at: float | None = None) -> ArcResult:
        """Fly the next arc, from the current state to ``t_stop`` (see :class:`Arc`); in the
        standard atmosphere, one arc per layer crossed (:func:`~.layers.run_layers`): what
        the last one ended with, the steps of all."""
        parts = run_layers(self.how, Arc(prm, self.t, self.y, t_stop, self.left, code, stops,
                                         end_at, self.fresh))
        for arc in parts:
            self._fold(arc)
        return parts[-1] if len(parts) == 1 else dataclasses.replace(
            parts[-1], n_steps=sum(a.n_steps for a in parts))

    def _fold(self, arc: ArcResult) -> None:
        self.fresh = False
        self.pieces.append(arc.piece)
        self.steps += arc.n_steps
        self.left -= arc.n_steps
        self.recs.extend(arc.events)
        self.t, self.y = arc.t, arc.y
        if arc.status is not None:
            self.status, self.stop_name = arc.status, arc.stop_event


def fly(case: Case, method: str, *, tol: float, max_steps: int, t_end: float | None,
        user_events: tuple) -> FlightOutput:
    """Fly the whole flight plan of ``case`` (:func:`gravturn.flight.plan`) to ``t_end`` (or
    the end of the plan) by ``method``: what the flight produced, from which
    :class:`gravturn.Trajectory` makes the rest."""
    f = _Flight(case, method, tol, max_steps, user_events)
    for arc in plan(case, t_end):
        if arc.kind == "burn":
            _fly_burn(f, arc)
        else:
            _fly_coast(f, arc)
        if f.status is not None or arc.cut:
            break
    return _record(f, t_end)


def _fly_burn(f: _Flight, arc: PlannedArc) -> None:
    """A powered arc: the lift-off phase where it is still on, then free flight to its end."""
    if arc.stage != f.stage:  # a new stage: its burn phase starts
        f.stage, f.phase_start, f.phase_steps0 = arc.stage, None, f.steps
    _check_acting_thrust(f, arc, "ignition" if f.t == arc.t_ign else "the arc's start")
    while f.t < arc.t_b and f.status is None:
        if not isinstance(f.liftoff, Regular):
            if arc.prm[I_VARY]:
                refuse_varying_liftoff(f.liftoff, f.case, arc.stage, arc.t_ign, f.t,
                                       arc.engine)
            if isinstance(f.liftoff, FromRest):
                _fly_rest(f, arc)
            else:
                _fly_constrained(f, arc, f.liftoff)
            continue
        if f.phase_start is None:
            f.phase_start = f.state(arc.prm)
        exact = None
        if arc.stage_end and f.method in ("I", "II") and arc.engine.mass_flow > 0.0:
            m0 = float(arc.prm[I_M0])
            exact = 1.0 - arc.m_end / m0 if f.method == "I" else arc.m_end / m0
        f.run(arc.prm, arc.t_b, end_at=exact)
        if f.status is None and f.left <= 0 and f.t < arc.t_b:
            f.status = Status.MAX_STEPS
    _check_acting_thrust(f, arc, "the arc's end")
    if not (arc.stage_end or arc.cut or f.status is not None):
        return
    end_prm = f.pieces[-1].prm
    if f.phase_start is not None:
        f.phases.append(PhaseSpan(arc.phase, "burn", f.method, f.phase_start,
                                  f.state(end_prm), f.steps - f.phase_steps0))
    if arc.stage_end and f.status is None:
        f.burnout = f.state(end_prm)
        f.stage_burnouts.append(f.burnout)


def _check_acting_thrust(f: _Flight, arc: PlannedArc, where: str) -> None:
    """The warning where the thrust acting is negative at an arc's start or end (a stage
    igniting low enough, a flight sinking back: :func:`~.launch.thrust_warning`)."""
    e, z = arc.engine, float(f.y[1])
    f.warnings += thrust_warning(arc.stage + 1, where, f.t, z, e.thrust + e.thrust_rate *
                                 (f.t - arc.t_a) - thrust_loss(arc.prm, z))


def _fly_constrained(f: _Flight, arc: PlannedArc, form: Rail | Rise) -> None:
    """On the launch rail or in the vertical rise, to the release, the kick or the arc's end."""
    la = f.case.launch
    env = f.case.environment
    engine = arc.engine if not arc.engine.exit_area else dataclasses.replace(
        arc.engine, thrust=arc.engine.thrust - arc.engine.exit_area * env.pressure(f.y[1], la.z0))
    check_rail(engine, float(mass_of(arc.prm, f.t)), env.weight_at(la.z0), form.gamma_deg,
               float(math.hypot(f.y[2], f.y[3])))
    rprm = rail_prm(arc.prm, form.gamma_deg, la.x0, la.z0)
    stop_at = arc.t_b
    if isinstance(form, Rail):
        stops = ((form.event, cont.EV_SPEED, form.release_speed, 1.0),) \
            if form.release_speed is not None \
            else ((form.event, cont.EV_RAIL_DISTANCE, form.length, 1.0),)
    elif form.kick_speed is not None:
        stops = ((form.event, cont.EV_SPEED, form.kick_speed, 1.0),)
    else:
        stops = ()
        stop_at = min(stop_at, f.kick_at)
    res = f.run(rprm, stop_at, stops=stops, code=cont.RAIL)
    if f.status is not None or not (res.stop_event or (isinstance(form, Rise)
                                                       and f.t >= f.kick_at)):
        return
    # a terminal event reached at the very end of the constrained phase (its root within
    # rounding of the stop's, which won the tie; its recorded twin is recorded there) ends the
    # flight there, before the release or the kick, as where its root sorts first
    y_rise = f.y
    for e in release_checks(f.user_events, form):
        if ev.holds(e, y_rise) and ev.jump((e,), f.pieces[0].y_a, y_rise):
            f.recs.append((f.t, e.name, True))
            f.status, f.stop_name = Status.EVENT, e.name
            return
    # released: the constrained phase ends here, free flight starts
    f.phases.append(PhaseSpan(form.label, form.mode, f.method, _launch_state(f),
                              f.state(arc.prm), f.steps))
    if isinstance(form, Rise):
        f.y = turned(f.y, 90.0 - form.kick_deg)
    f.recs.append((f.t, form.event, False))
    f.figures.append((form.event.replace(" ", "_").replace("-", "_") + "_time", f.t))
    f.liftoff = Regular()
    f.phase_start = f.state(arc.prm)
    f.phase_steps0 = f.steps
    f.fresh = True
    # an event crossed by the instantaneous turn of the kick is at the kick
    for e in ev.jump(f.user_events, y_rise, f.y):
        f.recs.append((f.t, e.name, e.terminal))
        if e.terminal:
            f.status, f.stop_name = Status.EVENT, e.name
            break


def _fly_rest(f: _Flight, arc: PlannedArc) -> None:
    """The analytic start from rest along gamma*: one series segment, then free flight."""
    e, start = arc.engine, f.state(arc.prm)
    rprm = with_gamma_star(arc.prm, rest_direction(f.case, e.thrust, e.alpha_deg, e.eps_deg))
    acting, g_eff = rest_balance(f.case, e.thrust)
    gs = series_liftoff.gamma_star(acting, float(mass_of(arc.prm, f.t)), g_eff,
                                   *cos_sin_deg(e.alpha_deg + e.eps_deg))
    f.figures.append(("gamma_star_deg", math.degrees(rprm[I_GSTAR])))
    if gs is not None:
        f.figures.append(("lambda", gs[1]))
        f.warnings += near_resonance(gs[1])
    y0 = f.y
    res = f.run(rprm, arc.t_b, code=cont.REST)
    # the radius of the series from rest, estimated at a high order (the step's own order
    # gives a rough value): ~102 s for the paper's vehicle
    f.figures.append(("rest_radius_s", rest_radius(rprm, y0)))
    f.phases.append(PhaseSpan("lift-off from rest", "rest", "series", start, f.state(arc.prm),
                              res.n_steps))
    f.phase_steps0 = f.steps
    f.liftoff = Regular()


def _fly_coast(f: _Flight, arc: PlannedArc) -> None:
    start = f.state(arc.prm)
    res = f.run(arc.prm, arc.t_b)
    f.phases.append(PhaseSpan(arc.phase, "coast", "numeric" if f.method == "numeric" else "III",
                              start, f.state(arc.prm), res.n_steps))


def _launch_state(f: _Flight) -> State:
    first = f.pieces[0]
    la = f.case.launch
    y = first.y_a
    return State(float(la.t0), float(y[0]), float(y[1]), float(y[2]), float(y[3]),
                 float(mass_of(first.prm, la.t0)))


def _record(f: _Flight, t_end: float | None) -> FlightOutput:
    """What the flight produced, from the state folded over its arcs."""
    warnings: list[str] = []
    form = f.liftoff
    if isinstance(form, (Rail, Rise)) and f.pieces:
        warnings.append(f"the {form.label} was never left ({until_text(form)} not reached): "
                        f"the flight was constrained to gamma0 until t = {f.t:.6f} s")
        f.phases.insert(0, PhaseSpan(form.label, form.mode, f.method, _launch_state(f),
                                     f.state(f.pieces[-1].prm), f.steps))
    warnings.extend(launch_warnings(f.case.launch))
    warnings.extend(dict.fromkeys(f.warnings))  # (each once)
    if f.method == "numeric" and f.tol < MIN_RTOL:
        warnings.append(f"numeric: DOP853 cannot take rtol = {f.tol:g}; used {MIN_RTOL:g}")
    status = f.status
    if status is None:
        status = Status.CUTOFF if (t_end is not None and f.t < f.case.t_final) \
            else Status.BURNOUT
    f.recs.sort()
    end = State(float(f.t), *(float(v) for v in f.y),
                float(f.pieces[-1].mass(np.array([f.t]))[0]))
    return FlightOutput(
        method=f.method, tol=f.tol, order=8 if f.method == "numeric" else cont.order_for_tol(f.tol),
        status=status, stop_name=f.stop_name, t_start=f.case.launch.t0, end=end,
        n_steps=f.steps, pieces=tuple(f.pieces), phases=tuple(f.phases), events=tuple(f.recs),
        burnout=f.burnout if status is Status.BURNOUT else None,
        stage_burnouts=tuple(f.stage_burnouts), liftoff_figures=tuple(f.figures),
        warnings=tuple(warnings), message="")
