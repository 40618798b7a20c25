"""The sensitivities of a flight that starts from rest along gamma* (method III): the rest
segment's coefficients differentiated through the recurrence from rest itself, then free
flight (docs/theory.md, "Sensitivities of the start from rest").

The plain flight (:func:`gravturn.flight.fly`) flies the first arc's start as one series
segment of the recurrence from rest (:func:`gravturn.series.liftoff.rest_coefficients`),
from ``s = 0`` to the ``s1`` its step control chooses, then free flight by method III to the
arc's end.  The end of the flight does not depend on ``s1``, so it is held fixed: the state
there is ``y(s1; p) = sum_n C_n(p) s1^n`` and its derivatives along the keys at fixed ``s1``
are ``sum_n dC_n/dp s1^n``, the coefficients' derivatives given by the same recurrence run
over first-order jets (:func:`gravturn.series.liftoff.rest_jet`), seeded with the keys'
``dq`` of the packed parameters and ``dy`` of the launch state, and with those of the
direction, ``cos gamma* = T sin(alpha + eps)/(m0 g)``::

    d cos gamma* = cos gamma* (dT/T + d sae/sae - dm0/m0 - dg/g),
    d sin gamma* = -(cos gamma*/sin gamma*) d cos gamma*

(the first written without the division by ``T`` and ``sae``).  The free flight's tangent
columns start at ``s1`` with these (no saltation: the state is continuous there and ``s1``
fixed), and :func:`~.multiarc.compose_arcs` takes the rest as for any arc: the later arcs,
the events (those on the rest segment too, their state and derivatives from its series),
the ground.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from .. import events as ev
from ..dynamics import (I_A, I_B, I_C, I_CAE, I_ELL, I_G, I_GCOS, I_GSIN, I_KA, I_M0, I_SAE,
                        I_T, I_T0, I_Z0, with_gamma_star)
from ..errors import InputError
from ..flight import plan, rest_direction
from ..flight.layers import arc_event_table
from ..model import Case
from ..series import continuation as cont
from ..series.arithmetic import horner
from ..series.kernels import arc_kernel_address
from ..series.liftoff import rest_jet
from .endpoint import end_row
from .keys import LAUNCH_UNITS, key_table
from .multiarc import RATE_ROWS, ArcEnd, ArcPoint, ArcStart, SeriesArcs, arc_seeds, \
    compose_arcs
from .reference import arc_flyer
from .reference_columns import fly_after_liftoff
from .stage_keys import PARAMS, flight_chain, staged_names, unit_of

__all__ = ["check_rest_gravity", "RestArcs", "ReferenceRest", "rest_jacobian",
           "direction_tangents"]

#: The packed slots of the parameters of :data:`~.stage_keys.PARAMS` the recurrence from rest
#: reads (the others are a round earth's, an exit area's or a linear schedule's: none here).
SLOTS = {"T": I_T, "c": I_C, "m0": I_M0, "kA": I_KA, "A": I_A, "B": I_B, "cae": I_CAE,
         "sae": I_SAE, "g": I_G, "ell": I_ELL, "z0": I_Z0}


def check_rest_gravity(case: Case) -> None:
    """Refuse (one-line InputError on ``environment.g``) the sensitivities of a start from
    rest without gravity, whose direction is the given ``gamma_deg``, not gamma*."""
    if case.environment.g == 0.0:
        raise InputError("environment.g", 0.0, "g > 0 for the sensitivities of a start from "
                         "rest (without gravity its direction is the given gamma_deg, not "
                         "gamma*)")


def rest_jacobian(case: Case, names: Sequence[str], tol: float, max_steps: int,
                  events: Sequence = (), method: str = "III") -> tuple:
    """The end of a flight from rest and its derivatives along the keys (method III, or the
    numeric reference).

    The plan's arcs are composed by :func:`~.multiarc.compose_arcs`, the first flown by
    :class:`RestArcs` (module docstring), or by the numeric reference's
    :class:`ReferenceRest`.

    Parameters
    ----------
    case : Case
        A start from rest on the paper's flat earth, one stage or several.
    names : sequence of str
        The canonical keys (:func:`~.keys.check_wrt`); ``vehicle.*`` is read as
        ``stage.1.*``.
    tol : float
        The flight's tolerance (its series order and step control).
    max_steps : int
        The step budget of the whole flight.
    events : sequence of Event
        The case's and the caller's events.
    method : {"III", "numeric"}
        Method III's tangents or the numeric reference's variational equations (DOP853)
        after the rest segment.

    Returns
    -------
    units : tuple of str
        The unit of each key, in the order of ``names``.
    end : int
        The event-table row of the terminal event that ended the flight, or -1.
    jacobian : ndarray, shape (nq, len(names))
        ``d(quantity)/d(key)`` of :data:`~.endpoint.QUANTITIES` at the end.
    points : list of EventPoint
        The same at every located event, in time order.

    Raises
    ------
    InputError
        Without gravity (``environment.g`` 0: the direction is not gamma*), or for a key that
        moves a rate of a linear schedule on the rest segment (:class:`RestArcs`).
    """
    check_rest_gravity(case)
    staged = staged_names(names)
    arcs = plan(case)
    chain = flight_chain(case, staged, arcs, key_table(case))
    fly = RestArcs(case, (tol, max_steps), events, staged) if method == "III" else \
        ReferenceRest(case, (tol, max_steps), events, staged, arc_flyer(arcs, chain, tol, events))
    return (tuple(unit_of(n, LAUNCH_UNITS) for n in staged),) + compose_arcs(
        case, arcs, chain, fly, events)


def direction_tangents(prm: np.ndarray, dprm: dict[int, np.ndarray]
                       ) -> tuple[np.ndarray, np.ndarray]:
    """The derivatives of the direction of the start from rest, ``cos gamma* = T sin(alpha +
    eps)/(m0 g)``, along the keys (module docstring).

    Parameters
    ----------
    prm : ndarray, shape (N_PARAMS,)
        Packed parameters with the direction gamma* (:func:`gravturn.dynamics.with_gamma_star`).
    dprm : dict of int to ndarray
        ``{slot: d prm[slot] / d key}``, each of shape (n,) (one entry per key), for at least
        the slots ``I_T``, ``I_SAE``, ``I_M0`` and ``I_G``.

    Returns
    -------
    d_cos, d_sin : ndarray, shape (n,)
        ``d cos gamma*`` and ``d sin gamma*`` along each key.
    """
    T, sae, m0, g = (float(prm[i]) for i in (I_T, I_SAE, I_M0, I_G))
    c, s = float(prm[I_GCOS]), float(prm[I_GSIN])
    d_c = (dprm[I_T] * sae + T * dprm[I_SAE]) / (m0 * g) \
        - (T * sae / (m0 * g)) * (dprm[I_M0] / m0 + dprm[I_G] / g)
    return d_c, -(c / s) * d_c


class RestArcs(SeriesArcs):
    """Method III's :data:`~.multiarc.ArcFlyer` of a flight from rest: the first arc's rest
    segment with the keys' derivatives of its coefficients, then its free flight, every other
    arc as :class:`~.multiarc.SeriesArcs` flies it (module docstring).

    Parameters
    ----------
    case : Case
        The flight's case (its launch from rest, speed 0 without a rail or a kick).
    how : tuple
        ``(tol, max_steps)``: the tolerance and the step budget of the whole flight.
    events : sequence of Event
        The case's and the caller's events.
    keys : sequence of str
        The keys' canonical names, in the columns' order (to name one that is refused).
    """

    def __init__(self, case: Case, how: tuple, events: Sequence, keys: Sequence[str] = ()):
        super().__init__(*how, events)
        self.case, self.keys = case, tuple(keys)

    def __call__(self, k: int, arc: Any, y0: np.ndarray, start: ArcStart) -> ArcEnd:
        """Arc ``k`` of the plan from the state ``y0`` (:data:`~.multiarc.ArcFlyer`): the
        first with its rest segment, any other as :class:`~.multiarc.SeriesArcs` flies it.

        Raises
        ------
        InputError
            A key moves a rate of a linear schedule on the first arc (``wrt``).
        """
        if k > 0:
            return super().__call__(k, arc, y0, start)
        moved = np.flatnonzero(np.any(start.dq[RATE_ROWS] != 0.0, axis=0))
        if moved.size:
            raise InputError("wrt", [self.keys[j] for j in moved],
                             "keys that keep the engine constant during the start from rest "
                             "(each of these moves a rate of a linear schedule next to it, "
                             "which would ramp the engine in the series from rest)")
        e = arc.engine
        rprm = with_gamma_star(arc.prm, rest_direction(self.case, e.thrust, e.alpha_deg,
                                                       e.eps_deg))
        length = arc.t_b - arc.prm[I_T0]
        st, n, block, s, y, EVR = self.segment(rprm, y0, length)
        dprm = {slot: start.dq[PARAMS.index(p)] for p, slot in SLOTS.items()}
        dprm[I_GCOS], dprm[I_GSIN] = direction_tangents(rprm, dprm)
        _, dC = rest_jet(rprm, dprm, y0, start.dy, self.order)

        def at(s_at: float) -> tuple[np.ndarray, np.ndarray]:
            return (np.array([horner(block[i], self.order, s_at) for i in range(4)]),
                    np.array([[horner(dC[i, :, j].copy(), self.order, s_at)
                               for j in range(dC.shape[2])] for i in range(4)]))
        points = [ArcPoint(int(r), float(sc), *at(float(sc))) for r, sc in EVR[:, :2]]
        dy = at(s)[1]
        if st == cont.EVENT or st == cont.DONE:  # (a terminal event, or the arc's end)
            return ArcEnd(ArcPoint(end_row(st, n, EVR), s, y, dy), points)
        free = self.free(arc, (y, s), start.dq, dy)
        return ArcEnd(free.end, points + free.crossings)

    def free(self, arc: Any, begin: tuple, dq: np.ndarray, dy: np.ndarray) -> ArcEnd:
        """The first arc's free flight from ``begin = (y, s1)``, the state at the rest
        segment's end (a continued state, no new one), its keys' tangents seeded with the
        parameters' ``dq`` and the state's ``dy`` there: by method III (the numeric
        reference's: :class:`ReferenceRest`)."""
        y, s = begin
        return self.arc_end(arc, (y, s, False), arc_seeds(dq, dy), dq)

    def segment(self, rprm: np.ndarray, y0: np.ndarray, length: float) -> tuple:
        """The rest segment as the plain flight flies it (:func:`gravturn.flight.arcs.run_arc`
        with the code of the start from rest: one step from the arc's start, the events of
        the case and the caller located on it): ``(status, steps, its coefficients (4 x
        order + 1), s1, the state there, the events recorded)``."""
        prm, evt = arc_event_table(ev.build(self.events, series=True)[2], cont.REST, rprm,
                                   y0, 0.0, length)
        job = cont.make_job(0.0, length, self.tol, self.order, 1, np.ones(4), 8, True)
        with np.errstate(all="ignore"):
            st, n, B, s, x, z, u, w, EVR = cont.propagate(
                arc_kernel_address(cont.REST, self.order, prm), cont.REST, y0, prm, job, evt)
        self.left -= int(n)
        return (st, n, np.ascontiguousarray(B[0, :4]), float(s),
                np.array([x, z, u, w], dtype=float), EVR)


class ReferenceRest(RestArcs):
    """The numeric reference's :data:`~.multiarc.ArcFlyer` of a flight from rest: the first
    arc's rest segment as :class:`RestArcs` flies it -- the plain numeric flight flies it so
    too, one step of the series from rest, since the equations are singular at speed zero and
    no integrator starts there -- then that arc's free flight by DOP853 with the keys'
    columns from the segment's end ``s1`` (:func:`.reference_columns.fly_after_liftoff`, as
    after a rail or a kick), every later arc by ``later`` (:func:`.reference.arc_flyer`).

    Parameters
    ----------
    case, how, events, keys
        As :class:`RestArcs`'s (``how = (tol, max_steps)``: the series' and DOP853's
        tolerance, DOP853's rtol the plain flight's ``max(tol, MIN_RTOL)``).
    later : ArcFlyer
        The numeric reference's flyer of the arcs after the first.
    """

    def __init__(self, case: Case, how: tuple, events: Sequence, keys: Sequence[str],
                 later: Any):
        super().__init__(case, how, events, keys)
        self.later = later

    def __call__(self, k: int, arc: Any, y0: np.ndarray, start: ArcStart) -> ArcEnd:
        return self.later(k, arc, y0, start) if k > 0 else super().__call__(k, arc, y0, start)

    def free(self, arc: Any, begin: tuple, dq: np.ndarray, dy: np.ndarray) -> ArcEnd:
        return fly_after_liftoff(arc, begin, dq, dy, tol=self.tol, events=self.events)
