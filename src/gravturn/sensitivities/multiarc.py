"""The flight of several arcs (stages and coasts) augmented with its sensitivities, arc after
arc, and the total derivatives of its end: the arc-to-arc composition that method III and the
numeric reference share (:func:`compose_arcs`), each flying the arcs its own way (an
:data:`ArcFlyer`: method III's step loop here, :class:`SeriesArcs`; DOP853 in
:mod:`.reference`).

Each arc ``k`` of the plan (:func:`gravturn.flight.plan`) is flown in its local time
``s = t - t_k`` by the variational equations of its parameters and of its initial state, which
give at its end ``s_k`` the transition ``Phi_y = dy/dy_k`` and ``Phi_q = dy/dq_k`` at fixed
``s``.  The arc is autonomous in ``s`` (its mass ``m0_k - c_k s``), so its start time's motion
does not enter, and the total derivative of its end state is::

    dy_end/dp = Phi_y dy_k/dp + Phi_q dq_k/dp + f_k(s_k, y_end) ds_k/dp

with ``ds_k/dp`` the arc length's (burn time, coast time; :mod:`.stage_keys`) or, where the
ground ends the arc, ``-(dz/dp)/(dz/dt)`` at fixed ``s`` (a terminal event's likewise,
:mod:`.event_sensitivity`; the derivatives at every located event the same way).  That is
the next arc's initial ``dy/dp`` -- the saltation ``dy+/dp = dy-/dp + (f- - f+) dt_s/dp`` of the switching time
written in local time -- and the end time is ``t0 + sum of the lengths``.
"""

from __future__ import annotations

from typing import Any, Callable, NamedTuple, Sequence

import numpy as np

from ..dynamics import I_C, I_T0, rhs
from ..model import Case
from ..series import continuation as cont
from ..series import warmup
from ..series.formulations import ROUND
from ..series.kernels import variational_kernel_address
from .endpoint import columns_of, end_row, end_rows, variational_of
from .event_sensitivity import (Crossing, EventPoint, crossing_motion, crossings, event_table,
                                row_gradient)
from .orbit_rows import EARTH_PARAMS, with_orbit
from .stage_keys import PARAMS, FlightChain

__all__ = ["ArcEnd", "ArcFlyer", "SeriesArcs", "arcs_jacobian", "compose_arcs", "kernel_wrt"]

_STATE = ("x", "z", "u", "w")


def kernel_wrt(chain: FlightChain) -> tuple[str, ...]:
    """The parameters some key moves on some arc, in the kernel's order, and the four initial
    values (the transition of each arc's start state): one compiled kernel for every arc."""
    moved = np.zeros(len(PARAMS), dtype=bool)
    for a in chain.arcs:
        moved |= np.any(a.params != 0.0, axis=1)
    return tuple(p for p, m in zip(PARAMS, moved) if m) + _STATE


class ArcEnd(NamedTuple):
    """One arc flown with its variational equations (of :func:`kernel_wrt`'s quantities).

    Attributes
    ----------
    row : int
        The event-table row of the terminal event that ended the arc (the ground's,
        :data:`~.event_sensitivity.GROUND_ROW`, or an event's); -1 at the arc's planned end.
    s : float
        The local time of the arc's end.
    Y : ndarray
        The augmented state there (the state, then its sensitivities).
    crossings : list of Crossing
        Every event located on the arc, in time order (the terminal one last).
    """

    row: int
    s: float
    Y: np.ndarray
    crossings: list[Crossing]


#: ``fly(k, arc, Y0) -> ArcEnd``: arc ``k`` of the plan flown from the augmented initial state
#: ``Y0`` with its variational equations, to its planned end or a terminal event.
ArcFlyer = Callable[[int, Any, np.ndarray], ArcEnd]


class SeriesArcs:
    """Method III's :data:`ArcFlyer`: each arc by the one-trajectory step loop with the
    compiled variational kernel of ``wrt`` on the case's earth, the events located in it, one
    step budget ``max_steps`` for the whole flight."""

    def __init__(self, case: Case, wrt: tuple[str, ...], tol: float, max_steps: int,
                 events: Sequence = ()):
        self.order = cont.order_for_tol(tol)
        # (method III's kernel on the case's earth: the same state rows either way)
        self.kernel = variational_kernel_address(
            ROUND if case.environment.round else cont.METHOD_III, self.order, wrt)
        warmup.state_loop(self.order)
        self.tol, self.left, self.events = tol, max_steps, tuple(events)

    def __call__(self, k: int, arc: Any, Y0: np.ndarray) -> ArcEnd:
        job = cont.make_job(0.0, arc.t_b - arc.prm[I_T0], self.tol, self.order, self.left,
                            np.ones(4), 8, k == 0)
        st, n, B, s, Y, EVR = cont.propagate_state(self.kernel, cont.METHOD_III, Y0, arc.prm,
                                                   job, event_table(self.events, arc.prm))
        row = end_row(st, n, EVR)
        self.left -= int(n)
        return ArcEnd(row, float(s), Y, crossings(B, EVR))


