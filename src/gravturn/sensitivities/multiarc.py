"""The flight of several arcs (stages and coasts) with its sensitivities, arc after arc, and
the total derivatives of its end: the arc-to-arc composition that method III and the numeric
reference share (:func:`compose_arcs`), each flying the arcs its own way (an
:data:`ArcFlyer`: method III's plain step loop and the keys' tangent columns over its
segments here, :class:`SeriesArcs`; DOP853 with the variational equations in
:mod:`.reference`).

Each arc ``k`` of the plan (:func:`gravturn.flight.plan`) is flown in its local time
``s = t - t_k``; the flyer gives, at any local time ``s`` of the arc, the state and its
derivatives along each key at fixed ``s`` -- from the key's derivatives ``dy_k/dp`` of the
arc's start state and ``dq_k/dp`` of its parameters (method III: one tangent column per key,
seeded with both; the numeric reference: ``Phi_y dy_k/dp + Phi_q dq_k/dp`` from the
transitions ``Phi_y = dy/dy_k``, ``Phi_q = dy/dq_k``).  The arc is autonomous in ``s`` (its
mass ``m0_k - c_k s``), so its start time's motion does not enter, and the total derivative of
its end state is::

    dy_end/dp = (dy/dp at fixed s_k) + f_k(s_k, y_end) ds_k/dp

with ``ds_k/dp`` the arc length's (burn time, coast time; :mod:`.stage_keys`; ``f_k`` in the
standard atmosphere with the numbers of the layer of ``y_end``) or, where the
ground ends the arc, ``-(dz/dp)/(dz/dt)`` at fixed ``s`` (a terminal event's likewise,
:mod:`.event_sensitivity`; the derivatives at every located event the same way).  That is
the next arc's initial ``dy/dp`` -- the saltation ``dy+/dp = dy-/dp + (f- - f+) dt_s/dp`` of the switching time
written in local time -- and the end time is ``t0 + sum of the lengths``.
"""

from __future__ import annotations

from typing import Any, Callable, NamedTuple, Sequence

import numpy as np

from .. import events as ev
from ..dynamics import I_C, I_DC, I_T0, layered_prm
from ..flight.layers import arc_event_table
from ..layout import I_ATM, I_VARY
from ..model import Case
from ..series import continuation as cont
from ..series import warmup
from ..series.kernels import arc_code, arc_kernel_address, rate
from .endpoint import end_row, end_rows
from .event_sensitivity import (EventPoint, crossing_motion, crossings, event_table,
                                on_surface, row_gradient, row_names)
from .orbit_rows import EARTH_PARAMS, with_orbit
from .schedule_keys import RATE_PARAMS, VARYING_PARAMS
from .stage_keys import PARAMS, FlightChain
from .tangent_flight import STATE as _STATE, fly_tangents, params_of, split

__all__ = ["ArcEnd", "ArcPoint", "ArcStart", "ArcFlyer", "SeriesArcs", "arc_seeds",
           "arcs_jacobian", "compose_arcs", "kernel_wrt", "tangent_prm", "RATE_ROWS"]

def kernel_wrt(chain: FlightChain) -> tuple[str, ...]:
    """The parameters of the constant arc's formulation some key moves on some arc, in the
    kernel's order, and the four initial values (the transition of each arc's start state):
    one compiled kernel for every arc (the numeric reference's arcs are constant ones)."""
    moved = np.zeros(len(PARAMS), dtype=bool)
    for a in chain.arcs:
        moved |= np.any(a.params != 0.0, axis=1)
    return tuple(p for p, m in zip(PARAMS, moved) if m and p not in VARYING_PARAMS) + _STATE


#: The rows of :data:`~.stage_keys.PARAMS` that are a linear schedule's rates.
RATE_ROWS = [PARAMS.index(p) for p in RATE_PARAMS]


