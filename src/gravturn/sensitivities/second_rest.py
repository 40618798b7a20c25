"""Second derivatives of the end of a flight that starts from rest along gamma* (method III,
``order=2``): the rest segment's coefficients differentiated twice through the recurrence
from rest itself, then the free flight at second order (docs/theory.md, "Second
derivatives").  The first derivatives' counterpart: :mod:`.rest_arcs`.

The first arc's rest segment is flown as the plain flight flies it (:meth:`.rest_arcs.
RestArcs.segment`: one series step from ``s = 0`` to the ``s1`` its step control chooses);
the end of the flight does not depend on ``s1``, so it is held fixed, and the state there,
``y(s1; p) = sum_n C_n(p) s1^n``, has the first and second derivatives ``sum_n dC_n s1^n``,
``sum_n d2C_n s1^n`` (Horner sums) of the coefficients' own, given by the same recurrence
run over second-order jets (:func:`gravturn.series.liftoff.rest_jet2`), seeded with the
packed parameters' first and second derivatives in the keys (the chain's rows, the
packing's products of :func:`~.second_arcs.arc_pairs`) and with gamma*'s::

    cos gamma* = T sin(alpha + eps)/(m0 g),   sin gamma* = sqrt(1 - cos^2 gamma*)

differentiated twice by the same jets (exactly: products, a quotient, a square root).  The
free flight then starts at the fixed ``s1`` with these derivatives (no saltation: the state
is continuous there and ``s1`` fixed) and :func:`~.second_arcs.arcs_hessian` composes the
rest (:class:`RestSecond` is its ``first`` hook).  A terminal event on the rest segment, or
the arc's end there, ends it with its motion from the series' rates (``f = sum n C_n
s^(n-1)``, ``f'`` and ``Y_ta`` likewise).
"""

from __future__ import annotations

from typing import Callable, Sequence

import numpy as np

from ..dynamics import I_G, I_GCOS, I_GSIN, I_M0, I_SAE, I_T, I_T0, with_gamma_star
from ..flight import plan, rest_direction
from ..model import Case
from ..series import continuation as cont
from ..series.jet2 import JET2_MATH, Jet2
from ..series.liftoff import rest_jet2
from .endpoint import end_row
from .event_sensitivity import event_table
from .keys import LAUNCH_UNITS, key_table
from .rest_arcs import SLOTS, RestArcs, check_rest_gravity
from .second import fly_second, moved_end
from .second_arcs import Moving, arc_end, arcs_hessian, code_of, end_motion
from .stage_keys import PARAMS, flight_chain, staged_names, unit_of

__all__ = ["rest_hessian", "RestSecond", "direction_second", "series_at"]


def rest_hessian(case: Case, names: Sequence[str], how: tuple, events: Sequence = (),
                 fly: Callable | None = None) -> tuple:
    """``(units, end row, jacobian, hessian)`` of the flight of ``case`` (a start from rest
    on the flat earth in the exponential air, stages of constant engines and coasts) with
    respect to the canonical keys ``names``, ``how = (tol, max_steps)``, ``events`` the
    case's and the caller's: the plan's arcs by :func:`~.second_arcs.arcs_hessian`, the
    first flown by :class:`RestSecond`; ``fly``: the numeric reference's arc flyer
    (:func:`.reference_second.reference_second_flyer`) of every free flight, the first
    arc's after its rest segment too, or None (method III's).

    Raises
    ------
    InputError
        Without gravity (``environment.g`` 0: the direction is not gamma*).
    """
    check_rest_gravity(case)
    staged = staged_names(names)
    arcs = plan(case)
    chain = flight_chain(case, staged, arcs, key_table(case))
    first = RestSecond(case, events, how[0], fly)
    row, jac, hess = arcs_hessian(case, arcs, chain, staged, how, events, fly, first)
    return tuple(unit_of(n, LAUNCH_UNITS) for n in staged), row, jac, hess


def direction_second(prm: np.ndarray, first: dict, second: dict) -> tuple[Jet2, Jet2]:
    """``(cos gamma*, sin gamma*)`` as second-order jets (module docstring) from the jets of
    the packed ``T``, ``sin(alpha + eps)``, ``m0``, ``g`` (``first``, ``second``: ``{slot:
    derivatives}`` of shapes (n,) and (n, n), every one of those slots in ``first``)."""
    T, sae, m0, g = (Jet2(float(prm[i]), first[i], second.get(i, 0.0 * np.outer(first[i],
                                                                              first[i])))
                     for i in (I_T, I_SAE, I_M0, I_G))
    c = T * sae / (m0 * g)
    return c, JET2_MATH.sqrt(1.0 - c * c)


