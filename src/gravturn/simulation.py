"""``simulate``: the single-point BVP (launch conditions given), by any method.

``simulate(case, method)`` flies the case's flight plan -- lift-off (a regular start, the
analytic start from rest, a launch rail, or a vertical rise with a pitch-over kick), every stage
with its schedule, coasts -- with method III (Taylor series in t), I (series in tau), II (series
in mu), each continued step by step, or with the numerical reference (scipy DOP853).  The result
is a :class:`gravturn.Trajectory` with a :class:`gravturn.Status`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Iterable

import numpy as np

from . import _checks
from . import events as ev
from .dynamics import I_M0, mass_of, pack
from .errors import InputError, IntegrationError
from .flight import Arc, Integration, Piece, fly, plan, run_arc, run_layers
from .layout import SERIES_CODES
from .methods import METHODS as REGISTRY
from .prepared import lean_hit, lean_run, run_prepared, simulate_recipe
from .model import MAX_SPEED, MAX_STEPS, METHOD_NAMES, MIN_NORMAL, Case
from .series import continuation as cont
from .trajectory import FlightOutput, PhaseSpan, Recipe, State, Status, Trajectory

__all__ = ["simulate", "propagate", "METHODS", "propagate_state", "TOL_RANGE", "MAX_STEPS",
           "flight_plan_arcs", "check_events"]

#: Method names accepted by :func:`simulate`.
METHODS = METHOD_NAMES

#: Accepted tolerances.
TOL_RANGE = (1e-15, 1e-3)
_CODE = SERIES_CODES


def check_tol(tol: Any) -> float:
    """``tol`` as a float in :data:`TOL_RANGE`, or an InputError naming it (Python and numpy
    numbers alike; bools, strings and arrays refused)."""
    return _checks.real("tol", tol, TOL_RANGE[0], TOL_RANGE[1],
                        allowed=f"{TOL_RANGE[0]:g} <= tol <= {TOL_RANGE[1]:g}")


def check_max_steps(max_steps: Any) -> int:
    """``max_steps`` as an int, 1 <= max_steps <= :data:`MAX_STEPS`, or an InputError naming it
    (every API with a step budget)."""
    return _checks.integer("max_steps", max_steps, 1, MAX_STEPS,
                           allowed="an integer, 1 <= max_steps <= 1e9 (the step budget of "
                           "each flight)")


def check_method(method: Any, case: Case | None = None) -> str:
    """``method`` as one of :data:`METHODS`, or an InputError naming it; with ``case``, also
    refused if the method cannot fly that case (methods I and II, whose variables tau and mu
    need a constant flow and thrust, on a stage whose linear schedule varies)."""
    method = _checks.choice("method", method, METHODS)
    if case is not None and case.environment.round and not REGISTRY[method].round_earth:
        able = " or ".join(f'"{m.name}"' for m in REGISTRY.values() if m.round_earth)
        raise InputError("method", method, f'{able} for a case with '
                         'environment.earth = "round"',
                         f"method {method}'s variables are those of the paper's flat earth "
                         "(uniform g)")
    if case is not None and case.layered_air and not REGISTRY[method].layered_air:
        able = " or ".join(f'"{m.name}"' for m in REGISTRY.values() if m.layered_air)
        raise InputError("method", method, f'{able} for a case with environment.atmosphere = '
                         '"us76" or an exit_area',
                         f"method {method}'s variables are made of the paper's exponential "
                         "atmosphere and a constant thrust")
    if case is not None and not REGISTRY[method].varying_schedules:
        for k, st in enumerate(case.stages, 1):
            if st.varies:
                raise InputError("method", method, '"III" or "numeric" for a case with a '
                                 'varying linear schedule',
                                 f'stage.{k}.interpolate = "linear" changes its engine or '
                                 f'attitude continuously, which method {method} (a series in '
                                 f'the mass fraction of a constant engine) does not model')
    return method


def _check_args(case: Any, method: Any, tol: Any, max_steps: Any,
                t_end: Any) -> tuple[str, float, int, float | None]:
    if t_end is None and type(case) is Case and type(tol) is float and type(max_steps) is int \
            and type(method) is str and method in _CODE and TOL_RANGE[0] <= tol <= TOL_RANGE[1] \
            and 1 <= max_steps <= MAX_STEPS \
            and (method == "III" or case.single_stage and not case.environment.round
                 and not case.layered_air):
        return method, tol, max_steps, None  # the common, valid call
    if not isinstance(case, Case):
        raise InputError("case", type(case).__name__, "a gravturn.Case (gt.load_case or gt.preset)")
    method = check_method(method, case)
    tol = check_tol(tol)
    max_steps = check_max_steps(max_steps)
    t0, t_fin = case.launch.t0, case.t_final
    if t_end is not None:
        t_end = _checks.real("t_end", t_end, t0, t_fin, lo_open=True,
                             allowed=f"{t0:.15g} < t_end <= {t_fin:.15g} (s), i.e. within the "
                             "flight plan")
        if t_end == t_fin:
            t_end = None
    return method, tol, max_steps, t_end


def check_events(events: Any) -> tuple:
    """``events`` (one :class:`gravturn.Event` or an iterable of them) as a tuple of events,
    or a one-line InputError naming what is not one (simulate, propagate, sensitivity)."""
    out = _as_events(events)
    for e in out:
        if not isinstance(e, ev.Event):
            raise InputError("events", type(e).__name__, "gravturn.Event objects")
    return out


def _as_events(events: Any) -> tuple:
    """``events`` (one Event or an iterable of them) as a tuple; its items are checked later."""
    if isinstance(events, ev.Event):
        return (events,)
    if isinstance(events, (str, bytes, dict)) or events is None:
        raise InputError("events", type(events).__name__, "an iterable of gravturn.Event objects")
    try:
        return tuple(events)
    except TypeError:
        raise InputError("events", type(events).__name__,
                         "an iterable of gravturn.Event objects") from None


def simulate(case: Case, method: str = "III", *, tol: float = 1e-12, max_steps: int = 100_000,
             t_end: float | None = None, events: Iterable[ev.Event] = (),
             throw: bool = False) -> Trajectory:
    """Trajectory from the launch state of ``case`` to the end of its flight plan.

    Parameters
    ----------
    case : Case
        The vehicle (or stages), environment and launch state (``gt.load_case``, ``gt.preset``).
    method : {"III", "I", "II", "numeric"}
        Series method (paper sections 2.1-2.3), continued step by step, or the numerical
        reference (scipy DOP853).  Coasts use method III (tau and mu need a propellant flow);
        a start from rest uses the analytic series of the lift-off (docs/theory.md,
        "Lift-off from rest").
    tol : float
        Tolerance, relative with floors of 1 m and 1 m/s; the burn-out error is of this size.
    max_steps : int
        Step budget over the whole flight; past it the flight ends with ``Status.MAX_STEPS``.
    t_end : float, optional
        Engine cut-off time (s) before the end of the plan; the flight then ends with
        ``Status.CUTOFF``.
    events : iterable of Event
        Extra events to locate (apogee, altitude, vertical speed, path angle), after those of
        the case (``case.events``, the ``[[event]]`` tables of a case file), recorded in
        ``traj.events``; a terminal one ends the flight.  Ground impact and speed zero are always
        located and end the flight.
    throw : bool
        Raise :class:`IntegrationError` instead of returning a trajectory that did not reach
        its end (ground impact, non-finite value, step collapse, step budget, terminal event).

    Returns
    -------
    Trajectory
    """
    hit = None
    if t_end is None and throw is False and type(events) is tuple and not events \
            and type(case) is Case and not case.events:
        # the repeated common call: the run prepared for these arguments (checked when it was
        # made), one kernel call (None when the flight ends otherwise than at burn-out, the
        # ground or speed zero: the general path below reports it)
        hit = lean_hit(case, method, tol, max_steps)
        if hit is not None:
            traj = run_prepared(case, hit)
            if traj is not None:
                return traj
    method, tol, max_steps, t_end = _check_args(case, method, tol, max_steps, t_end)
    if type(throw) is not bool:
        throw = _checks.flag("throw", throw)
    if type(events) is not tuple:
        events = _as_events(events)
    extra = events
    if case.events:
        events = case.events + events
    traj = None
    if hit is None and t_end is None and not events and method != "numeric":
        # the lean path of the common case: one kernel call of the prepared run (None when the
        # flight ends otherwise than at burn-out, the ground or speed zero)
        run = lean_run(case, method, tol, max_steps)
        if run is not None:
            traj = run_prepared(case, run)
    if traj is None:
        check_events(events)
        out = fly(case, method, tol=tol, max_steps=max_steps, t_end=t_end, user_events=events)
        traj = Trajectory(out, case, simulate_recipe(method, tol, max_steps, t_end, extra))
    if throw and not traj.status.reached_end:
        raise IntegrationError(f"{traj.status.value}: {traj.message}", traj)
    return traj

def propagate_state(case: Case, method: str, t0: float, y0: np.ndarray, t_end: float, *,
                    tol: float, max_steps: int = 100_000, ground: bool = True) -> Trajectory:
    """One arc of the first stage of ``case`` from the physical state ``y0 = (x, z, u, w)`` at
    ``t0`` to ``t_end`` (either direction), with the stage's constant parameters.

    The building block of the descending solutions of the two-point problem (backwards from
    burn-out, ``ground=False``).  Arguments are assumed valid.
    """
    prm = pack(case)
    exact = None
    if t_end == case.t1 and method in ("I", "II"):
        exact = case.tau1 if method == "I" else case.mu1
    arc = run_arc(Integration(method, tol, ground=ground),
                  Arc(prm, float(t0), np.asarray(y0, float), float(t_end), max_steps,
                      end_at=exact))
    status = arc.status or (Status.BURNOUT if t_end == case.t1 else Status.CUTOFF)
    piece: Piece = arc.piece
    end = State(float(arc.t), *(float(v) for v in arc.y), float(piece.mass(np.array([arc.t]))[0]))
    return Trajectory(FlightOutput(
        method=method, tol=tol, order=8 if method == "numeric" else cont.order_for_tol(tol),
        status=status, stop_name=arc.stop_event, t_start=float(t0), end=end,
        n_steps=arc.n_steps, pieces=(piece,), phases=(), events=tuple(arc.events),
        burnout=end if status is Status.BURNOUT else None,
        stage_burnouts=(end,) if status is Status.BURNOUT else (), liftoff_figures=(),
        warnings=(), message=""), case)


#: Accepted positions of a start state of :func:`propagate`, m.
STATE_X_MAX = 1.0e9
STATE_Z_MAX = 1.0e8


def flight_plan_arcs(case: Case) -> list[tuple]:
    """The arcs of the flight plan of ``case`` in time order (:func:`gravturn.flight.plan`),
    every stage igniting on time: ``(t_a, t_b, prm, phase, kind, stage_end)`` with the packed
    parameters of the arc, the phase's name (as :func:`simulate` names them), ``"burn"`` or
    ``"coast"``, and whether ``t_b`` is a stage's burn-out.  The lift-off modes (rest, rail,
    kick) are not arcs: :func:`propagate` flies a free gravity turn from any state."""
    return [(a.t_a, a.t_b, a.prm, a.phase, a.kind, a.stage_end) for a in plan(case)]


class _Backward(ev.Event):
    """An event flown backward in time: the kernels see crossings in the order of the
    integration, so its direction is mirrored (a rising crossing in time is a falling one
    along a backward integration)."""

    @property
    def sign(self) -> float:
        return -ev.Event.sign.fget(self)


def _backward(e: ev.Event) -> ev.Event:
    return _Backward(kind=e.kind, value=e.value, direction=e.direction, terminal=e.terminal,
                     name=e.name)


def check_state(state: Any) -> tuple[float, float, float, float]:
    """``state`` as (x, z, u, w) floats of a state in free flight, or an InputError naming it."""
    allowed = ("four finite numbers x, z, u, w (m, m, m/s, m/s) with z >= 0 and a speed "
               "0 < sqrt(u^2 + w^2) <= 1e5 m/s")
    if isinstance(state, (str, bytes, dict)) or state is None:
        raise InputError("state", state if state is None else type(state).__name__, allowed)
    try:
        items = tuple(np.asarray(state, dtype=object).ravel()) if isinstance(state, np.ndarray) \
            else tuple(state)
    except TypeError:
        raise InputError("state", type(state).__name__, allowed) from None
    if len(items) != 4:
        raise InputError("state", f"{len(items)} values", allowed)
    x = _checks.real("state.x", items[0], -STATE_X_MAX, STATE_X_MAX, unit="m")
    z = _checks.real("state.z", items[1], 0.0, STATE_Z_MAX, unit="m, above the ground")
    u = _checks.real("state.u", items[2], -MAX_SPEED, MAX_SPEED, unit="m/s")
    w = _checks.real("state.w", items[3], -MAX_SPEED, MAX_SPEED, unit="m/s")
    for name, c in (("u", u), ("w", w)):
        if c != 0.0 and abs(c) < MIN_NORMAL:
            raise InputError(f"state.{name}", c, f"0 or {MIN_NORMAL:.4g} <= |{name}| (m/s)",
                             "a subnormal component has lost the precision of the direction")
    speed = math.hypot(u, w)
    if speed == 0.0:
        raise InputError("state.u/w", (u, w), "a speed > 0 (m/s)",
                         "the gravity turn is singular at rest: start from rest with simulate "
                         "(launch speed = 0)")
    if speed > MAX_SPEED:
        raise InputError("state.u/w", (u, w), f"a speed <= {MAX_SPEED:g} m/s")
    return x, z, u, w


def propagate(case: Case, t0: float, state: Any, t_end: float, method: str = "III", *,
              tol: float = 1e-12, max_steps: int = 100_000, events: Iterable[ev.Event] = (),
              throw: bool = False) -> Trajectory:
    """Trajectory from any state ``state`` at ``t0`` to ``t_end``, forward or backward in time,
    with the vehicle, stages, schedules and coasts of ``case``.

    The flight plan's arcs are those of :func:`simulate`, every stage igniting on time
    (:func:`flight_plan_arcs`); the mass at ``t0`` follows from it (schedules and jettisons).
    The flight is a free gravity turn from ``state``: the launch of the case (its state, its
    rail, kick or start from rest) is not used.  At a staging time ``t0`` a forward flight
    starts on the next arc (the new stage's mass), a backward one on the arc that ends there.

    Parameters
    ----------
    case : Case
        The vehicle (or stages) and environment (``gt.load_case``, ``gt.preset``).
    t0 : float
        Time of ``state``, s, within the flight plan: ``case.launch.t0 <= t0 <=
        case.t_final``.
    state : sequence of 4 floats
        ``(x, z, u, w)`` at ``t0`` (m, m, m/s, m/s), with ``z >= 0`` and a nonzero speed
        of at most 1e5 m/s.
    t_end : float
        End time, s, within the flight plan and other than ``t0``; before ``t0`` the flight is
        propagated backward.
    method : {"III", "I", "II", "numeric"}
        As in :func:`simulate` (coasts use method III).
    tol : float
        Tolerance, as in :func:`simulate`.
    max_steps : int
        Step budget over the whole propagation.
    events : iterable of Event
        Events to locate, after those of the case (``case.events``).  Directions are in time
        (``"rising"``: the function increases with t) in both directions of propagation; a
        backward terminal event ends the flight at the first crossing met, the latest before
        ``t0``.  Forward, ground impact and speed zero end the flight as in :func:`simulate`;
        backward, only speed zero does (a backward flight may pass below z = 0: add an
        altitude event at 0 to stop there).
    throw : bool
        Raise :class:`IntegrationError` instead of returning a trajectory that did not reach
        ``t_end``.

    Returns
    -------
    Trajectory
        ``t_start`` is ``t0`` and ``end`` the state at ``t_end``; status ``BURNOUT`` for a
        forward flight that passed the last stage's burn-out to the end of the plan (then
        ``burnout`` is that state), else ``CUTOFF`` when ``t_end`` was reached.

    Raises
    ------
    InputError
        For an argument out of range: a state of other than 4 finite numbers, z < 0, speed
        zero, ``t0`` or ``t_end`` outside the flight plan, ``t_end == t0``.
    """
    req = Propagation.checked(case, t0, state, t_end, method, tol=tol, max_steps=max_steps,
                              events=events, throw=throw)
    traj = _propagated(req, _fly_from_state(req), req.recipe)
    if req.throw and not traj.status.reached_end:
        raise IntegrationError(f"{traj.status.value}: {traj.message}", traj)
    return traj


@dataclass(frozen=True)
class Propagation:
    """A propagation from a state as :func:`propagate` checked it, in one place
    (:meth:`checked`): the ``case``, the state ``y0`` (x, z, u, w) at ``t0``, the end ``t_end``
    (before ``t0``: backward), how its arcs are integrated (``how``: the method, the tolerance,
    the case's and the caller's events, ground impact forward only), the step budget
    ``max_steps`` of the whole flight, the caller's own events ``extra`` (which the saved case
    holds after its own) and ``throw``."""

    case: Case
    t0: float
    y0: np.ndarray
    t_end: float
    how: Integration
    max_steps: int
    extra: tuple = ()
    throw: bool = False

    @classmethod
    def checked(cls, case: Any, t0: Any, state: Any, t_end: Any, method: Any,
                **options: Any) -> "Propagation":
        """The arguments of :func:`propagate` checked, ``options`` its four keyword options
        (``tol``, ``max_steps``, ``events``, ``throw``, all given), in its order (the case, the
        method, the tolerance, the budget, ``throw``, the times and the state, the events), or
        an InputError naming the first refused; the caller's events are mirrored for a
        backward flight (which may pass below the ground)."""
        tol, max_steps, events, throw = (options[k] for k in ("tol", "max_steps", "events",
                                                               "throw"))
        if not isinstance(case, Case):
            raise InputError("case", type(case).__name__,
                             "a gravturn.Case (gt.load_case or gt.preset)")
        method = check_method(method, case)
        tol = check_tol(tol)
        max_steps = check_max_steps(max_steps)
        throw = _checks.flag("throw", throw)
        ta, tf = case.launch.t0, case.t_final
        plan_ = f"within the flight plan, {ta:.15g} <= t <= {tf:.15g} (s)"
        t0 = _checks.real("t0", t0, ta, tf, allowed=f"a time {plan_}")
        y0 = np.array(check_state(state), dtype=float)
        t_end = _checks.real("t_end", t_end, ta, tf, allowed=f"a time {plan_}, other than t0")
        if t_end == t0:
            raise InputError("t_end", t_end, f"a time {plan_}, other than t0 = {t0:.15g} s")
        extra = check_events(events)
        user, forward = case.events + extra, t_end > t0
        how = Integration(method, tol, user if forward else tuple(_backward(e) for e in user),
                          ground=forward)
        return cls(case, t0, y0, t_end, how, max_steps, extra, throw)

    @property
    def forward(self) -> bool:
        """The propagation runs forward in time."""
        return self.t_end > self.t0

    @property
    def recipe(self) -> Recipe:
        """The call, as the trajectory's saved document records it."""
        return Recipe("gravturn.propagate", (
            ("t0", self.t0), ("state", tuple(self.y0.tolist())), ("t_end", self.t_end),
            ("method", self.how.method), ("tol", self.how.tol), ("max_steps", self.max_steps)),
            self.extra)