def tangent_prm(prm: np.ndarray, dq: np.ndarray) -> np.ndarray:
    """The packed parameters of an arc for its tangents: ``prm`` itself, or, on an arc of
    constant parameters whose rates some key moves (``dq``, rows :data:`PARAMS`: a knot of a
    linear schedule between two equal ones), a copy marked varying, so that the tangents are
    the ``VARYING`` formulation's (its rates 0 there, its flight the same)."""
    if prm[I_VARY] != 0.0 or not np.any(dq[RATE_ROWS]):
        return prm
    out = prm.copy()
    out[I_VARY] = 1.0
    return out


class ArcPoint(NamedTuple):
    """A point of an arc's flight: the event-table ``row`` of the event located there (or
    -1), the local time ``s``, the state ``y`` and ``dy[:, j]``, its derivative along key
    ``j`` at fixed ``s``; ``f`` the right-hand side there where it is not the arc's free
    flight's (on a launch rail), ``ds[j]`` the motion of ``s`` where it is neither the arc
    length's nor an event's of the table (a rail release, a pitch-over kick:
    :mod:`.liftoff_arcs`)."""

    row: int
    s: float
    y: np.ndarray
    dy: np.ndarray
    f: np.ndarray | None = None
    ds: np.ndarray | None = None


class ArcEnd(NamedTuple):
    """One arc flown with its sensitivities: its ``end`` (an :class:`ArcPoint` whose row is
    the terminal event's that ended the arc, the ground's or an event's, or -1 at its planned
    end) and its ``crossings``, every event located on it in time order (the terminal one
    last)."""

    end: ArcPoint
    crossings: list[ArcPoint]


class ArcStart(NamedTuple):
    """What the keys do at an arc's start: the arc, its chain, the derivatives ``dq`` of its
    parameters (rows :data:`~.stage_keys.PARAMS`, a column per key), ``dy`` of its initial
    state and ``dt`` of its start time."""

    arc: Any
    chain: Any
    dq: np.ndarray
    dy: np.ndarray
    dt: np.ndarray


#: ``fly(k, arc, y0, start) -> ArcEnd``: arc ``k`` of the plan flown from the state ``y0``
#: with the derivatives of the keys (``start``, an :class:`ArcStart`), to its planned end or
#: a terminal event.
ArcFlyer = Callable[[int, Any, np.ndarray, ArcStart], ArcEnd]


