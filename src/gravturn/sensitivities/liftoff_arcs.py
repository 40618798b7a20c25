"""The sensitivities of a flight that lifts off from a launch rail, or rises vertically to a
pitch-over kick (method III): the constrained phase as a piece of the first arc with its own
formulation, its end an event whose time moves with the keys, then free flight.

The first burn arc is flown in its local time ``s`` as the plain flight flies it
(:func:`gravturn.flight.fly`): the rail (or the rise, a rail at 90 deg) by the step loop of
the rail's kernel (:func:`gravturn.series.formulations.rail`, state ``(x, z, u, w)`` with the
velocity along the rail ``e = (cos gamma0, sin gamma0)``) to the release ``s_r``, then free
flight by method III's to the arc's end; the keys' tangent columns ride on both pieces'
segments (:mod:`.tangent_flight`), the rail's seeded with the direction's ``dp`` too.  At the
end of the constrained phase (docs/theory.md, "Sensitivities of the lift-off"):

- its time moves by ``ds_r = -(g_y . S + g_p)/(g_y . f_rail)`` for the release function
  ``g`` (the distance ``cr (x - x0) + sr (z - z0) - L`` or the speed ``cr u + sr w - V``,
  ``g_p`` its derivative along the key at a fixed state: the rail's direction, origin and
  level move), or by ``d(kick_time)/dp`` for a kick at a time;
- the state there, ``y_r`` (total ``Y_r = S + f_rail ds_r``), is mapped by the identity (a
  release) or by the kick ``K(y) = (x, z, |v| cos g_k, |v| sin g_k)``, ``g_k = 90 deg -
  kick_deg`` (total ``K_y Y_r + K_p``);
- the free flight's columns start at ``s_r`` with the saltation ``S+ = K_y Y_r + K_p -
  f_free(y+) ds_r``, so that at any later fixed ``s`` they are ``dy/dp`` at fixed ``s`` and
  :func:`~.multiarc.compose_arcs` takes the end as for any arc.

The release (or kick) is a located point of its own (its record of the plain trajectory:
``SensitivityResult.event_d("rail release", ...)``), as is every event the kick's turn
crosses (its point is the kick's; a terminal one ends the flight there).  A flight that never
leaves the rail ends on it (its end's motion by the rail's right-hand side); the lift-off
within the first burn arc only (else refused).
"""

from __future__ import annotations

import math
from typing import Any, Callable, Sequence

import numpy as np

from .. import events as ev
from ..dynamics import I_RCOS, I_RSIN, I_RX, I_RZ, I_T0, layered_prm
from ..errors import InputError
from ..flight import plan
from ..flight.launch import Rail, Rise, liftoff_of, rail_prm, turned, until_text
from ..flight.layers import arc_event_table
from ..model import Case, cos_sin_deg
from ..series import continuation as cont
from ..series.kernels import arc_kernel_address, coefficients_by, rate
from .endpoint import end_row
from .event_sensitivity import LIFTOFF_NAMES, crossings
from .keys import LAUNCH_UNITS, key_table
from .liftoff_keys import LIFTOFF_UNITS, LiftoffChain, liftoff_chain
from .multiarc import (RATE_ROWS, ArcEnd, ArcPoint, ArcStart, SeriesArcs, arc_seeds,
                       compose_arcs)
from .stage_keys import flight_chain, staged_names, unit_of
from .tangent_flight import split

__all__ = ["LiftoffFlyer", "LiftoffArcs", "liftoff_jacobian", "refuse_ramping", "release_motion",
           "kick_map", "stop_row"]

_DEG = math.pi / 180.0
_UNITS = {**LAUNCH_UNITS, **LIFTOFF_UNITS}


