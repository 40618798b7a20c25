"""A stage's schedule intervals at every point of a sweep: :meth:`gravturn.Stage.intervals` on
arrays for points that differ in the stage's masses (its mass at ignition and propellant) but
not in its schedule -- the engine and attitude of each interval are the case's, the mass at
each interval's start and the exhaustion of the propellant each point's, with the same
operations.  A point whose propellant runs out in another interval than the case's flies
another flight plan: not one of the family's."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..model import Stage
from ..model.stage import SCHEDULE_QUANTITIES

__all__ = ["StageIntervals", "knot_free", "intervals_at"]


class StageIntervals(NamedTuple):
    """The intervals of one stage at ``k`` points.

    Attributes
    ----------
    starts : list of float
        Each interval's start, s after ignition.
    ends : list
        Each interval's end, s after ignition: the next start (a float), the exhaustion of the
        propellant for the last (an array, one a point).
    params : list of dict
        Each interval's engine and attitude at its start and their rates (the case's).
    masses : list of ndarray
        Each interval's mass at its start, kg, one a point.
    m_end : ndarray
        The mass at the exhaustion (``Stage.mass_at`` of the last end), kg.
    same : ndarray of bool
        The points whose propellant runs out in the case's last interval, and strictly after
        its start.
    """

    starts: list
    ends: list
    params: list
    masses: list
    m_end: np.ndarray
    same: np.ndarray


def knot_free(stage: Stage) -> tuple[str, ...]:
    """The engine and attitude quantities of ``stage`` that no schedule entry or pitch program
    gives: the vehicle's value holds over every interval (a point's own, where swept)."""
    return tuple(q for q in SCHEDULE_QUANTITIES
                 if all(getattr(e, q) is None for e in stage.schedule)
                 and not (stage.pitch and q == stage.pitch_angle))


def intervals_at(stage: Stage, st: dict, k: int) -> StageIntervals:
    """The intervals of ``stage`` (the case's: its schedule and its intervals' engines) at
    ``k`` points whose fields ``st`` are given (one value or an array: the masses at ignition
    ``m0``, the propellants, and the engine quantities no knot gives, :func:`knot_free`), as
    ``Stage.intervals`` and ``Stage.mass_at`` compute them.  The case is valid, so its last
    interval runs until the propellant is exhausted."""
    own = {q: st[q] for q in knot_free(stage)}
    m = np.broadcast_to(np.asarray(st["m0"], dtype=float), (k,))
    left = np.broadcast_to(np.asarray(st["propellant_mass"], dtype=float), (k,))
    same = np.ones(k, dtype=bool)
    starts, ends, params, masses = [], [], [], []
    base = stage.intervals()
    last = len(base) - 1
    with np.errstate(all="ignore"):
        for j, (ta, tb, p) in enumerate(base):
            p = {**p, **own}
            c, r = p["mass_flow"], p["mass_flow_rate"]
            starts.append(ta)
            params.append(p)
            masses.append(m)
            if j < last:
                # (Python floats where the flow has a knot: Stage.intervals' operations, a
                # square by pow)
                used = c * (tb - ta) + 0.5 * r * (tb - ta) ** 2
                same &= ~(used >= left)  # (not exhausted before the case's last interval)
                ends.append(tb)
                m, left = m - used, left - used
                continue
            s = 2.0 * left / (c + np.sqrt(np.maximum(c * c + 2.0 * r * left, 0.0)))
            t_exh = ta + s
            same &= t_exh > ta
            ends.append(t_exh)
            s = t_exh - ta  # (Stage.mass_at's: the time after the interval's start)
            m_end = m - c * s - 0.5 * r * s * s
    return StageIntervals(starts, ends, params, masses, m_end, same)