@dataclass
class _Leg:
    """What a propagation from a state flew (:func:`_fly_from_state`)."""

    t: float
    y: np.ndarray
    pieces: list
    phases: list[PhaseSpan]
    recs: list
    burnouts: list
    steps: int = 0
    status: Status | None = None
    stop_name: str = ""
    last_burnout: float = math.nan  # the plan's last burn-out time (s)


def _fly_from_state(req: Propagation) -> _Leg:
    """The arcs of the flight plan from ``t0`` to ``t_end`` (either way), flown from ``y0``."""
    forward, t0, t_end, method = req.forward, req.t0, req.t_end, req.how.method
    arcs = flight_plan_arcs(req.case)
    if forward:
        todo = [a for a in arcs if a[1] > t0 and a[0] < t_end]
    else:
        todo = [a for a in reversed(arcs) if a[0] < t0 and a[1] > t_end]
    leg = _Leg(t0, req.y0, [], [], [], [])
    leg.last_burnout = arcs[-1][1] if arcs[-1][4] == "burn" else arcs[-2][1]
    for k, (a_t, b_t, prm, name, kind, stage_end) in enumerate(todo):
        stop_at = min(b_t, t_end) if forward else max(a_t, t_end)
        exact = None
        if forward and stop_at == b_t and stage_end and method in ("I", "II"):
            m_b = float(mass_of(prm, b_t))
            exact = 1.0 - m_b / float(prm[I_M0]) if method == "I" else m_b / float(prm[I_M0])
        start = State(float(leg.t), *(float(v) for v in leg.y), float(mass_of(prm, leg.t)))
        parts = run_layers(req.how, Arc(prm, leg.t, leg.y, stop_at, req.max_steps - leg.steps,
                                        end_at=exact, fresh=k == 0))
        for arc in parts:  # (one per layer of the standard atmosphere crossed)
            leg.pieces.append(arc.piece)
            leg.steps += arc.n_steps
            leg.recs.extend(arc.events)
        leg.t, leg.y = arc.t, arc.y
        end = State(float(leg.t), *(float(v) for v in leg.y), float(mass_of(prm, leg.t)))
        _add_phase(leg.phases, name, kind, method, start, end, sum(a.n_steps for a in parts))
        if arc.status is not None:
            leg.status, leg.stop_name = arc.status, arc.stop_event
            break
        if req.max_steps - leg.steps <= 0 and leg.t != stop_at:
            leg.status = Status.MAX_STEPS
            break
        if forward and stage_end and leg.t == b_t:
            leg.burnouts.append(end)
    if not forward:
        leg.pieces.reverse()
    leg.recs.sort()
    return leg


