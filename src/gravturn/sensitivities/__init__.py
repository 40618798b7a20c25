"""Derivatives of the flight: :func:`sensitivity`, the first derivatives of the end quantities
of a flight with respect to case keys, carried through the series recurrences themselves (the
variational equations of :mod:`gravturn.engine.variational`, compiled into method III's
kernel), or by the numeric reference (the same equations integrated by DOP853) -- not finite
differences.

The package: :mod:`.keys` (the keys and the chain rule from each to the kernel's quantities),
:mod:`.endpoint` (the augmented flight and the total derivatives of its end),
:mod:`.event_sensitivity` (the same at the flight's events, from its dense output),
:mod:`.reference` (the same by DOP853, ``method="numeric"``),
:mod:`.liftoff_keys` and :mod:`.liftoff_arcs` (the same from a launch rail or a vertical rise
and kick: the constrained phase, its moving end and the saltation into free flight),
:mod:`.rest_arcs` (the same from rest along gamma*: the rest segment's coefficients by jets),
:mod:`.stage_keys` and :mod:`.multiarc` (the same for a flight of several arcs: stages and
coasts), :mod:`.second` and :mod:`.second_arcs` (``order=2``: one stage, several arcs; a
rail or a kick, :mod:`.second_liftoff`; a linear schedule's intervals, :mod:`.second_linear`;
the standard atmosphere's layers and their saltation, :mod:`.second_layers`), :mod:`.orbit_rows` (on a round earth, the rows of the orbit quantities), :mod:`.result` (:class:`SensitivityResult`), :mod:`.covariance`
(:func:`covariance`: linear covariance instead of Monte Carlo).  This slice covers method III
and the numeric reference on the flat or the round, rotating earth in the exponential
atmosphere and the 1976 standard one, with thrust against ambient pressure (an exit area;
the numeric reference a column per key on the arc's formulation, layer by layer,
:mod:`.reference_columns`): the keys ``vehicle.exit_area``, ``stage.K.exit_area`` and
``environment.p0``, :mod:`.stage_keys`), one or more stages -- constant engines, step or
linear schedules, pitch programs (:mod:`.schedule_keys`; the numeric reference's linear ones
by a column per key, :mod:`.reference_columns`) --
with coasts between them (the arcs composed one after the other by the one chain rule of
:mod:`.multiarc`, each arc flown by method III's step loop or by DOP853), a regular start or
(method III) a launch rail or a vertical rise and pitch-over kick (:mod:`.liftoff_arcs`) or
the analytic start from rest along gamma* (:mod:`.rest_arcs`: its series segment
differentiated by jets through its own recurrence), with
the events of the case and the caller located on the augmented flight
(:mod:`.event_sensitivity`: the derivatives at each event, a terminal one ending the flight;
by either method, the numeric reference's located by DOP853 on its augmented flight,
:mod:`.reference_events`; second derivatives by method III with events too, a terminal
event's time moving to second order, and by the numeric reference with events too,
:mod:`.reference_second`).  The numeric reference differentiates a launch rail and a vertical
rise and kick too (:mod:`.reference_liftoff`; to second order, :mod:`.second_liftoff` with
:func:`.reference_second.fly_rail_second`).
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from ..errors import InputError, IntegrationError
from ..layout import I_MU
from ..memo import memo_of
from ..methods import METHODS
from ..model import Case
from ..flight import plan
from ..prepared import prepare, trajectory_of
from ..series import warmup
from ..series.tangents import lean_tangents
from ..simulation import check_method, check_tol, simulate
from ..trajectory import Status
from .endpoint import QUANTITIES, QUANTITY_UNITS, flight_jacobians, tangent_plan
from .event_sensitivity import GROUND_ROW, EventPoint, check_events, event_points, other_end
from .keys import KEY_UNITS, LAUNCH_UNITS, chain_of, check_wrt, internal_wrt, key_table
from .liftoff_arcs import liftoff_jacobian
from .multiarc import arcs_jacobian
from .reference import reference_arcs_jacobian
from .reference_liftoff import reference_liftoff_jacobian
from .reference_second import reference_second_flyer
from .rest_arcs import rest_jacobian
from .second import end_hessian
from .second_arcs import arcs_hessian
from .second_liftoff import liftoff_hessian
from .second_rest import rest_hessian
from .stage_keys import STAGE_KEY_UNITS, flight_chain, staged_names, unit_of
from .orbit_rows import ORBIT_ROWS, with_orbit
from .result import UNITS, SensitivityResult, empty_rows, end_values, quantities_of

__all__ = ["sensitivity", "SensitivityResult", "covariance", "CovarianceResult", "QUANTITIES",
           "QUANTITY_UNITS", "ORBIT_ROWS", "UNITS", "KEY_UNITS", "STAGE_KEY_UNITS",
           "check_case", "quantities_of"]

_STEPS = 100_000  # the step budget (simulate's default)
_SCOPE = ("stages, with or without schedules, from a regular start, a rail, a kick or "
          "rest")


def check_case(case: Any, method: Any) -> str:
    """Refuse, with a one-line InputError, a case or method outside this slice of
    :func:`sensitivity`: method III or the numeric reference, the flat or the round earth,
    stages of constant engines or with schedules and pitch programs (step or linear),
    coasts allowed, a regular start (a positive speed), a launch rail, a vertical rise and
    pitch-over kick or a start from rest; the exponential or the standard
    atmosphere, exit areas allowed.  (Second derivatives on a narrower slice: refused
    otherwise by :func:`sensitivity`.)"""
    if not isinstance(case, Case):
        raise InputError("case", type(case).__name__, "a gravturn.Case (gt.load_case, gt.preset)")
    method = check_method(method)
    if not METHODS[method].sensitivities:
        able = ", ".join(m.name for m in METHODS.values() if m.sensitivities)
        raise InputError("method", method, f"{able} (the methods that differentiate the "
                         f"flight: its variational equations)")
    mode = case.launch.mode
    if mode == "rest" and (case.environment.round or case.layered_air):
        # (the jets run the paper's recurrence from rest; the round earth's and the layered
        # air's, series/rest_round.py, are not differentiated)
        raise InputError("launch", "a start from rest", "a regular start (speed > 0), a rail "
                         "or a kick for sensitivities on a round earth, in the standard "
                         "atmosphere or with an exit area (a start from rest is "
                         "differentiated on the flat earth in the exponential atmosphere "
                         "only)")
    if mode not in ("regular", "rail", "kick", "rest"):
        raise InputError("launch", mode, f"a regular start (speed > 0), a launch rail, a "
                         f"vertical rise and pitch-over kick or a start from rest ({_SCOPE})")
    return method


def sensitivity(case: Case, wrt: str | Sequence[str], *, method: str = "III",
                tol: float = 1e-12, order: int = 1, events: Any = ()) -> SensitivityResult:
    """The end of the flight of ``case`` and the first derivatives of its end quantities
    with respect to the case keys ``wrt``, and the same at every event the flight locates.

    Parameters
    ----------
    case : Case
        Stages (constant engines, step or linear schedules, pitch programs) and coasts, a
        regular start, a rail, a vertical rise and kick (:mod:`.liftoff_arcs`) or rest
        (:mod:`.rest_arcs`, flat), either earth (``environment.mu``, ``radius``,
        ``rotation_rate``), either atmosphere, exit areas; its ``[[event]]`` tables too.
    wrt : str or sequence of str
        Numeric case keys, with the syntax of the sweeps: ``launch.t0``, ``launch.x0``,
        ``launch.z0``, ``launch.speed`` and ``launch.gamma_deg`` (or ``launch.u0`` and
        ``launch.w0``, not both forms), ``environment.g``, ``environment.rho0``,
        ``environment.scale_height``; of a one-stage case ``vehicle.m0``, ``vehicle.thrust``,
        ``vehicle.mass_flow``, ``vehicle.propellant_mass``, ``vehicle.area``, ``vehicle.cd``,
        ``vehicle.cl``, ``vehicle.alpha_deg``, ``vehicle.eps_deg``, ``vehicle.exit_area`` (of
        a vehicle with an exit area), ``environment.p0`` (the exponential atmosphere with an
        exit area; in the standard atmosphere neither it nor ``rho0``, ``scale_height``)
        (``stage.1.<key>`` for a case written with a stage table).  A case of several stages
        or a coast names them ``stage.K.<key>``: the vehicle keys (``exit_area`` of a stage
        with one), ``jettison_mass``, ``coast_time`` (of a stage that coasts), ``coast_area``,
        ``coast_cd``, ``coast_cl``, ``coast_alpha_deg``, and ``m0`` of stage 1 only (a later
        stage's ``m0`` is the stage before's ``m1 - jettison_mass``: refused, as is
        ``vehicle.<key>``, which names no stage); of a
        schedule entry ``stage.K.schedule.N.<key>``: its time ``t`` and the values it gives
        (``thrust``, ``mass_flow``, ``alpha_deg``, ``eps_deg``; a pitch program's rows have
        no keys, its knot at ignition is the stage's own angle key).
        A launch rail adds its ``launch.rail_length`` or ``launch.rail_release_speed``, a
        vertical rise ``launch.kick_time`` or ``launch.kick_speed`` and ``launch.kick_deg``
        (whichever the case gives); their launch velocity is along the rail or zero, so
        ``launch.u0``, ``launch.w0``, a rise's ``speed`` and ``gamma_deg`` and the speed of a
        rail at rest are no keys (:mod:`.liftoff_keys`).
    method : {"III", "numeric"}
        Method III (the variational equations in its series kernel) or the numeric reference
        (the same equations integrated by scipy's DOP853, :mod:`.reference`: one stage or the
        arcs of several, either earth and atmosphere, any start (from rest its series
        segment, as the plain numeric flight's: :class:`.rest_arcs.ReferenceRest`), events).
    tol : float
        Tolerance of the flight and of its sensitivities (method III: the steps are the
        state's; numeric: DOP853's rtol, atol scaled for each row, :mod:`.reference`).
    order : {1, 2}
        2: the second derivatives too (``.d2``, ``.hessian``): method III on stages, coasts,
        events, either air, a rail, a kick, rest (the refusal names the exceptions); the
        numeric reference on stages of constant engines or schedules and coasts, exit
        areas, events, either air, a regular start, a rail, a kick or rest (as method III).
    events : Event or iterable of Event
        Events to locate besides the case's own (as :func:`gravturn.simulate` takes them):
        altitude, apogee, vertical speed and path-angle crossings.  A recorded one gets its
        derivatives (:meth:`SensitivityResult.event_d`); a terminal one ends the flight there,
        and the end quantities are taken at it (:mod:`.event_sensitivity`).

    Returns
    -------
    SensitivityResult
        ``.value(q)``, ``.d(q, key)``, ``.jacobian`` (quantities x wrt) of the end quantities
        t, x, z, u, w, speed, gamma_deg, mass (round earth: and the orbit's, :mod:`.orbit_rows`,
        ``.warnings`` naming a row without derivatives) at burn-out of the last stage (or its
        coast's end), at ground impact or at a terminal event; total derivatives (the arcs'
        ends and the event times move with the keys), per unit of each key (per degree for
        ``*_deg``); ``.events`` and ``.event_d(name, q, key)`` the same at every event (and
        at the ``"rail release"`` or ``"pitch-over kick"``, the state after the kick's turn).

    Raises
    ------
    InputError
        For another method, a case outside this slice, an unknown, non-numeric or repeated
        key, a non-event in ``events``, ``order=2`` outside its slice.
    IntegrationError
        When the flight ends neither at burn-out nor on the ground nor at a terminal event
        (speed zero, a non-finite value, a step collapse or the step budget).
    """
    method, tol, (keys, names), (extra, located), order = _checked(case, wrt, method, tol,
                                                                   order, events)
    if order == 1 and method == "III" and case.single_stage and not located \
            and case.launch.mode == "regular":
        return _lean(case, tol, keys, names)
    return _general(case, (method, tol, order), (keys, names), (extra, located))


def _checked(case: Any, wrt: Any, method: Any, tol: Any, order: Any, events: Any) -> tuple:
    """:func:`sensitivity`'s arguments checked: ``(method, tol, (keys, names), (the caller's
    events, all located), order)`` or an InputError; remembered per case for arguments that
    can be (no events of the caller's, a key or a tuple of keys), checked once."""
    # (the types in the key: True == 1 and 1 == 1.0 hash alike, and a refused type must be
    # refused again, not found)
    key = ("sensitivity arguments", wrt, type(wrt), method, type(method), tol, type(tol),
           order, type(order)) if isinstance(events, tuple) and not events else None
    try:
        hash(key)
    except TypeError:  # (a list of keys, an array tolerance: checked every time)
        key = None
    memo = memo_of(case) if key is not None and isinstance(case, Case) else None
    made = memo.get(key) if memo is not None else None
    if made is None:
        method = check_case(case, method)
        tol = check_tol(tol)
        extra = check_events(events)
        keys, names = check_wrt(case, wrt)
        located = tuple(case.events) + extra
        made = (method, tol, (keys, names), (extra, located),
                _check_order(order, method, case, located))
        if memo is not None:
            memo[key] = made
    return made


def _general(case: Case, how: tuple, wrt: tuple, events: tuple) -> SensitivityResult:
    """:func:`sensitivity` of any flight of the slice (``how = (method, tol, order)``,
    ``wrt = (keys, names)``, ``events = (the caller's, all located)``): its plain flight
    (:func:`gravturn.simulate`) and the derivatives by :func:`_jacobians`."""
    (method, tol, _), (keys, _), (extra, located) = how, wrt, events
    traj = _plain_flight(case, method, tol, extra, located)
    units, row, jac, points, hess = _jacobians(case, how, wrt, located)
    if _END_STATUS.get(min(row, 2), Status.EVENT) is not traj.status:
        raise IntegrationError(other_end(traj, row, located), traj)
    return _result(traj, (method, tol), (keys, units), (jac, points, hess), located)


def _lean(case: Case, tol: float, keys: tuple, names: tuple) -> SensitivityResult:
    """:func:`sensitivity` of a one-stage flight without events by method III in one compiled
    call (:func:`gravturn.series.tangents.lean_tangents`): the state and the keys' tangents
    in one step loop, simulate's own steps (which give the trajectory too), and the total
    derivatives of its end; what does not change from call to call (the prepared run, the
    call's arguments, the units) made once per case, keys and tolerance (:func:`_lean_plan`)."""
    run, call, (layered, earth), (how, wrt) = _lean_plan(case, tol, keys, names)
    if layered:  # (the step loop switches the layer of these copies)
        (kernels, code, job, evt, (prm_t, y0t), motion) = call
        call = (kernels, code, job, evt.copy(), (prm_t.copy(), y0t), motion)
    out = lean_tangents(*call)
    traj = trajectory_of(case, run, out[:9])
    status = traj.status if traj is not None else None
    if status is not Status.BURNOUT and status is not Status.GROUND_IMPACT:
        # (another end -- or a tangent that is not finite, which ends this loop and not the
        # plain flight: the general path says which, with its details)
        return _general(case, ("III", tol, 1), (keys, names), ((), ()))
    rows = out[9]
    jac = rows if earth is None else with_orbit(rows, np.array(out[4:8], dtype=float),
                                                rows[1:5], run.prm, earth)
    if status is Status.BURNOUT:
        return SensitivityResult.at_burnout(traj, how, wrt, jac)
    return _result(traj, how, wrt, (jac, [EventPoint(GROUND_ROW, jac)], None), ())


def _lean_plan(case: Case, tol: float, keys: tuple, names: tuple) -> tuple:
    """``(run, the arguments of lean_tangents, (layered, the earth rows of the keys' motion or
    None on a flat earth), (("III", tol), (keys, units)))`` of :func:`_lean`, made once per
    case, keys and tolerance (the case's memo)."""
    memo = memo_of(case)
    made = memo.get(("lean sensitivity", tol, keys))
    if made is None:
        run = prepare(case, "III", tol, _STEPS)
        chains = chain_of(case, keys, names)
        tp, motion = tangent_plan(run, chains)
        warmup.lean_loop(run.order, (run.kernel, tp.kernel))
        call = ((run.kernel, tp.kernel), run.code, run.job, run.events, (tp.prm, tp.y0),
                np.vstack(motion[:4]))
        made = memo[("lean sensitivity", tol, keys)] = (
            run, call, (tp.layered, motion[4] if run.prm[I_MU] else None),
            (("III", tol), (keys, tuple(ch.unit for ch in chains))))
    return made


def _result(traj, how: tuple, wrt: tuple, derivatives: tuple, located: tuple
            ) -> SensitivityResult:
    """The :class:`SensitivityResult` of the plain flight ``traj`` (``how = (method, tol)``,
    ``wrt = (keys, their units)``) and its ``derivatives = (jacobian, event points, hessian
    or None)``, ``located`` the events besides the always-on ones."""
    (jac, points, hess), (keys, units) = derivatives, wrt
    quantities = quantities_of(traj.case.environment)  # (on a round earth with the orbit's)
    values = end_values(traj, quantities)
    jac.flags.writeable = False
    if not points and not traj.events:  # (else event_points refuses the difference)
        n = len(quantities)
        return SensitivityResult(keys, units, values, jac, traj, *how, (), empty_rows((0, n)),
                                 empty_rows((0, n, len(keys))), hessian=hess)
    found, ev_values, ev_jac = event_points(traj, located, points, quantities, len(keys))
    return SensitivityResult(keys, units, values, jac, traj, *how, found, ev_values, ev_jac,
                             hessian=hess)


def _plain_flight(case: Case, method: str, tol: float, extra: tuple, located: tuple):
    """The plain flight of ``case`` with the caller's events ``extra`` (``located``: with
    the case's), ended at burn-out, ground impact or a terminal event, or an error."""
    traj = simulate(case, method, tol=tol, max_steps=_STEPS, events=extra)
    if traj.status not in (Status.BURNOUT, Status.GROUND_IMPACT, Status.EVENT):
        raise IntegrationError(f"{traj.status.value}: {traj.message}; sensitivities are "
                               f"taken at burn-out, ground impact or a terminal event", traj)
    return traj


def _second(case: Case, tol: float, wrt: tuple, events: tuple):
    """``(units, end row, jacobian, event points, hessian)`` of the end (method III, one
    stage: :mod:`.second`; ``wrt = (keys, canonical names)``, ``events`` the case's and the
    caller's), the Hessian read-only; the event points of the flight's events (and their
    first derivatives) those of order 1 (:func:`_first`)."""
    keys, names = wrt
    chains = chain_of(case, keys, names)
    row, jac, hess = end_hessian(prepare(case, "III", tol, _STEPS), case, chains, names,
                                 internal_wrt(chains), events)
    hess.flags.writeable = False
    return _with_points(case, tol, wrt, events, (tuple(ch.unit for ch in chains), row, jac,
                                                 hess))


def _second_arcs(case: Case, tol: float, wrt: tuple, events: tuple, method: str = "III"):
    """``(units, end row, jacobian, event points, hessian)`` of the end of a flight of
    several arcs (method III, stages of constant engines or schedules and coasts:
    :mod:`.second_arcs`; the numeric reference's arcs by DOP853, one stage one arc, with the
    events, in the standard atmosphere layer by layer, :mod:`.reference_second`; ``wrt =
    (keys, canonical names)``, ``events`` the case's and the caller's), the Hessian
    read-only, the event points the same method's order 1's (:func:`_first`)."""
    arcs = plan(case)
    names = staged_names(wrt[1])
    chain = flight_chain(case, names, arcs, key_table(case))
    fly = reference_second_flyer(tol, events) if method == "numeric" else None
    row, jac, hess = arcs_hessian(case, arcs, chain, names, (tol, _STEPS), events, fly)
    hess.flags.writeable = False
    return _with_points(case, tol, wrt, events, (tuple(unit_of(n, LAUNCH_UNITS)
                                                       for n in names), row, jac, hess),
                        method=method)


def _with_points(case: Case, tol: float, wrt: tuple, events: tuple, end: tuple,
                 always: bool = False, method: str = "III"):
    """``(units, end row, jacobian, event points, hessian)`` of the second-order ``end =
    (units, row, jacobian, hessian)``: the event points of a flight without events (the
    ground's, at its end), or, with events (or ``always``: a lift-off, whose release or kick
    is a point of its own), those of the first-order flight by the same ``method``
    (:func:`_first`, whose end must be the same)."""
    units, row, jac, hess = end
    if not events and not always:
        return units, row, jac, [EventPoint(GROUND_ROW, jac)] if row == GROUND_ROW else [], \
            hess
    _, first_row, _, points = _first(case, method, tol, wrt, events)
    if first_row != row:
        raise IntegrationError("the second-order flight ended at another event than the "
                               "first-order one (an event within rounding of an arc's end)")
    return units, row, jac, points, hess


def _check_order(order: Any, method: str, case: Case, events: tuple) -> int:
    """``order`` 1 or 2 (second derivatives: method III on stages of constant engines or
    step or linear schedules and pitch programs, coasts allowed, the ``events`` too, a
    regular start, a rail, a kick or a start from rest -- this one on constant stages; the
    standard atmosphere not from rest; the numeric reference the same), or an InputError."""
    if isinstance(order, bool) or order not in (1, 2):
        raise InputError("order", order, "1 (first derivatives) or 2 (and second ones)")
    mode = case.launch.mode
    if order == 2 and (method not in ("III", "numeric")
                       or (case.environment.us76 and mode == "rest")
                       or any((st.schedule or st.pitch) and mode == "rest"
                              for st in case.stages)):
        raise InputError("order", order, "1 for this case and method (second derivatives: "
                         "method III on stages of constant engines or step or linear "
                         "schedules and pitch programs, coasts and events allowed, the flat "
                         "or a round earth, the exponential atmosphere (exit areas allowed) "
                         "or, not from rest, the standard one, a regular start, a launch "
                         "rail, a vertical rise and kick or a start from rest (on constant "
                         "stages); the numeric reference the same)")
    return int(order)


#: The plain flight's status at each end of the augmented one (its event-table row; -1
#: burn-out, a user event's row 2 and above).
_END_STATUS = {-1: Status.BURNOUT, GROUND_ROW: Status.GROUND_IMPACT, 2: Status.EVENT}


def _jacobians(case: Case, how: tuple, wrt: tuple, events: tuple):
    """``(units, end row, jacobian, event points, hessian or None)`` of the flight of
    ``case`` with ``events``, ``how = (method, tol, order)``, and the keys ``wrt = (keys,
    canonical names)``: one stage (method III or the numeric reference) or the plan's arcs
    (either method); order 2: the second-order flight of the one stage or of the arcs gives
    the first derivatives too."""
    method, tol, order = how
    mode = case.launch.mode
    if order == 2 and mode in ("rail", "kick", "rest"):  # (.second_liftoff, .second_rest)
        hessian = rest_hessian if mode == "rest" else liftoff_hessian
        fly = reference_second_flyer(tol, events) if method == "numeric" else None
        units, row, jac, hess = hessian(case, wrt[1], (tol, _STEPS), events, fly)
        hess.flags.writeable = False
        # (a release or a kick is a point of its own; the rest segment's end is not)
        return _with_points(case, tol, wrt, events, (units, row, jac, hess), mode != "rest",
                            method)
    if order == 2:  # (stages, schedules, coasts: _check_order)
        one = method == "III" and case.single_stage and not (
            case.stages[0].schedule or case.stages[0].pitch or case.layered_air)
        return _second(case, tol, wrt, events) if one else \
            _second_arcs(case, tol, wrt, events, method)
    return _first(case, method, tol, wrt, events) + (None,)


def _first(case: Case, method: str, tol: float, wrt: tuple, events: tuple):
    """``(units, end row, jacobian, event points)`` of the first derivatives
    (:func:`_jacobians`): one stage by :mod:`.endpoint`, several arcs (and the numeric
    reference's one)
    -- and one stage in the standard atmosphere, whose plain flight there needs the switching
    events of its layers and whose end's motion the right-hand side in the end's layer -- by
    :mod:`.multiarc`."""
    keys, names = wrt
    if case.launch.mode == "rest":  # the start from rest along gamma*
        return rest_jacobian(case, names, tol, _STEPS, events, method)
    if case.launch.mode != "regular":  # a launch rail, a vertical rise and kick
        return reference_liftoff_jacobian(case, names, tol, events) if method == "numeric" \
            else liftoff_jacobian(case, names, tol, _STEPS, events)
    if case.single_stage and not case.environment.us76 and method == "III":
        chains = chain_of(case, keys, names)
        run = prepare(case, method, tol, _STEPS)
        return (tuple(ch.unit for ch in chains),) + flight_jacobians(run, chains, events)
    # stages and coasts: the plan's arcs one after the other; one stage in the standard
    # atmosphere too (its arc's right-hand side at a point is taken in that point's layer),
    # and the numeric reference's one stage (the composition of one arc)
    arcs = plan(case)
    names = staged_names(names)
    units = tuple(unit_of(n, LAUNCH_UNITS) for n in names)
    chain = flight_chain(case, names, arcs, key_table(case))
    if method == "numeric":  # each arc by DOP853, composed as method III composes them
        return (units,) + reference_arcs_jacobian(case, arcs, chain, tol, events)
    return (units,) + arcs_jacobian(case, arcs, chain, tol, _STEPS, events)


from .covariance import CovarianceResult, covariance  # noqa: E402 (uses sensitivity)
