"""Matching (the paper's eq 42): an ascending and a descending piecewise series meet at t2 while
the burn-out state meets the targets; Newton on the burn-out state and the free parameters.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from ..flight import Arc, Integration, run_arc
from ..simulation import simulate
from ..trajectory import FlightOutput, PhaseSpan, State, Status, Trajectory
from .burnout_map import BurnoutMap
from .newton import Newton
from .problem import Target, powered_end, target_residual

__all__ = ["PAIRINGS", "Match", "match", "matched_trajectory"]

#: The paper's six pairings "ascending+descending".
PAIRINGS = ("I+II", "II+I", "III+II", "II+III", "I+III", "III+I")

_WHY = {"start": "the series failed at the starting point",
        "derivative": "the series failed in a derivative",
        "singular": "singular Jacobian",
        "stalled": "the line search stalled"}


@dataclass(frozen=True, eq=False)
class Match:
    """The outcome of :func:`match`.

    Attributes
    ----------
    converged : bool
    reason : str
        Why it did not converge ('' if it did).
    p : numpy.ndarray
        The free parameters (of the last iterate).
    y1 : numpy.ndarray or None
        The burn-out state (x, z, u, w) of the last iterate.
    t2 : float or None
        The matching time.
    iterations : int
    residual : float or None
        The largest normalised mismatch or target miss (None where the iteration could not
        take a step).
    ascending : Trajectory or None
        Converged: the ascending flight, t0 to t2.
    descending : object or None
        Converged: the descending arc (:func:`gravturn.flight.run_arc`), t1 back to t2.
    """

    converged: bool
    reason: str
    p: np.ndarray
    y1: np.ndarray | None = None
    t2: float | None = None
    iterations: int = 0
    residual: float | None = None
    ascending: Trajectory | None = None
    descending: Any = None


def _scale(y: np.ndarray) -> np.ndarray:
    return np.maximum(np.abs(y), 1.0)


class _Matching:
    """The matching conditions of one problem: unknowns ``x = (Y1, p)``."""

    def __init__(self, bmap: BurnoutMap, desc_method: str, targets: Sequence[Target],
                 t2_frac: float, tol: float):
        self.bmap = bmap
        self.desc_method = desc_method
        self.targets = tuple(targets)
        self.t2_frac = t2_frac
        self.tol = tol

    def t2_for(self, p) -> float:
        """A matching time inside the arc that contains t1 (after any lift-off constraint
        change)."""
        t1 = self.bmap.t_cut(p)
        arc = self.bmap.arc_at(p, t1)
        lo = self.bmap.case.launch.t0 if arc is None else arc[2]
        return lo + self.t2_frac * (t1 - lo)

    def ascending(self, p, t2: float):
        """The ascending state at t2 (None if the flight stops before it) and its flight."""
        bm = self.bmap
        tr = simulate(bm.case_for(p), bm.method, tol=self.tol, t_end=t2, max_steps=bm.max_steps)
        if tr.status is not Status.CUTOFF:
            return None, tr
        return tr.end.as_array(), tr

    def descending(self, p, y1: np.ndarray, t2: float):
        """The descending state at t2 from the burn-out state ``y1`` (None if the series
        fails) and its arc."""
        t1 = self.bmap.t_cut(p)
        where = self.bmap.arc_at(p, t1)
        if where is None:
            return None, None
        prm, code, _ = where
        arc = run_arc(Integration(self.desc_method, self.tol, ground=False),
                      Arc(prm, t1, y1, t2, self.bmap.max_steps, code))
        if arc.status is not None:
            return None, arc
        return arc.y, arc

    def residual(self, x: np.ndarray):
        """(ascending minus descending at t2, scaled; the target misses), and t2."""
        y1, p = np.array(x[:4]), np.array(x[4:])
        t2 = self.t2_for(p)
        a, _ = self.ascending(p, t2)
        d, _ = self.descending(p, y1, t2)
        if a is None or d is None:
            return None, t2
        return np.concatenate([(a - d) / _scale(d), target_residual(self.targets, y1)]), t2


def match(bmap_asc: BurnoutMap, desc_method: str, targets: Sequence[Target], p0: Sequence[float],
          *, t2_frac: float = 0.5, tol: float = 1e-12, max_iter: int = 40,
          rtol: float = 1e-11) -> Match:
    """Solve the matching conditions (42) plus the targets by damped Newton
    (:class:`~gravturn.tpbvp.newton.Newton`).

    Unknowns: the burn-out state Y1 (4) and the free parameters p (k); equations: ascending minus
    descending state at t2 (4) and the k targets.  Starts from ``p0`` and the ascending
    burn-out state there.
    """
    p = np.array(p0, dtype=float)
    traj0 = bmap_asc.trajectory(p, full=True)
    s0 = bmap_asc.state(p)
    if traj0 is None or s0 is None:
        return Match(False, "no trajectory at the starting point", p)
    mt = _Matching(bmap_asc, desc_method, targets, t2_frac, tol)
    free = bmap_asc.free
    lo = np.concatenate([np.full(4, -np.inf), [f.lo for f in free]])
    hi = np.concatenate([np.full(4, np.inf), [f.hi for f in free]])
    nr = Newton(goal=rtol, max_iter=max_iter).solve(mt.residual, np.concatenate([s0, p]), lo, hi)
    y1, p, t2 = nr.x[:4], nr.x[4:], nr.extra
    if nr.failure in ("start", "derivative", "singular"):
        return Match(False, _WHY[nr.failure], p)
    res = nr.residual
    if nr.failure:
        return Match(False, _WHY[nr.failure], p, y1, t2, nr.iterations, res)
    if not nr.converged:
        return Match(False, f"residual {res:.3g} after {nr.iterations} iterations", p, y1, t2,
                     nr.iterations, res)
    _, asc = mt.ascending(p, t2)
    _, arc = mt.descending(p, y1, t2)
    return Match(True, "", p, y1, t2, nr.iterations, res, asc, arc)


def matched_trajectory(m: Match, bmap: BurnoutMap, desc_method: str) -> Trajectory:
    """The ascending flight (t0..t2) and the descending arc (t2..t1) of a converged match as
    one trajectory, ending at its burn-out (or cut-off) state."""
    asc, arc, t2, y1 = m.ascending, m.descending, m.t2, m.y1
    case = bmap.case_for(m.p)
    t1 = bmap.t_cut(m.p)
    piece = arc.piece
    end = State(float(t1), *(float(v) for v in y1), float(piece.mass(np.array([t1]))[0]))
    start = State(float(t2), *(float(v) for v in arc.y), float(piece.mass(np.array([t2]))[0]))
    out = asc.output
    phases = out.phases + (PhaseSpan(f"descending series (method {desc_method})", "descending",
                                     desc_method, start, end, arc.n_steps),)
    status = Status.BURNOUT if t1 >= powered_end(case) - 1e-9 else Status.CUTOFF
    return Trajectory(FlightOutput(
        method=f"{asc.method}+{desc_method}", tol=asc.tol, order=asc.order, status=status,
        stop_name="", t_start=asc.t_start, end=end, n_steps=asc.n_steps + arc.n_steps,
        pieces=out.pieces + (piece,), phases=phases,
        events=tuple((e.t, e.name, e.terminal) for e in asc.events if e.t <= t2), burnout=end,
        stage_burnouts=out.stage_burnouts, liftoff_figures=out.liftoff_figures,
        warnings=asc.warnings, message=f"matched at t2 = {t2:.6f} s"), case)