class SeriesArcs:
    """Method III's :data:`ArcFlyer`: each arc by the one-trajectory step loop with the plain
    kernel of its formulation (earth, air; in the standard atmosphere with the switching
    events of its layers' boundaries, each step inside one layer), the events located in it,
    one step budget
    ``max_steps`` for the whole flight, then the keys' tangent columns over its segments
    (:mod:`.tangent_flight`), seeded with the arc's ``dq`` and ``dy``."""

    def __init__(self, tol: float, max_steps: int, events: Sequence = ()):
        self.order = cont.order_for_tol(tol)
        warmup.step_loop(self.order)
        self.tol, self.left, self.events = tol, max_steps, tuple(events)

    def __call__(self, k: int, arc: Any, y0: np.ndarray, start: ArcStart) -> ArcEnd:
        tprm = tangent_prm(arc.prm, start.dq)
        # (the rows of the arc's formulation seed it; those of its constant or varying twin,
        # which the chains give too, are the same keys written the other way)
        twins = {p for v in (False, True) for p in params_of(arc_code(cont.METHOD_III, tprm, v))}
        return self.arc_end(arc, (y0, 0.0, k == 0),
                            arc_seeds(start.dq, start.dy, twins=twins), start.dq)

    def arc_end(self, arc: Any, begin: tuple, seeds_for: Callable,
                dq: np.ndarray | None = None) -> ArcEnd:
        """The free flight of ``arc`` (method III) from ``begin = (y0, s0, fresh)``, the state
        at the local time ``s0`` (``fresh``: a new state, :class:`gravturn.flight.arcs.Arc`),
        to its planned end or a terminal event, the keys' tangents seeded by ``seeds_for``
        (:func:`arc_seeds`), in the varying formulation where the keys' ``dq`` move a rate
        (:func:`tangent_prm`)."""
        y0, s0, fresh = begin
        length = arc.t_b - arc.prm[I_T0]
        prm, evt = arc.prm, event_table(self.events, arc.prm)
        if prm[I_ATM] == 2.0:  # the standard atmosphere: the layers' switching events after
            # the others, in a copy of the parameters in the start layer (as the plain
            # flight's arc, gravturn.flight.arcs.run_arc; the step loop moves both)
            prm, evt = arc_event_table(ev.build(self.events, series=True)[2],
                                       cont.METHOD_III, prm, y0, s0, length)
        st, n, s, y, EVR, tg = self.piece(cont.METHOD_III, prm, evt, (y0, s0, length, fresh),
                                          seeds_for, None if dq is None else
                                          tangent_prm(prm, dq))
        row = end_row(st, n, EVR)
        nk = tg.end.shape[1]
        points = [ArcPoint(c.row, c.s, c.Y[:4], split(c.Y[4:], nk))
                  for c in crossings(tg.block, EVR, row_names(self.events))]
        return ArcEnd(ArcPoint(row, s, y, tg.end), points)

    def piece(self, code: int, prm: np.ndarray, evt: np.ndarray, span: tuple,
              seeds_for: Callable, tprm: np.ndarray | None = None) -> tuple:
        """One piece of an arc by the plain step loop of formulation ``code`` (method III, the
        rail) with the packed parameters ``prm`` and the event table ``evt``, over ``span =
        (y0, s0, s1, fresh)``, then the keys' tangents over its segments (with ``tprm``,
        default ``prm``): ``(status, steps, s, y, EVR, Tangents)`` at its end (the budget
        ``max_steps`` spent by its steps)."""
        y0, s0, s1, fresh = span
        job = cont.make_job(s0, s1, self.tol, self.order, self.left, np.ones(4), 8, fresh)
        run = prm.copy() if prm[I_ATM] == 2.0 else prm  # (the loop switches its copy's layer)
        with np.errstate(all="ignore"):
            st, n, B, s, x, z, u, w, EVR = cont.propagate(
                arc_kernel_address(code, self.order, run), code, y0, run, job, evt)
        self.left -= int(n)
        tg = fly_tangents(code, self.order, prm if tprm is None else tprm, (B, n), y0,
                          seeds_for)
        return st, n, float(s), np.array([x, z, u, w], dtype=float), EVR, tg


def arc_seeds(dq: np.ndarray, dy: np.ndarray, extra: dict | None = None,
              twins: set | None = None) -> Callable:
    """``seeds_for(index)`` (:func:`~.tangent_flight.fly_tangents`) of an arc whose
    parameters of :data:`~.stage_keys.PARAMS` move by ``dq`` (a row each, a column per key)
    and whose start state by ``dy`` (4 x keys); ``extra``: the rows of parameters of the
    arc's formulation outside PARAMS (the rail's direction); ``twins``: the parameters of the
    arc's constant and varying formulations, the rows a chain may give that the arc's kernel
    lacks (any other moved row is a key the kernel cannot carry: an error, not dropped)."""
    extra = extra or {}

    def seeds_for(index: dict[str, int]):
        seeds = np.zeros((dy.shape[1], len(index)))
        for p, i in index.items():
            if p in PARAMS:
                seeds[:, i] = dq[PARAMS.index(p)]
            elif p in extra:
                seeds[:, i] = extra[p]
        if twins is not None:
            for r, p in enumerate(PARAMS):
                if p not in index and p not in twins and np.any(dq[r]):
                    raise AssertionError(f"a key moves {p}, which the arc's formulation "
                                         f"does not have")
        return seeds, dy.T
    return seeds_for