def liftoff_jacobian(case: Case, names: Sequence[str], tol: float, max_steps: int,
                     events: Sequence = (), flyer: Callable | None = None) -> tuple:
    """``(units, end row, jacobian, event points)`` of the flight of ``case`` (a launch rail
    or a vertical rise and kick, one stage or several) with the derivatives with respect to
    the canonical keys ``names`` (:func:`~.keys.check_wrt`), ``events`` the case's and the
    caller's: the plan's arcs composed by :func:`~.multiarc.compose_arcs`, flown by
    ``flyer(case, lift, events, alone, keys)`` (a :class:`LiftoffFlyer`; default method III's
    :class:`LiftoffArcs` of ``tol`` and ``max_steps``)."""
    # (the one stage's vehicle keys are its stage's: the plan's chain names them so)
    staged = staged_names(names)
    arcs = plan(case)
    table = dict(key_table(case), **{k: ((), 0.0, 0.0) for k in LIFTOFF_UNITS})
    chain = flight_chain(case, staged, arcs, table)
    lift = liftoff_chain(case, staged)
    fly = flyer(case, lift, events, len(arcs) == 1, staged) if flyer is not None else \
        LiftoffArcs(case, lift, (tol, max_steps), events, len(arcs) == 1, staged)
    return (tuple(unit_of(n, _UNITS) for n in staged),) + compose_arcs(case, arcs, chain, fly,
                                                                       events)


def release_motion(form: Rail | Rise, lift: LiftoffChain, prm: np.ndarray, at: tuple
                   ) -> np.ndarray:
    """``ds_r[j]``, the motion of the time that ends the constrained phase ``form`` along key
    ``j``, at ``at = (y, S, f)``: its state, the fixed-time tangents (4 x keys) and the rail's
    right-hand side there; ``prm`` the rail's packed parameters (its direction and origin)."""
    y, S, f = at
    if isinstance(form, Rise) and form.kick_speed is None:
        return lift.d_kick_time.copy()  # (a kick at a time after t0)
    cr, sr = float(prm[I_RCOS]), float(prm[I_RSIN])
    if isinstance(form, Rail) and form.release_speed is None:  # the distance along the rail
        gy = np.array([cr, sr, 0.0, 0.0])
        gp = (lift.d_cr * (y[0] - prm[I_RX]) + lift.d_sr * (y[1] - prm[I_RZ])
              - cr * lift.d_rx - sr * lift.d_rz - lift.d_level)
    else:  # the speed along the rail (a release speed, a kick speed)
        gy = np.array([0.0, 0.0, cr, sr])
        gp = lift.d_cr * y[2] + lift.d_sr * y[3] - lift.d_level
    return -(gy @ S + gp) / float(gy @ f)


def kick_map(y: np.ndarray, dy: np.ndarray, kick_deg: float, d_kick_deg: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray]:
    """The pitch-over kick of the state ``y``, its velocity turned to ``gamma = 90 deg -
    kick_deg`` at its speed (:func:`gravturn.flight.launch.turned`), and the total derivatives
    ``K_y dy + K_p`` of the turned state from those ``dy`` (4 x keys) of ``y`` and
    ``d_kick_deg`` of the angle (per degree)."""
    sp = math.hypot(y[2], y[3])
    c, s = cos_sin_deg(90.0 - kick_deg)
    d_sp = (y[2] * dy[2] + y[3] * dy[3]) / sp
    out = dy.copy()
    out[2] = c * d_sp + sp * s * _DEG * d_kick_deg
    out[3] = s * d_sp - sp * c * _DEG * d_kick_deg
    return turned(y, 90.0 - kick_deg), out