class _ArcStart(NamedTuple):
    """What the keys do at an arc's start: the arc, its chain, the derivatives ``dq`` of its
    kernel parameters, ``dy`` of its initial state and ``dt`` of its start time."""

    arc: Any
    chain: Any
    dq: np.ndarray
    dy: np.ndarray
    dt: np.ndarray


def _moved(var, a: _ArcStart, s: float, Y: np.ndarray, grad: np.ndarray | None):
    """The total derivatives at local time ``s`` of the arc ``a`` (augmented state ``Y``):
    the arc's end (``grad`` None: its length's chain moves it) or the crossing of an event of
    gradient ``grad``.  Returns ``(rows, dy, ds)``: the rows of :data:`QUANTITIES` (and on a
    round earth those of :data:`~.orbit_rows.ORBIT_ROWS`), the state's and the local time's
    derivatives."""
    Phi = columns_of(var, Y)
    y = np.array(Y[:4])
    dy = Phi[:, :-4] @ a.dq + Phi[:, -4:] @ a.dy  # at the arc's fixed local time
    f = np.empty(4)
    rhs(a.arc.prm[I_T0] + s, y, a.arc.prm, f)
    ds = a.chain.length if grad is None else crossing_motion(grad, dy, f)
    dy = dy + np.outer(f, ds)
    c = float(a.arc.prm[I_C])
    d_m = a.chain.params[PARAMS.index("m0")] - s * a.chain.params[PARAMS.index("c")] - c * ds
    d_earth = a.chain.params[[PARAMS.index(p) for p in EARTH_PARAMS]]  # (the orbit rows')
    return with_orbit(end_rows(a.dt + ds, y, dy, d_m), y, dy, a.arc.prm, d_earth), dy, ds


def compose_arcs(case: Case, arcs: Sequence, chain: FlightChain, fly: ArcFlyer,
                 events: Sequence = ()) -> tuple[int, np.ndarray, list[EventPoint]]:
    """The end of the flight of the planned ``arcs`` of ``case``, each flown by ``fly`` with
    the variational equations of :func:`kernel_wrt` of ``chain`` (and ``events``: the case's
    and the caller's), and the total derivatives of :data:`~.endpoint.QUANTITIES` with
    respect to the keys of ``chain``, composed arc to arc (module docstring).

    Returns
    -------
    end : int
        The event-table row of the terminal event that ended the flight (the ground's,
        :data:`~.event_sensitivity.GROUND_ROW`, or an event's); -1 at the end of its last
        arc.
    jacobian : ndarray, shape (8, n)
        ``d(quantity)/d(key)``.
    points : list of EventPoint
        The same at every located event, in time order (:mod:`.event_sensitivity`).
    """
    wrt = kernel_wrt(chain)
    rows = [PARAMS.index(p) for p in wrt[:-4]]
    var = variational_of(wrt)
    la = case.launch
    y, dy = np.array([la.x0, la.z0, la.u0, la.w0], dtype=float), chain.y0
    dt = chain.start.copy()
    points: list[EventPoint] = []
    for k, (arc, ac) in enumerate(zip(arcs, chain.arcs)):
        end = fly(k, arc, var.initial_state(y))
        a = _ArcStart(arc, ac, ac.params[rows], dy, dt)
        for c in end.crossings:
            grad = row_gradient(events, c.row, c.Y[:4])
            points.append(EventPoint(c.row, _moved(var, a, c.s, c.Y, grad)[0]))
        y = np.array(end.Y[:4])
        jac, dy, ds = _moved(var, a, end.s, end.Y, None if end.row < 0 else
                             row_gradient(events, end.row, y))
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
    fly = SeriesArcs(case, kernel_wrt(chain), tol, max_steps, events)
    return compose_arcs(case, arcs, chain, fly, events)