def _add_phase(phases: list, name: str, kind: str, method: str, start: State, end: State,
               n: int) -> None:
    """Extend the last phase if it has this name (an arc of the same phase), else add one."""
    if phases and phases[-1].name == name:
        p0 = phases.pop()
        phases.append(PhaseSpan(name, kind, p0.method, p0.start, end, p0.steps + n))
    else:
        phases.append(PhaseSpan(name, kind, "III" if kind == "coast" and method != "numeric"
                                else method, start, end, n))


def _propagated(req: Propagation, leg: _Leg, recipe: Recipe) -> Trajectory:
    """The trajectory of a propagation (:func:`propagate`) from what it flew."""
    forward, t0, method, tol = req.forward, req.t0, req.how.method, req.how.tol
    t, y = leg.t, leg.y
    end = State(float(t), *(float(v) for v in y),
                float(leg.pieces[-1 if forward else 0].mass(np.array([t]))[0]))
    status, burnout, message = leg.status, None, ""
    if status is None:
        if forward and req.t_end == req.case.t_final and leg.burnouts \
                and leg.burnouts[-1].t == leg.last_burnout:
            status, burnout = Status.BURNOUT, leg.burnouts[-1]
        else:
            status = Status.CUTOFF
        way = "forward" if forward else "backward"
        message = f"reached t_end = {t:.6f} s {way} from t0 = {t0:.6f} s after {leg.steps} steps"
    return Trajectory(FlightOutput(
        method=method, tol=tol, order=8 if method == "numeric" else cont.order_for_tol(tol),
        status=status, stop_name=leg.stop_name, t_start=t0, end=end, n_steps=leg.steps,
        pieces=tuple(leg.pieces), phases=tuple(leg.phases), events=tuple(leg.recs),
        burnout=burnout, stage_burnouts=tuple(leg.burnouts), liftoff_figures=(), warnings=(),
        message=message), req.case, recipe)