def series_at(C: np.ndarray, s: float, rates: bool = False) -> np.ndarray:
    """``sum_n C[:, n] s^n`` (Horner) of coefficients ``C`` of shape ``(rows, order + 1,
    ...)``, or with ``rates`` its first and second derivatives in ``s`` stacked before it:
    ``(value, d/ds, d2/ds2)``."""
    if rates:
        D = _derivative(C)
        return np.stack([series_at(C, s), series_at(D, s), series_at(_derivative(D), s)])
    order = C.shape[1] - 1
    acc = C[:, order].copy()
    for k in range(order - 1, -1, -1):
        acc = acc * s + C[:, k]
    return acc


def _derivative(C: np.ndarray) -> np.ndarray:
    """The coefficients of ``d/ds`` of the series ``C`` (shape ``(rows, order + 1, ...)``; a
    constant's: one zero coefficient)."""
    if C.shape[1] == 1:
        return np.zeros_like(C)
    n = np.arange(1, C.shape[1], dtype=float).reshape((1, -1) + (1,) * (C.ndim - 2))
    return C[:, 1:] * n


class RestSecond:
    """The first arc of a flight from rest at second order: the ``first`` hook of
    :func:`~.second_arcs.arcs_hessian` (its call's arguments and result there; module
    docstring).

    Parameters
    ----------
    case : Case
        The flight's case (a start from rest).
    events : sequence of Event
        The case's and the caller's events.
    tol : float
        The flight's tolerance.
    fly : callable, optional
        The numeric reference's arc flyer of the free flight after the rest segment
        (:func:`.reference_second.reference_second_flyer`, from the segment's end ``s1``),
        or None: method III's (:func:`~.second.fly_second`).
    """

    def __init__(self, case: Case, events: Sequence, tol: float, fly: Callable | None = None):
        self.case, self.events, self.tol, self.fly = case, tuple(events), tol, fly

    def __call__(self, arc, ac, at: Moving, quantities: tuple, second: tuple,
                 budget: tuple) -> tuple:
        (params, wrt), (R, length2), (order, left) = quantities, second, budget
        e = arc.engine
        rprm = with_gamma_star(arc.prm, rest_direction(self.case, e.thrust, e.alpha_deg,
                                                       e.eps_deg))
        rest = RestArcs(self.case, (self.tol, left), self.events)
        length = arc.t_b - arc.prm[I_T0]
        st, n, block, s, y, EVR = rest.segment(rprm, at.y, length)
        steps = left - rest.left
        nk = at.dy.shape[1]
        first = {slot: ac.params[PARAMS.index(p)] for p, slot in SLOTS.items()}
        pairs = {slot: R[params.index(p)] if p in params else np.zeros((nk, nk))
                 for p, slot in SLOTS.items()}
        c, sn = direction_second(rprm, first, pairs)
        first[I_GCOS], first[I_GSIN], pairs[I_GCOS], pairs[I_GSIN] = c.d, sn.d, c.h, sn.h
        _, dC, d2C = rest_jet2(rprm, (first, pairs), at.y, (at.dy, at.d2y), order)
        if st == cont.EVENT or st == cont.DONE:  # (a terminal event, or the arc's end)
            row = end_row(st, n, EVR)
            f = series_at(block, s, True)
            dy, dyt = series_at(dC, s, True)[:2]
            fixed = (dy, series_at(d2C, s), dyt)
            ds, d2s = end_motion((False, row, y), fixed, (f[1], f[2]), self.events,
                                 (ac.length, length2))
            dy, d2y = moved_end(fixed, (f[1], f[2]), ds, d2s)
            return (row, s, Moving(y, dy, d2y, at.dt + ds, at.d2t + d2s), (ds, d2s)), steps
        fixed = Moving(y, series_at(dC, s), series_at(d2C, s), at.dt, at.d2t)
        code = code_of(arc.prm, params)
        if self.fly is not None:  # (the numeric reference's, from the segment's end s1)
            flown, _ = self.fly(code, (y, arc.prm, length, False), wrt, s)
        else:
            job = cont.make_job(s, length, self.tol, order, left - steps, np.ones(4), 8, False)
            flown = fly_second(code, order, (y, arc.prm, job,
                                             event_table(self.events, arc.prm)), wrt)
        return arc_end((code, order, arc.prm), flown, (params, wrt), ac, (fixed, (R, length2)),
                       self.events), steps + flown[5]