class LiftoffFlyer:
    """The :data:`~.multiarc.ArcFlyer` of a flight that lifts off from a rail or rises to a
    kick, whatever flies its pieces: the first arc's constrained phase (:meth:`constrained`),
    its end and the saltation into the free flight after it (module docstring; :meth:`free`
    flies that), every other arc by :meth:`later`.  Method III's :class:`LiftoffArcs`, the
    numeric reference's :class:`gravturn.sensitivities.reference_liftoff.ReferenceLiftoff`.

    Parameters
    ----------
    case : Case
        The flight's case (its launch a rail or a rise).
    lift : LiftoffChain
        How the keys move the lift-off (:func:`~.liftoff_keys.liftoff_chain`).
    events : sequence of Event
        The case's and the caller's events.
    alone : bool
        The first arc is the plan's only one (a rail never left may end the flight).
    keys : sequence of str
        The keys' canonical names, in the columns' order (to name one the lift-off refuses).
    """

    def __init__(self, case: Case, lift: LiftoffChain, events: Sequence, alone: bool,
                 keys: Sequence[str] = ()):
        self.events, self.keys = tuple(events), tuple(keys)
        self.launch, self.form, self.lift, self.alone = case.launch, liftoff_of(case.launch), \
            lift, alone
        self.row = 2 + len(self.events) + LIFTOFF_NAMES.index(self.form.event)

    def constrained(self, arc: Any, y0: np.ndarray, start: ArcStart) -> tuple:
        """The rail (or rise) of the first arc from the launch state ``y0``, as the plain
        flight flies it: ``(rail parameters, left, end, points)`` -- whether the phase ended
        at its release or kick (else at the arc's end or a terminal event), its end as an
        :class:`~.multiarc.ArcPoint` with the rail's right-hand side, and the events located
        on it."""
        raise NotImplementedError

    def free(self, arc: Any, begin: tuple, dq: np.ndarray, dy: np.ndarray) -> ArcEnd:
        """The free flight of the first arc from ``begin = (y, s)`` after the lift-off (a
        new state), the keys' parameters moving by ``dq`` and the state's columns ``dy``."""
        raise NotImplementedError

    def later(self, k: int, arc: Any, y0: np.ndarray, start: ArcStart) -> ArcEnd:
        """Arc ``k > 0`` of the plan, a free one."""
        raise NotImplementedError

    def __call__(self, k: int, arc: Any, y0: np.ndarray, start: ArcStart) -> ArcEnd:
        if k > 0:
            return self.later(k, arc, y0, start)
        refuse_ramping(start.dq, self.keys, self.form)
        rprm, left, end, points = self.constrained(arc, y0, start)
        if not left:
            if end.row < 0 and not self.alone:
                raise InputError("launch", until_text(self.form), f"a {self.form.label} left "
                                 f"within the first burn, for its sensitivities (it was still "
                                 f"on at t = {self.launch.t0 + end.s:.6g} s)")
            return ArcEnd(end, points)
        ds = release_motion(self.form, self.lift, rprm, (end.y, end.dy, end.f))
        y, dy = end.y, end.dy + end.f[:, None] * ds
        if isinstance(self.form, Rise):
            y, dy = kick_map(y, dy, self.form.kick_deg, self.lift.d_kick_deg)
        prm = layered_prm(arc.prm, float(y[1]))  # (the standard atmosphere: the point's layer)
        f = rate(cont.METHOD_III, end.s, y, prm)
        dy = dy - f[:, None] * ds  # (the saltation: the free flight's columns at fixed s)
        at, stop = self._at_liftoff(end.y, ArcPoint(self.row, end.s, y, dy, f, ds))
        if stop is not None:  # a terminal event crossed by the kick's turn
            return ArcEnd(stop, points + at)
        free = self.free(arc, (y, end.s), start.dq, dy)
        return ArcEnd(free.end, points + at + free.crossings)

    def _at_liftoff(self, y_before: np.ndarray, point: ArcPoint
                    ) -> tuple[list[ArcPoint], ArcPoint | None]:
        """The points at the end of the lift-off phase: its own ``point`` and those of the
        events the kick's turn crosses from ``y_before`` (the kick's derivatives), in the
        order of the plain trajectory's records (by name at one time), up to the first
        terminal one; and that one (or None)."""
        named = [(self.form.event, point)]
        stop = None
        if isinstance(self.form, Rise):
            for e in ev.jump(self.events, y_before, point.y):
                p = point._replace(row=2 + next(i for i, x in enumerate(self.events)
                                                if x is e))
                named.append((e.name, p))
                if e.terminal:
                    stop = p
                    break
        return [p for _, p in sorted(named, key=lambda q: q[0])], stop



