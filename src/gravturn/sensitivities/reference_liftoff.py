"""The numeric reference's sensitivities of a flight that lifts off from a launch rail or
rises vertically to a pitch-over kick (``method="numeric"``): method III's chain rule of the
lift-off (:class:`.liftoff_arcs.LiftoffFlyer`: the motion of the release or kick time
:func:`~.liftoff_arcs.release_motion`, the kick's map :func:`~.liftoff_arcs.kick_map`, the
saltation into free flight) with every piece flown by DOP853.

The constrained phase (the rail, or the rise: a rail at 90 deg) is integrated with the keys'
tangent columns, the right-hand side the column kernel of the rail's formulation at order 1
(:func:`gravturn.series.formulations.rail`, flat or round; its coefficients of order 1 the
derivative ``S_j' = f_y S_j + f_p dp_j``, the direction's ``dp`` seeded too), as
:mod:`.reference_columns` flies a free arc; its end is located as the plain numeric flight
locates it (:mod:`gravturn.flight.arcs`): the release (the distance along the rail or the
speed) or the kick speed by a DOP853 event of the same function
(:func:`gravturn._reference.rail_event`), a kick at a time at the end of the integration;
on the rail the ground and the case's and the caller's events are located, no path angle
(the rail's) and no speed-zero guard; in the standard atmosphere layer by layer.  The free
flight after it starts from the saltated columns at the release's local time
(:func:`.reference_columns.fly_columns`, a new state there), and so does every later arc.

Tolerances: those of :func:`.reference_columns.column_atol` for the rail's formulation.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from .._reference import rail_event
from ..dynamics import I_T0, layered_prm
from ..flight.launch import rail_prm
from ..model import Case
from ..series.job import RAIL
from ..series.kernels import arc_code, rate
from .liftoff_arcs import LiftoffFlyer, liftoff_jacobian, stop_row
from .liftoff_keys import LiftoffChain
from .multiarc import ArcEnd, ArcStart, arc_seeds
from .reference_columns import Pieces, fly_after_liftoff, fly_columns, fly_pieces
from .tangent_flight import params_of

__all__ = ["ReferenceLiftoff", "reference_liftoff_jacobian"]


def reference_liftoff_jacobian(case: Case, names: Sequence[str], tol: float,
                               events: Sequence = ()) -> tuple:
    """:func:`.liftoff_arcs.liftoff_jacobian` by the numeric reference, every arc flown by
    :class:`ReferenceLiftoff`.

    Parameters
    ----------
    case : Case
        A launch from a rail, or a vertical rise and kick; one stage or several.
    names : sequence of str
        The canonical keys (:func:`~.keys.check_wrt`).
    tol : float
        DOP853's tolerance (module docstring).
    events : sequence of Event
        The case's and the caller's events.

    Returns
    -------
    units : tuple of str
        The unit of each key.
    end : int
        The event-table row of the terminal event that ended the flight, or -1.
    jacobian : ndarray, shape (nq, len(names))
        ``d(quantity)/d(key)`` of :data:`~.endpoint.QUANTITIES` (and on a round earth the
        orbit rows) at the end.
    points : list of EventPoint
        The same at every located event, in time order.

    Raises
    ------
    InputError
        A key that ramps the engine during the lift-off, or a rail or rise not left within
        the first burn of several arcs (:class:`~.liftoff_arcs.LiftoffFlyer`).
    IntegrationError
        DOP853 failed.
    """
    def flyer(case: Case, lift: LiftoffChain, events: Sequence, alone: bool,
              keys: Sequence[str]) -> ReferenceLiftoff:
        return ReferenceLiftoff(case, lift, events, alone, keys, tol=tol)
    return liftoff_jacobian(case, names, tol, 0, events, flyer=flyer)


class ReferenceLiftoff(LiftoffFlyer):
    """The numeric reference's :class:`~.liftoff_arcs.LiftoffFlyer` (module docstring): the
    constrained phase by :func:`.reference_columns.fly_pieces`, the free flights by
    :func:`.reference_columns.fly_columns`.

    Parameters
    ----------
    case, lift, events, alone, keys
        As :class:`~.liftoff_arcs.LiftoffFlyer`'s.
    tol : float
        DOP853's tolerance (its rtol as the plain flight's, ``max(tol, MIN_RTOL)``).
    """

    def __init__(self, case: Case, lift: LiftoffChain, events: Sequence, alone: bool,
                 keys: Sequence[str] = (), *, tol: float):
        super().__init__(case, lift, events, alone, keys)
        self.tol = tol

    def later(self, k: int, arc: Any, y0: np.ndarray, start: ArcStart) -> ArcEnd:
        return fly_columns(k, arc, y0, start, tol=self.tol, events=self.events)

    def free(self, arc: Any, begin: tuple, dq: np.ndarray, dy: np.ndarray) -> ArcEnd:
        return fly_after_liftoff(arc, begin, dq, dy, tol=self.tol, events=self.events)

    def constrained(self, arc: Any, y0: np.ndarray, start: ArcStart) -> tuple:
        form, la, lift = self.form, self.launch, self.lift
        rprm = rail_prm(arc.prm, form.gamma_deg, la.x0, la.z0)
        stop = stop_row(form)
        t0 = arc.prm[I_T0]
        t_stop = arc.t_b if stop is not None else min(arc.t_b, la.t0 + form.kick_time)
        stops = () if stop is None else (rail_event(stop[0], stop[1], 1.0, rprm),)
        seeds, dyT = arc_seeds(start.dq, start.dy, {"cr": lift.d_cr, "sr": lift.d_sr})(
            params_of(arc_code(RAIL, rprm)))

        def rail_f(s: float, y: np.ndarray) -> np.ndarray:
            # (the standard atmosphere: the right-hand side in the layer of the point)
            return rate(RAIL, s, y, layered_prm(rprm, float(y[1])))
        how = Pieces(RAIL, rprm, seeds, self.tol, self.events, stops, rail_f)
        end, points, released = fly_pieces(how, (la.t0 - t0, y0, dyT), t_stop - t0)
        kicked = stop is None and end.row < 0 and la.t0 + form.kick_time <= arc.t_b
        return rprm, released or kicked, end, points