def _moved(a: ArcStart, at: ArcPoint, grad: np.ndarray | None):
    """The total derivatives at the point ``at`` of the arc ``a``: the arc's end (``grad``
    None: its length's chain moves it) or the crossing of an event of gradient ``grad``.
    Returns ``(rows, dy, ds)``: the rows of :data:`QUANTITIES` (and on a round earth those of
    :data:`~.orbit_rows.ORBIT_ROWS`), the state's and the local time's derivatives."""
    s, y, prm = at.s, at.y, a.arc.prm
    f = at.f
    if f is None:
        prm = layered_prm(prm, float(y[1]))  # (the standard atmosphere: the point's layer)
        f = rate(cont.METHOD_III, s, y, prm)
    ds = at.ds if at.ds is not None else \
        a.chain.length if grad is None else crossing_motion(grad, at.dy, f)
    dy = at.dy + f[:, None] * ds
    if at.ds is None:  # (a lift-off's level moves with keys of its own: not held fixed)
        dy = on_surface(grad, dy)
    c, dc = float(a.arc.prm[I_C]), float(a.arc.prm[I_DC])  # (m = m0 - (c + dc s/2) s)
    q = a.chain.params
    d_m = q[PARAMS.index("m0")] - s * q[PARAMS.index("c")] \
        - 0.5 * s * s * q[PARAMS.index("dc")] - (c + dc * s) * ds
    d_earth = a.chain.params[[PARAMS.index(p) for p in EARTH_PARAMS]]  # (the orbit rows')
    return with_orbit(end_rows(a.dt + ds, y, dy, d_m), y, dy, a.arc.prm, d_earth), dy, ds


def compose_arcs(case: Case, arcs: Sequence, chain: FlightChain, fly: ArcFlyer,
                 events: Sequence = ()) -> tuple[int, np.ndarray, list[EventPoint]]:
    """The end of the flight of the planned ``arcs`` of ``case``, each flown by ``fly`` with
    the keys' derivatives (and ``events``: the case's and the caller's), and the total
    derivatives of :data:`~.endpoint.QUANTITIES` with
    respect to the keys of ``chain``, composed arc to arc (module docstring).

    Returns
    -------
    end : int
        The event-table row of the terminal event that ended the flight (the ground's,
        :data:`~.event_sensitivity.GROUND_ROW`, or an event's); -1 at the end of its last
        arc.
    jacobian : ndarray, shape (nq, n)
        ``d(quantity)/d(key)``.
    points : list of EventPoint
        The same at every located event, in time order (:mod:`.event_sensitivity`).
    """
    la = case.launch
    y, dy = np.array([la.x0, la.z0, la.u0, la.w0], dtype=float), chain.y0
    dt = chain.start.copy()
    points: list[EventPoint] = []
    for k, (arc, ac) in enumerate(zip(arcs, chain.arcs)):
        a = ArcStart(arc, ac, ac.params, dy, dt)
        flown = fly(k, arc, y, a)
        for c in flown.crossings:
            grad = None if c.ds is not None else row_gradient(events, c.row, c.y)
            points.append(EventPoint(c.row, _moved(a, c, grad)[0]))
        end = flown.end
        y = end.y
        grad = None if end.row < 0 or end.ds is not None else row_gradient(events, end.row, y)
        jac, dy, ds = _moved(a, end, grad)
        dt = dt + ds
        if end.row >= 0 or k == len(arcs) - 1:
            return end.row, jac, points
    raise AssertionError("a flight plan has at least one arc")  # pragma: no cover


def arcs_jacobian(case: Case, arcs: Sequence, chain: FlightChain, tol: float,
                  max_steps: int, events: Sequence = ()
                  ) -> tuple[int, np.ndarray, list[EventPoint]]:
    """:func:`compose_arcs` by method III (:class:`SeriesArcs`): the end of the flight of the
    planned ``arcs`` of ``case`` with ``events`` (the case's and the caller's), ``tol`` and
    the step budget ``max_steps``, and the total derivatives of its end and at every located
    event with respect to the keys of ``chain``."""
    return compose_arcs(case, arcs, chain, SeriesArcs(tol, max_steps, events), events)