class LiftoffArcs(LiftoffFlyer, SeriesArcs):
    """Method III's :class:`LiftoffFlyer`: the constrained phase by the step loop of the
    rail's kernel with the keys' tangent columns, the free flight and the other arcs as
    :class:`~.multiarc.SeriesArcs` flies them (``how = (tol, max_steps)``, the tolerance and
    the step budget of the whole flight; the other parameters :class:`LiftoffFlyer`'s)."""

    def __init__(self, case: Case, lift: LiftoffChain, how: tuple, events: Sequence,
                 alone: bool, keys: Sequence[str] = ()):
        SeriesArcs.__init__(self, *how, events)
        LiftoffFlyer.__init__(self, case, lift, events, alone, keys)

    def later(self, k: int, arc: Any, y0: np.ndarray, start: ArcStart) -> ArcEnd:
        return SeriesArcs.__call__(self, k, arc, y0, start)

    def free(self, arc: Any, begin: tuple, dq: np.ndarray, dy: np.ndarray) -> ArcEnd:
        y, s = begin
        t0 = arc.prm[I_T0]
        return self.arc_end(arc, (y, (t0 + s) - t0, True), arc_seeds(dq, dy), dq)

    def constrained(self, arc: Any, y0: np.ndarray, start: ArcStart) -> tuple:
        """The rail (or rise) of the first arc from the launch state ``y0``, as the plain
        flight flies it: ``(rail parameters, left, end, points)`` -- whether the phase ended
        at its release or kick (else at the arc's end or a terminal event), its end as an
        :class:`~.multiarc.ArcPoint` with the rail's right-hand side, and the events located
        on it."""
        form, la = self.form, self.launch
        rprm = rail_prm(arc.prm, form.gamma_deg, la.x0, la.z0)
        names, _, evt = ev.build(self.events, series=True)
        stop = stop_row(form)
        t_stop = arc.t_b if stop is not None else min(arc.t_b, la.t0 + form.kick_time)
        if stop is not None:
            evt = np.vstack([evt, [*stop, 1.0, 1.0]])
        prm, evt = arc_event_table(evt, cont.RAIL, rprm, y0, la.t0, t_stop)
        lift = self.lift
        st, n, s, y, EVR, tg = self.piece(
            cont.RAIL, prm, evt, (y0, la.t0 - arc.prm[I_T0], t_stop - arc.prm[I_T0], True),
            arc_seeds(start.dq, start.dy, {"cr": lift.d_cr, "sr": lift.d_sr}))
        kernel = arc_kernel_address(cont.RAIL, self.order, prm)

        def rail_f(s: float, y: np.ndarray) -> np.ndarray:
            # (the standard atmosphere: the right-hand side in the layer of the point)
            at = layered_prm(prm, float(y[1]))
            return coefficients_by(kernel, s, y, self.order, at, 4)[:, 1]
        nk = tg.end.shape[1]
        points = [ArcPoint(c.row, c.s, c.Y[:4], split(c.Y[4:], nk), rail_f(c.s, c.Y[:4]))
                  for c in crossings(tg.block, EVR, names) if c.row != len(names)]
        released = st == cont.EVENT and EVR.shape[0] > 0 and int(EVR[-1, 0]) == len(names)
        kicked = stop is None and st == cont.DONE and la.t0 + form.kick_time <= arc.t_b
        row = -1 if released or kicked else end_row(st, n, EVR)
        return rprm, released or kicked, ArcPoint(row, s, y, tg.end, rail_f(s, y)), points


def refuse_ramping(dq: np.ndarray, keys: Sequence[str], form) -> None:
    """Refuse the keys whose kernel-quantity rows ``dq`` move an engine rate (a knot of a
    linear schedule next to the lift-off phase of ``form``: the rail's kernel has a constant
    engine; the flight itself refuses such a case, ``gravturn.flight.launch.
    refuse_varying_liftoff``), at first and second order alike."""
    ramping = np.flatnonzero(np.any(dq[RATE_ROWS] != 0.0, axis=0))
    if ramping.size:
        raise InputError("wrt", [keys[j] for j in ramping],
                         f"keys that keep the engine constant during the {form.label} (each "
                         f"of these moves a knot of a linear schedule next to it, which would "
                         f"ramp the engine before the lift-off ends)")


def stop_row(form: Rail | Rise) -> tuple[int, float] | None:
    """``(event type, level)`` of the event that ends the constrained phase ``form`` (the
    rail's distance or speed, the kick's speed), or None for a kick at a time."""
    if isinstance(form, Rail):
        return (cont.EV_SPEED, form.release_speed) if form.release_speed is not None \
            else (cont.EV_RAIL_DISTANCE, form.length)
    return (cont.EV_SPEED, form.kick_speed) if form.kick_speed is not None else None

