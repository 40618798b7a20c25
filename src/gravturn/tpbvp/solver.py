"""Solving the two-point problem: envelope, roots, matching (the paper's eq 42) and shooting.

* :class:`BurnoutMap` -- the burn-out state as a function of the free parameter(s), by any method.
* :func:`envelope` -- the range of a burn-out quantity over one free parameter: a scan, then each
  extremum refined by a bounded optimiser (scipy ``minimize_scalar``).
* :func:`envelope2` -- the same over two free parameters: a grid, then each interior extremum
  refined by a bounded optimiser (scipy ``minimize``).
* :func:`solve` -- all roots in range: brackets from the scan, Brent for each, then every root
  solved *by matching* an ascending and a descending piecewise series at t2 (Newton on the free
  burn-out components and p) and cross-checked by shooting with the numerical integrator.
  k targets with k free parameters: a coarse grid for starting points, then damped Newton.

An unconverged iterate is never returned as a solution: it is a ``NOT_CONVERGED`` status with
its numbers.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from ..errors import InputError, LaunchError
from ..flight import run_arc
from ..model import Case
from ..simulate import simulate
from ..trajectory import Phase, State, Status, Trajectory
from .bound import Bound, physical_bound
from .problem import (FreeParameter, Target, apply_free, check_free_ranges, powered_end,
                      quantity, solvable, target_residual, wrap_deg)

__all__ = ["BurnoutMap", "Envelope", "envelope", "Envelope2", "envelope2", "solve", "Solution",
           "TPBVPResult", "TPBVPStatus", "PAIRINGS", "match"]

#: The paper's six pairings "ascending+descending".
PAIRINGS = ("I+II", "II+I", "III+II", "II+III", "I+III", "III+I")


class TPBVPStatus(enum.Enum):
    """Outcome of a two-point problem; the value is the message."""

    SOLVED = "solved: the target is reached"
    INFEASIBLE = "infeasible: the target is outside the range achievable over the free parameter"
    NOT_CONVERGED = "not converged: a root was bracketed but the solver did not converge"
    #: The search found no solution and nothing proves there is none: a search over several
    #: free parameters (a grid and Newton from its best points), or a scan in which flights
    #: were ended by the computation (step budget, step collapse, non-finite values) rather
    #: than by the physics, so that the envelope is not known.
    NOT_FOUND = "not found: the search found no solution, and none is proven impossible"

    @property
    def code(self) -> str:
        return self.name.lower()


# ------------------------------------------------------------------------------------------


class BurnoutMap:
    """Burn-out (or cut-off) state as a function of the free parameters.

    ``state(p)`` returns (x, z, u, w) at the end of the powered flight, or None where the
    parameter admits no trajectory (a refused launch) or the flight ends early (ground impact,
    speed zero ...).  With ``cutoff`` free, one trajectory serves every p through its dense
    output.
    """

    def __init__(self, case: Case, free: Sequence[FreeParameter], *, method: str = "III",
                 tol: float = 1e-12, max_steps: int = 100_000):
        self.case = case
        self.free = tuple(free)
        self.method = method
        self.tol = tol
        self.max_steps = max_steps
        self.t_powered = powered_end(case)
        self._cut_traj: dict[tuple, Trajectory | None] = {}
        self.notes: list[str] = []
        #: flights ended by the computation, not the physics (status name -> count): where
        #: they are, the map is unknown, and no target is proven unreachable
        self.unfinished: dict[str, int] = {}

    def case_for(self, p: Sequence[float]) -> Case:
        c = self.case
        for fp, v in zip(self.free, p):
            if fp.name != "cutoff":
                c = apply_free(c, fp.name, v)
        return c

    def t_cut(self, p: Sequence[float]) -> float:
        for fp, v in zip(self.free, p):
            if fp.name == "cutoff":
                return float(v)
        return self.t_powered

    def trajectory(self, p: Sequence[float], *, full: bool = False) -> Trajectory | None:
        """The flight for parameters ``p`` (to the cut-off, or the whole powered flight)."""
        try:
            c = self.case_for(p)
        except InputError:
            return None
        t_end = self.t_powered if full else self.t_cut(p)
        key = tuple(v for fp, v in zip(self.free, p) if fp.name != "cutoff") + (t_end,)
        if key in self._cut_traj:
            return self._cut_traj[key]
        try:
            traj = simulate(c, self.method, tol=self.tol, max_steps=self.max_steps,
                            t_end=None if t_end >= c.t_final else t_end)
        except (LaunchError, InputError) as e:
            if not self.notes or str(e) not in self.notes[-1]:
                self.notes.append(f"no trajectory for {_pstr(self.free, p)}: {e}")
            traj = None
        if traj is not None and traj.status in _UNFINISHED:
            k = traj.status.name.lower()
            self.unfinished[k] = self.unfinished.get(k, 0) + 1
        if len(self._cut_traj) > 4096:
            self._cut_traj.clear()
        self._cut_traj[key] = traj
        return traj

    def unfinished_text(self) -> str:
        """What ended flights early without a physical reason, e.g. "3 flights ended by
        max_steps (the step budget max_steps = 1)"; empty if none."""
        if not self.unfinished:
            return ""
        parts = []
        for k, n in sorted(self.unfinished.items()):
            why = {"max_steps": f"the step budget max_steps = {self.max_steps}",
                   "step_collapse": "the step size collapsed",
                   "nonfinite": "a non-finite value",
                   "integrator_failed": "DOP853 failed"}.get(k, k)
            parts.append(f"{n} flight{'s' if n != 1 else ''} ended by {k} ({why})")
        return ", ".join(parts)

    def state(self, p: Sequence[float]) -> np.ndarray | None:
        t_cut = self.t_cut(p)
        has_cut = any(fp.name == "cutoff" for fp in self.free)
        traj = self.trajectory(p, full=has_cut)
        if traj is None:
            return None
        if has_cut:
            if traj.status.reached_end or t_cut < traj.t_end:
                if t_cut <= traj.t_end:
                    return traj(t_cut).as_array()
            return None
        if not traj.status.reached_end:
            return None
        return traj.end.as_array()

    def value(self, p: Sequence[float], name: str) -> float:
        s = self.state(p)
        return math.nan if s is None else quantity(name, s)

    def arc_at(self, p: Sequence[float], t1: float):
        """(parameters, kernel override, start time) of the arc of the flight that contains the
        burn-out (or cut-off) time ``t1``: where the descending solution lives."""
        from ..series import continuation as cont
        traj = self.trajectory(p, full=True)
        if traj is None:
            return None
        best = None
        for pc in traj.pieces:
            lo = min(pc.t_a, pc.t_b)
            if lo < t1:
                best = pc
        if best is None:
            return None
        return best.prm, (cont.RAIL if best.rail else None), min(best.t_a, best.t_b)


#: Ends of a flight made by the computation, not by the physics.
_UNFINISHED = (Status.MAX_STEPS, Status.STEP_COLLAPSE, Status.NONFINITE,
               Status.INTEGRATOR_FAILED)


def _pstr(free, p) -> str:
    return ", ".join(f"{fp.name} = {v:.10g} {fp.unit}" for fp, v in zip(free, p))


# ------------------------------------------------------------------------------------------


@dataclass
class Envelope:
    """Range of a burn-out quantity over one free parameter."""

    quantity: str
    free: FreeParameter
    min: float | None
    max: float | None
    argmin: float | None
    argmax: float | None
    p: np.ndarray
    q: np.ndarray
    notes: list[str] = field(default_factory=list)
    #: flights of the scan ended by the computation (step budget, step collapse, non-finite
    #: value), not by the physics: status name -> count; where there are any, an empty
    #: envelope proves nothing
    unfinished: dict[str, int] = field(default_factory=dict)

    @property
    def admissible(self) -> int:
        return int(np.sum(np.isfinite(self.q)))

    def contains(self, value: float) -> bool:
        return self.min is not None and self.min <= value <= self.max

    def __repr__(self) -> str:
        """At most 6 lines of 100 characters: the quantity, the range, min and max."""
        from ..display import envelope_repr
        return envelope_repr(self)

    def _repr_html_(self) -> str:
        """A compact table for Jupyter (:func:`gravturn.display.envelope_html`)."""
        from ..display import envelope_html
        return envelope_html(self)

    def to_dict(self, *, samples: bool = False) -> dict[str, Any]:
        d = {"quantity": self.quantity, "free": self.free.name, "range": [self.free.lo, self.free.hi],
             "min": self.min, "max": self.max, "argmin": self.argmin, "argmax": self.argmax,
             "points": int(self.p.size), "admissible_points": self.admissible, "notes": self.notes}
        if samples:
            d["samples"] = {"p": self.p.tolist(),
                            "q": [None if not math.isfinite(v) else v for v in self.q]}
        return d


@dataclass
class _Scan:
    """Samples of a burn-out quantity over a free parameter, with the admissible edges found
    by bisection and the local extrema refined (``q`` is NaN where no trajectory reaches the
    end; path angles are unwrapped along each admissible run)."""

    p: np.ndarray
    q: np.ndarray
    extrema: list          # (p, q, "min" | "max") refined interior local extrema
    notes: list


def _scan(bmap: BurnoutMap, fp: FreeParameter, name: str, points: int) -> _Scan:
    from scipy.optimize import minimize_scalar

    notes: list[str] = []
    ps = list(np.linspace(fp.lo, fp.hi, int(points)))
    case = bmap.case
    if fp.name == "launch_angle" and case.launch.mode == "rest":
        from ..flight import rest_direction
        v = case.vehicle
        try:
            gs = math.degrees(rest_direction(_rest_probe(case), v.thrust, v.alpha_deg, v.eps_deg))
        except (LaunchError, InputError):
            gs = None
        if gs is not None and fp.lo <= gs <= fp.hi:
            ps.append(gs)
            notes.append(f"a start from rest admits only gamma* = {gs:.6f} deg; other launch "
                         f"angles need a rail ([launch] rail_length or rail_release_speed)")
        else:
            notes.append("a start from rest admits only gamma*, which is outside the range")
    ps = np.array(sorted(set(ps)))
    qs = np.array([bmap.value([p], name) for p in ps])
    # admissible/inadmissible transitions: bisect to the edge and keep its admissible end
    extra_p, extra_q = [], []
    width = fp.width
    for i in range(ps.size - 1):
        ok_a, ok_b = math.isfinite(qs[i]), math.isfinite(qs[i + 1])
        if ok_a == ok_b or (fp.name == "launch_angle" and case.launch.mode == "rest"):
            continue
        good, bad = (ps[i], ps[i + 1]) if ok_a else (ps[i + 1], ps[i])
        for _ in range(60):
            if abs(good - bad) <= 1e-12 * max(width, 1.0):
                break
            mid = 0.5 * (good + bad)
            if math.isfinite(bmap.value([mid], name)):
                good = mid
            else:
                bad = mid
        extra_p.append(good)
        extra_q.append(bmap.value([good], name))
    if extra_p:
        ps = np.concatenate([ps, extra_p])
        qs = np.concatenate([qs, extra_q])
        order = np.argsort(ps)
        ps, qs = ps[order], qs[order]
        notes.append(f"{len(extra_p)} edge(s) of the admissible range located by bisection "
                     f"(beyond them the flight does not reach the end of the powered flight)")
    if name == "gamma1":
        qs = _unwrap_runs(qs)
    # refine interior local extrema of each admissible run
    extrema = []
    ok = np.isfinite(qs)
    for i in range(1, ps.size - 1):
        if not (ok[i - 1] and ok[i] and ok[i + 1]):
            continue
        for kind, sense in (("max", -1.0), ("min", 1.0)):
            if sense * qs[i] <= sense * qs[i - 1] and sense * qs[i] <= sense * qs[i + 1] and \
                    not (qs[i] == qs[i - 1] == qs[i + 1]):
                ref_q = qs[i]

                def f(p, s=sense):
                    v = bmap.value([p], name)
                    if not math.isfinite(v):
                        return math.inf
                    if name == "gamma1":
                        v = ref_q + wrap_deg(v - ref_q)
                    return s * v
                r = minimize_scalar(f, bounds=(ps[i - 1], ps[i + 1]), method="bounded",
                                    options={"xatol": 1e-12 * max(width, 1.0), "maxiter": 300})
                if math.isfinite(r.fun) and r.fun < sense * qs[i]:
                    extrema.append((float(r.x), float(sense * r.fun), kind))
                else:
                    extrema.append((float(ps[i]), float(qs[i]), kind))
    return _Scan(ps, qs, extrema, notes)


def _unwrap_runs(q: np.ndarray) -> np.ndarray:
    out = q.copy()
    i = 0
    while i < q.size:
        if not math.isfinite(q[i]):
            i += 1
            continue
        j = i
        while j + 1 < q.size and math.isfinite(q[j + 1]):
            j += 1
        out[i:j + 1] = np.degrees(np.unwrap(np.radians(q[i:j + 1])))
        i = j + 1
    return out


def _rest_probe(case: Case) -> Case:
    """The case with no launch angle (gamma* is then computed, not checked)."""
    import dataclasses
    la = dataclasses.replace(case.launch, gamma_deg=None)
    return case.replace(launch=la)


def _envelope_from(scan: _Scan, fp: FreeParameter, name: str) -> Envelope:
    ok = np.isfinite(scan.q)
    notes = list(scan.notes)
    if not ok.any():
        return Envelope(name, fp, None, None, None, None, scan.p, scan.q,
                        notes + [f"no admissible trajectory reaches the end of the powered flight "
                                 f"over {fp}"])
    cand_p = list(scan.p[ok]) + [e[0] for e in scan.extrema]
    cand_q = list(scan.q[ok]) + [e[1] for e in scan.extrema]
    i_min, i_max = int(np.argmin(cand_q)), int(np.argmax(cand_q))
    if name == "gamma1" and (cand_q[i_max] > 180.0 or cand_q[i_min] <= -180.0):
        notes.append("gamma1 is unwrapped along the scan (continuous through +-180 deg): the "
                     "achievable arc runs from min to max")
    return Envelope(name, fp, float(cand_q[i_min]), float(cand_q[i_max]), float(cand_p[i_min]),
                    float(cand_p[i_max]), scan.p, scan.q, notes)


def envelope(case: Case, free: FreeParameter, name: str, *, method: str = "III",
             tol: float = 1e-12, points: int = 201, bmap: BurnoutMap | None = None,
             max_steps: int = 100_000) -> Envelope:
    """The range of burn-out quantity ``name`` over ``free``: a scan of ``points`` values, the
    edges of the admissible range located by bisection and every local extremum refined by a
    bounded optimiser."""
    if not isinstance(points, (int, np.integer)) or not 3 <= points <= 100_000:
        raise InputError("points", points, "an integer 3 <= points <= 100000")
    bmap = bmap or BurnoutMap(case, [free], method=method, tol=tol, max_steps=max_steps)
    scan = _scan(bmap, free, name, points)
    env = _envelope_from(scan, free, name)
    env.unfinished = dict(bmap.unfinished)
    if bmap.unfinished:
        raise_ = "; raise max_steps (--max-steps)" if "max_steps" in bmap.unfinished else ""
        if env.min is None:
            env.notes.insert(0, f"no flight reached the end, and the computation ended some: "
                             f"{bmap.unfinished_text()}; nothing is proven" + raise_)
        else:
            env.notes.insert(0, f"incomplete: the computation ended {bmap.unfinished_text()}; "
                             f"min and max are over the other flights only, and the edges "
                             f"found need not be physical" + raise_)
    env.notes = list(dict.fromkeys(env.notes + bmap.notes[:3]))
    env._scan = scan  # type: ignore[attr-defined]
    return env



#: Largest grid of a two-parameter envelope, points per axis (``points**2`` flights at most).
MAX_GRID_POINTS = 101


@dataclass(frozen=True, eq=False)
class Envelope2:
    """Range of a burn-out quantity over two free parameters, sampled on a grid.

    Attributes
    ----------
    quantity : str
        The burn-out quantity (x1, z1, u1, w1, v1, gamma1), SI units (m, m/s, deg).
    free : tuple of FreeParameter
        The two free parameters (a, b).
    a, b : numpy.ndarray
        The grid axes: ``points`` evenly spaced values of each range, ends included.
    q : numpy.ndarray
        ``q[i, j]`` is the quantity at ``(a[i], b[j])``; NaN where no admissible trajectory
        reaches the end of the powered flight.
    min, max : float or None
        The smallest and largest value found (None if no grid point is admissible): the grid's
        extremum, refined by a bounded optimiser where it is interior.
    argmin, argmax : tuple of float or None
        Where they are, ``(a, b)``.
    refined : dict
        ``{"min": bool, "max": bool}``: whether the extremum is the optimiser's (interior) or
        a grid point's (on the edge of the range or of the admissible region).
    notes : tuple of str
    unfinished : dict
        Flights ended by the computation (step budget, step collapse, non-finite value), not
        by the physics: status name -> count; where there are any, an empty grid proves
        nothing.
    """

    quantity: str
    free: tuple
    a: np.ndarray
    b: np.ndarray
    q: np.ndarray
    min: float | None
    max: float | None
    argmin: tuple | None
    argmax: tuple | None
    refined: dict = field(default_factory=dict)
    notes: tuple = ()
    unfinished: dict = field(default_factory=dict)

    @property
    def points(self) -> tuple[int, int]:
        """Grid points per axis, ``(len(a), len(b))``."""
        return int(self.a.size), int(self.b.size)

    @property
    def admissible(self) -> int:
        """Grid points whose flight reaches the end of the powered flight."""
        return int(np.sum(np.isfinite(self.q)))

    def contains(self, value: float) -> bool:
        """Whether ``value`` lies between the smallest and largest value found."""
        return self.min is not None and self.min <= value <= self.max

    def _where(self, ab) -> str:
        fa, fb = self.free
        return f"{fa.name} = {ab[0]:.8g} {fa.unit}, {fb.name} = {ab[1]:.8g} {fb.unit}"

    def report(self) -> str:
        """The text report: the grid and its admissible count, max and min with where they are,
        the notes."""
        from .problem import QUANTITIES
        u = QUANTITIES[self.quantity]
        fa, fb = self.free
        n1, n2 = self.points
        lines = [f"envelope of {self.quantity} at burn-out [{u}] over {fa} and {fb}",
                 f"  grid: {n1} x {n2} = {n1 * n2} points, {self.admissible} admissible"]
        if self.max is not None:
            for k in ("max", "min"):
                how = "refined" if self.refined.get(k) else "grid point"
                lines.append(f"  {k}: {getattr(self, k):.10g} {u} at "
                             f"{self._where(getattr(self, 'arg' + k))} ({how})")
        else:
            lines.append("  no admissible grid point")
        lines += [f"  note: {n}" for n in self.notes]
        return "\n".join(lines)

    def __repr__(self) -> str:
        """At most 6 lines of 100 characters: the quantity, the grid, min and max."""
        from ..display import envelope2_repr
        return envelope2_repr(self)

    def _repr_html_(self) -> str:
        """A compact table for Jupyter (:func:`gravturn.display.envelope2_html`)."""
        from ..display import envelope2_html
        return envelope2_html(self)

    def to_dict(self, *, samples: bool = False) -> dict[str, Any]:
        """A JSON-ready dict; with ``samples`` the grid axes and values (null where
        inadmissible)."""
        fa, fb = self.free
        d = {"quantity": self.quantity, "free": [fa.name, fb.name],
             "range": [[fa.lo, fa.hi], [fb.lo, fb.hi]], "min": self.min, "max": self.max,
             "argmin": None if self.argmin is None else list(self.argmin),
             "argmax": None if self.argmax is None else list(self.argmax),
             "refined": dict(self.refined), "points": list(self.points),
             "admissible_points": self.admissible, "notes": list(self.notes),
             "unfinished": dict(self.unfinished)}
        if samples:
            d["samples"] = {"a": self.a.tolist(), "b": self.b.tolist(),
                            "q": [[v if math.isfinite(v) else None for v in row]
                                  for row in self.q.tolist()]}
        return d


def envelope2(case: Case, free: Sequence[FreeParameter], name: str, *, method: str = "III",
              tol: float = 1e-12, points: int = 21, max_steps: int = 100_000) -> Envelope2:
    """The range of burn-out quantity ``name`` over two free parameters: a ``points`` x
    ``points`` grid, then each extremum that is interior (its 3 x 3 neighbourhood admissible)
    refined by a bounded optimiser (scipy ``minimize``, Powell, within the neighbouring grid
    cells); an extremum on an edge is the grid point's."""
    from scipy.optimize import minimize

    if isinstance(points, bool) or not isinstance(points, (int, np.integer)) \
            or not 3 <= points <= MAX_GRID_POINTS:
        raise InputError("points", points,
                         f"an integer 3 <= points <= {MAX_GRID_POINTS} (per free parameter)")
    fa, fb = free
    bmap = BurnoutMap(case, [fa, fb], method=method, tol=tol, max_steps=max_steps)
    a = np.linspace(fa.lo, fa.hi, int(points))
    b = np.linspace(fb.lo, fb.hi, int(points))
    q = np.array([[bmap.value([x, y], name) for y in b] for x in a], dtype=float)
    ok = np.isfinite(q)
    notes: list[str] = []
    if name == "gamma1":
        notes.append("gamma1 is the principal value (-180, 180] deg at each grid point")
    ext: dict[str, tuple] = {}
    refined: dict[str, bool] = {}
    if not ok.any():
        notes.append(f"no admissible trajectory reaches the end of the powered flight over "
                     f"{fa} and {fb}")
    else:
        n1, n2 = q.shape
        for kind, sense in (("min", 1.0), ("max", -1.0)):
            qq = np.where(ok, sense * q, np.inf)
            i, j = np.unravel_index(int(np.argmin(qq)), q.shape)
            best = (float(q[i, j]), float(a[i]), float(b[j]))
            interior = 0 < i < n1 - 1 and 0 < j < n2 - 1 and ok[i - 1:i + 2, j - 1:j + 2].all()
            refined[kind] = False
            if interior:
                ref_q = best[0]

                def f(p, s=sense):
                    v = bmap.value(p, name)
                    if not math.isfinite(v):
                        return math.inf
                    if name == "gamma1":
                        v = ref_q + wrap_deg(v - ref_q)
                    return s * v
                r = minimize(f, [a[i], b[j]], method="Powell",
                             bounds=[(a[i - 1], a[i + 1]), (b[j - 1], b[j + 1])],
                             options={"xtol": 1e-10, "ftol": 1e-14, "maxfev": 400})
                if math.isfinite(r.fun) and r.fun < sense * best[0]:
                    x, y = (float(v) for v in np.clip(r.x, [a[i - 1], b[j - 1]],
                                                      [a[i + 1], b[j + 1]]))
                    v = bmap.value([x, y], name)
                    if math.isfinite(v) and sense * v <= sense * best[0]:
                        best, refined[kind] = (float(v), x, y), True
            else:
                where = ("on the edge of the range" if not (0 < i < n1 - 1 and 0 < j < n2 - 1)
                         else "next to an inadmissible grid point")
                notes.append(f"the {kind} is {where}: the grid point's value (not refined)")
            ext[kind] = best
    unfinished = dict(bmap.unfinished)
    if unfinished:
        raise_ = "; raise max_steps (--max-steps)" if "max_steps" in unfinished else ""
        notes.insert(0, (f"no flight reached the end, and the computation ended some: "
                         f"{bmap.unfinished_text()}; nothing is proven" if not ext else
                         f"incomplete: the computation ended {bmap.unfinished_text()}; min and "
                         f"max are over the other grid points only") + raise_)
    notes = list(dict.fromkeys(notes + bmap.notes[:3]))
    mn, mx = ext.get("min"), ext.get("max")
    return Envelope2(name, (fa, fb), a, b, q, None if mn is None else mn[0],
                     None if mx is None else mx[0], None if mn is None else mn[1:],
                     None if mx is None else mx[1:], refined, tuple(notes), unfinished)


# ------------------------------------------------------------------------------------------


@dataclass
class Solution:
    """One solution of the two-point problem."""

    free: dict[str, float]
    burnout: State
    trajectory: Trajectory
    t2: float | None
    pairing: str
    iterations: int
    matching_residual: float
    reference_free: dict[str, float] | None = None

    def to_dict(self) -> dict[str, Any]:
        return {"free": self.free, "burnout": self.burnout.to_dict(), "t2": self.t2,
                "pairing": self.pairing, "iterations": self.iterations,
                "matching_residual": self.matching_residual,
                "reference_free": self.reference_free}


@dataclass
class TPBVPResult:
    """Outcome of :func:`gravturn.solve`: a status, the solutions, the envelope and the bound."""

    status: TPBVPStatus
    targets: tuple[Target, ...]
    free: tuple[FreeParameter, ...]
    solutions: list[Solution]
    envelope: Envelope | None
    bound: Bound | None
    pairing: str
    message: str
    failures: list[dict[str, Any]] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    recipe: Any = None

    @property
    def verdict(self) -> str:
        """The answer in one sentence."""
        if self.status is TPBVPStatus.SOLVED:
            n = len(self.solutions)
            return f"feasible: {n} solution{'s' if n != 1 else ''}"
        if self.status is TPBVPStatus.NOT_CONVERGED:
            return f"not converged: {self.message}"
        if self.status is TPBVPStatus.NOT_FOUND:
            return f"not found: {self.message}"
        return f"infeasible: {self.message}"

    def __repr__(self) -> str:
        """At most 6 lines of 100 characters: the status, the verdict, the solutions."""
        from ..display import solve_repr
        return solve_repr(self)

    def _repr_html_(self) -> str:
        """A compact table for Jupyter (:func:`gravturn.display.solve_html`)."""
        from ..display import solve_html
        return solve_html(self)

    def to_dict(self) -> dict[str, Any]:
        env = self.envelope.to_dict() if self.envelope is not None else None
        return {"status": self.status.code, "verdict": self.verdict, "message": self.message,
                "targets": [{"quantity": t.quantity, "value": t.value} for t in self.targets],
                "free": [{"name": f.name, "range": [f.lo, f.hi]} for f in self.free],
                "pairing": self.pairing,
                "solutions": [s.to_dict() for s in self.solutions],
                "envelope": env, "bound": None if self.bound is None else self.bound.to_dict(),
                "failures": self.failures,
                "notes": self.notes,
                "recipe": self.recipe.to_dict() if self.recipe is not None else None}


# ------------------------------------------------------------------------------------------
# matching (eq 42)


def _scale(y: np.ndarray) -> np.ndarray:
    return np.maximum(np.abs(y), 1.0)


def _t2_for(bmap: BurnoutMap, p, t1: float, frac: float) -> float:
    """A matching time inside the arc that contains t1 (after any lift-off constraint change)."""
    arc = bmap.arc_at(p, t1)
    lo = bmap.case.launch.t0 if arc is None else arc[2]
    return lo + frac * (t1 - lo)


def match(bmap_asc: BurnoutMap, desc_method: str, targets: Sequence[Target], p0: Sequence[float],
          *, t2_frac: float = 0.5, tol: float = 1e-12, max_iter: int = 40,
          rtol: float = 1e-11) -> dict[str, Any]:
    """Solve the matching conditions (42) plus the targets by Newton.

    Unknowns: the burn-out state Y1 (4) and the free parameters p (k); equations: ascending minus
    descending state at t2 (4) and the k targets.  Returns a dict with ``converged``, ``p``,
    ``y1``, ``t2``, ``iterations``, ``residual`` and the pieces of the two series.
    """
    free = bmap_asc.free
    k = len(free)
    p = np.array(p0, dtype=float)
    traj0 = bmap_asc.trajectory(p, full=True)
    s0 = bmap_asc.state(p)
    if traj0 is None or s0 is None:
        return {"converged": False, "reason": "no trajectory at the starting point", "p": p}
    y1 = s0.copy()

    def t1_of(pp):
        return bmap_asc.t_cut(pp)

    def asc_state(pp, t2):
        c = bmap_asc.case_for(pp)
        tr = simulate(c, bmap_asc.method, tol=tol, t_end=t2, max_steps=bmap_asc.max_steps)
        if tr.status is not Status.CUTOFF:
            return None, tr
        return tr.end.as_array(), tr

    def desc(pp, yy, t2):
        where = bmap_asc.arc_at(pp, t1_of(pp))
        if where is None:
            return None, None
        prm, code, _ = where
        arc = run_arc(desc_method, prm, t1_of(pp), yy, t2, tol=tol, max_steps=bmap_asc.max_steps,
                      ground=False, code=code)
        if arc.status is not None:
            return None, arc
        return arc.y, arc

    def residual(pp, yy):
        t1 = t1_of(pp)
        t2 = _t2_for(bmap_asc, pp, t1, t2_frac)
        a, _ = asc_state(pp, t2)
        d, _ = desc(pp, yy, t2)
        if a is None or d is None:
            return None, t2
        return np.concatenate([(a - d) / _scale(d), target_residual(targets, yy)]), t2

    r, t2 = residual(p, y1)
    if r is None:
        return {"converged": False, "reason": "the series failed at the starting point", "p": p}
    it = 0
    for it in range(1, max_iter + 1):
        if float(np.max(np.abs(r))) <= rtol and it > 1:
            break
        n = 4 + k
        J = np.empty((n, n))
        hy = 1e-7 * _scale(y1)
        hp = np.array([1e-7 * max(fp.width, 1e-3) for fp in free])
        for j in range(4):
            yj = y1.copy()
            yj[j] += hy[j]
            rj, _ = residual(p, yj)
            if rj is None:
                return {"converged": False, "reason": "the series failed in a derivative", "p": p}
            J[:, j] = (rj - r) / hy[j]
        for j in range(k):
            pj = p.copy()
            step = hp[j] if pj[j] + hp[j] <= free[j].hi else -hp[j]
            pj[j] += step
            rj, _ = residual(pj, y1)
            if rj is None:
                return {"converged": False, "reason": "the series failed in a derivative", "p": p}
            J[:, 4 + j] = (rj - r) / step
        try:
            delta = np.linalg.lstsq(J, -r, rcond=None)[0]
        except np.linalg.LinAlgError:
            return {"converged": False, "reason": "singular Jacobian", "p": p, "iterations": it}
        lam = 1.0
        norm0 = float(np.max(np.abs(r)))
        accepted = False
        for _ in range(30):
            y_new = y1 + lam * delta[:4]
            p_new = np.clip(p + lam * delta[4:], [f.lo for f in free], [f.hi for f in free])
            r_new, t2_new = residual(p_new, y_new)
            if r_new is not None and float(np.max(np.abs(r_new))) < norm0 * (1 - 1e-4 * lam) \
                    or (r_new is not None and norm0 < 1e-300):
                accepted = True
                break
            lam *= 0.5
        if not accepted:
            if norm0 <= rtol:  # already converged: rounding prevents any further decrease
                break
            return {"converged": False, "reason": "the line search stalled", "p": p, "y1": y1,
                    "iterations": it, "residual": norm0, "t2": t2}
        y1, p, r, t2 = y_new, p_new, r_new, t2_new
        if float(np.max(np.abs(r))) <= rtol and float(np.max(np.abs(lam * delta[4:]))) <= \
                1e-9 * max(max(f.width for f in free), 1.0):
            break
    res = float(np.max(np.abs(r)))
    converged = res <= max(rtol * 10, 1e-10)
    out = {"converged": converged, "p": p, "y1": y1, "t2": t2, "iterations": it, "residual": res,
           "reason": "" if converged else f"residual {res:.3g} after {it} iterations"}
    if converged:
        a, tr_asc = asc_state(p, t2)
        d, arc = desc(p, y1, t2)
        out["ascending"] = tr_asc
        out["descending"] = arc
    return out


def _combined(case: Case, asc: Trajectory, arc, t1: float, y1: np.ndarray, desc_method: str,
              t2: float) -> Trajectory:
    """Ascending trajectory (t0..t2) plus the descending arc (t2..t1) as one trajectory."""
    piece = arc.piece
    end = State(float(t1), *(float(v) for v in y1), float(piece.mass(np.array([t1]))[0]))
    start = State(float(t2), *(float(v) for v in arc.y), float(piece.mass(np.array([t2]))[0]))
    phases = list(asc.phases) + [Phase(f"descending series (method {desc_method})", "descending",
                                       desc_method, start, end, arc.n_steps)]
    return Trajectory(case=case, method=f"{asc.method}+{desc_method}", tol=asc.tol,
                      status=Status.BURNOUT if t1 >= powered_end(case) - 1e-9 else Status.CUTOFF,
                      message=f"matched at t2 = {t2:.6f} s", end=end, t_start=asc.t_start,
                      n_steps=asc.n_steps + arc.n_steps, order=asc.order,
                      pieces=list(asc.pieces) + [piece], phases=phases,
                      raw_events=[e for e in asc._raw_events if e[0] <= t2],
                      error_estimate=(asc.error_estimate or 0.0) + arc.err, burnout=end,
                      info=dict(asc.info), warnings=asc.warnings)


# ------------------------------------------------------------------------------------------
# the reference: shooting with the numerical integrator


def _shoot_1d(bmap_num: BurnoutMap, target: Target, a: float, b: float) -> float | None:
    from scipy.optimize import brentq

    def f(p):
        v = bmap_num.value([p], target.quantity)
        if not math.isfinite(v):
            raise ValueError
        return target.miss(v)
    try:
        fa, fb = f(a), f(b)
        if fa == 0.0:
            return a
        if fb == 0.0:
            return b
        if (fa > 0) == (fb > 0):
            return None
        return float(brentq(f, a, b, xtol=1e-13 * max(abs(a), abs(b), 1.0), rtol=1e-15,
                            maxiter=200))
    except ValueError:
        return None


def _brackets(scan: _Scan, target: Target) -> list[tuple[float, float]]:
    """Intervals of the free parameter holding a root: sign changes of q - target between
    neighbouring admissible samples, with the refined local extrema inserted (so that a target
    just inside an extremum is bracketed on both sides of it), and tangential roots."""
    gamma = target.quantity == "gamma1"
    pts = [(p, q) for p, q in zip(scan.p, scan.q)] + [(e[0], e[1]) for e in scan.extrema]
    pts.sort(key=lambda pq: pq[0])
    out: list[tuple[float, float]] = []
    tiny = 1e-12 * max(abs(target.value), 1.0)
    f = target.miss
    for e in scan.extrema:
        if abs(f(e[1])) <= tiny:
            out.append((e[0], e[0]))
    for (pa, qa), (pb, qb) in zip(pts, pts[1:]):
        if not (math.isfinite(qa) and math.isfinite(qb)) or pa == pb:
            continue
        fa, fb = f(qa), f(qb)
        if fa == 0.0:
            out.append((pa, pa))
        elif (fa < 0) != (fb < 0) and fb != 0.0:
            if gamma and abs(fa) + abs(fb) > 180.0:
                continue  # the +-180 deg wrap, not a root
            out.append((pa, pb))
    if pts and math.isfinite(pts[-1][1]) and f(pts[-1][1]) == 0.0:
        out.append((pts[-1][0], pts[-1][0]))
    dedup = []
    for a, b in sorted(set(out)):
        if dedup and a == b and dedup[-1][0] <= a <= dedup[-1][1]:
            continue
        dedup.append((a, b))
    return dedup


def _newton_shoot(bmap: BurnoutMap, targets, p0, max_iter=50) -> tuple[np.ndarray | None, float]:
    """Damped Newton on the targets alone (k targets, k parameters) with FD Jacobian."""
    free = bmap.free
    k = len(free)
    lo = np.array([f.lo for f in free])
    hi = np.array([f.hi for f in free])

    def F(p):
        s = bmap.state(p)
        return None if s is None else target_residual(targets, s)
    p = np.array(p0, float)
    r = F(p)
    if r is None:
        return None, math.inf
    for _ in range(max_iter):
        if np.max(np.abs(r)) < 1e-13:
            break
        J = np.empty((k, k))
        for j in range(k):
            h = 1e-7 * max(free[j].width, 1e-3)
            pj = p.copy()
            pj[j] = pj[j] + h if pj[j] + h <= hi[j] else pj[j] - h
            rj = F(pj)
            if rj is None:
                return None, math.inf
            J[:, j] = (rj - r) / (pj[j] - p[j])
        try:
            d = np.linalg.solve(J, -r)
        except np.linalg.LinAlgError:
            return None, math.inf
        lam, ok = 1.0, False
        for _ in range(30):
            pn = np.clip(p + lam * d, lo, hi)
            rn = F(pn)
            if rn is not None and np.max(np.abs(rn)) < np.max(np.abs(r)):
                ok = True
                break
            lam *= 0.5
        if not ok:
            break
        p, r = pn, rn
    return p, float(np.max(np.abs(r)))


# ------------------------------------------------------------------------------------------


def _check_base_flight(case: Case, free: Sequence[FreeParameter], method: str, tol: float) -> None:
    """A launch that cannot be flown whatever p is (e.g. from rest at an inconsistent angle with
    only the cut-off free) is bad input, not an infeasible target."""
    if any(f.name in ("launch_angle", "alpha_deg", "eps_deg", "kick_deg") for f in free):
        return  # the launch is refused or accepted depending on p
    simulate(case, method, tol=tol)  # raises LaunchError / InputError


def solve(case: Case, targets: Sequence[Target], free: Sequence[FreeParameter], *,
          pair: str = "III+II", tol: float = 1e-12, points: int = 201, t2_frac: float = 0.5,
          check: bool = True, grid: int = 9, max_steps: int = 100_000) -> TPBVPResult:
    """Solve the two-point problem (see :func:`gravturn.solve`)."""
    from ..simulate import check_max_steps
    check_max_steps(max_steps)
    targets = tuple(targets)
    free = tuple(free)
    if not isinstance(pair, str) or pair not in PAIRINGS:
        raise InputError("pair", pair, "one of " + ", ".join(PAIRINGS))
    if len(targets) != len(free) or not targets:
        raise InputError("targets/free", f"{len(targets)} targets, {len(free)} free parameters",
                         "as many free parameters as targets (k >= 1)")
    if len({f.name for f in free}) != len(free):
        raise InputError("free", [f.name for f in free], "distinct free parameters")
    if len({t.quantity for t in targets}) != len(targets):
        raise InputError("targets", [str(t) for t in targets], "distinct target quantities",
                         "a quantity given twice is one condition (or two contradictory ones), "
                         "not two")
    if isinstance(t2_frac, bool) or not isinstance(t2_frac, (int, float, np.floating)) \
            or not 0.0 < t2_frac < 1.0:
        raise InputError("t2_frac", t2_frac, "0 < t2_frac < 1 (fraction of the last arc)")
    if not isinstance(check, (bool, np.bool_)):
        raise InputError("check", check, "true or false (cross-check every root by shooting)")
    if isinstance(grid, bool) or not isinstance(grid, (int, np.integer)) or not 2 <= grid <= 101:
        raise InputError("grid", grid, "an integer 2 <= grid <= 101 (points per free parameter)")
    from ..simulate import check_tol
    check_tol(tol)
    if not isinstance(points, (int, np.integer)) or not 3 <= points <= 100_000:
        raise InputError("points", points, "an integer 3 <= points <= 100000")
    asc_m, desc_m = pair.split("+")
    bounds = {t.quantity: physical_bound(case, t.quantity, free) for t in targets}
    bound = bounds[targets[0].quantity]
    out_of_reach = [t for t in targets
                    if bounds[t.quantity] is not None and bounds[t.quantity].excludes(t.value)]
    inapplicable = [msg for msg in (solvable(case, f) for f in free) if msg]
    notes: list[str] = []
    if inapplicable:
        if not out_of_reach:
            raise InputError("--free", ", ".join(f.name for f in free), "a free parameter that "
                             "acts on this case", "; ".join(inapplicable))
        notes.extend(inapplicable)
    else:
        check_free_ranges(case, free)
        _check_base_flight(case, free, asc_m, tol)
    bmap = BurnoutMap(case, free, method=asc_m, tol=tol, max_steps=max_steps)
    bmap_num = BurnoutMap(case, free, method="numeric", tol=2.3e-14, max_steps=max_steps)
    env = None
    if len(free) == 1 and not inapplicable:
        env = envelope(case, free[0], targets[0].quantity, tol=tol, points=points, bmap=bmap)
        notes.extend(env.notes)
    if out_of_reach:
        t = out_of_reach[0]
        lim = bounds[t.quantity].limit
        extra = ""
        if env is not None and env.max is not None:
            extra = (f"; over {free[0]} the burn-out {t.quantity} ranges from {env.min:.6g} to "
                     f"{env.max:.6g} {t.unit}")
        msg = (f"{t} exceeds the bound {lim:.6g} {t.unit} reachable with any steering "
               f"(rocket equation plus gravity){extra}")
        return TPBVPResult(TPBVPStatus.INFEASIBLE, targets, free, [], env, bound, pair, msg,
                           notes=notes)
    if len(free) == 1:
        return _solve_1d(case, targets[0], free[0], bmap, bmap_num, env, bound, pair, desc_m,
                         tol, t2_frac, check, notes)
    return _solve_kd(case, targets, free, bmap, bmap_num, bound, pair, desc_m, tol, t2_frac,
                     check, grid, notes)


def _solution(case, bmap, m, desc_m, pair, ref_p) -> Solution:
    free = bmap.free
    p = m["p"]
    t1 = bmap.t_cut(p)
    tr = _combined(bmap.case_for(p), m["ascending"], m["descending"], t1, m["y1"], desc_m,
                   m["t2"])
    return Solution({f.name: float(v) for f, v in zip(free, p)}, tr.end, tr, float(m["t2"]), pair,
                    int(m["iterations"]), float(m["residual"]),
                    None if ref_p is None else {f.name: float(v) for f, v in zip(free, ref_p)})


def _agrees(p, ref, free) -> bool:
    return all(abs(a - b) <= 1e-8 * max(abs(a), 1.0) for a, b in zip(p, ref))


def _solve_1d(case, target, fp, bmap, bmap_num, env, bound, pair, desc_m, tol, t2_frac, check,
              notes) -> TPBVPResult:
    from scipy.optimize import brentq
    gamma = target.quantity == "gamma1"
    scan = env._scan
    brackets = _brackets(scan, target)
    if not brackets and bmap.unfinished:
        # the map is unknown where the computation stopped flights: nothing is proven
        msg = (f"no solution of {target} found over {fp} on a scan of {scan.p.size} points "
               f"({env.admissible} reached the end of the powered flight): "
               f"{bmap.unfinished_text()}; the target is not proven unreachable"
               + ("; raise max_steps (--max-steps)" if "max_steps" in bmap.unfinished else ""))
        return TPBVPResult(TPBVPStatus.NOT_FOUND, (target,), (fp,), [], env, bound, pair, msg,
                           notes=notes)
    if not brackets:
        if env.max is None:
            msg = f"no trajectory over {fp} reaches the end of the powered flight"
        elif not gamma and target.value > env.max:
            msg = (f"{target} exceeds the maximum {env.max:.6g} {target.unit} reachable over "
                   f"{fp} (at {fp.name} = {env.argmax:.6g} {fp.unit})")
        elif not gamma and target.value < env.min:
            msg = (f"{target} is below the minimum {env.min:.6g} {target.unit} reachable over "
                   f"{fp} (at {fp.name} = {env.argmin:.6g} {fp.unit})")
        elif gamma:
            msg = (f"{target} is outside the arc of burn-out path angles {env.min:.6g}..{env.max:.6g} "
                   f"deg (unwrapped) reachable over {fp}")
        else:
            msg = (f"{target} lies inside {env.min:.6g}..{env.max:.6g} {target.unit} but only "
                   f"across parts of {fp} where the flight does not reach the end")
        return TPBVPResult(TPBVPStatus.INFEASIBLE, (target,), (fp,), [], env, bound, pair, msg,
                           notes=notes)

    def f(p):
        return target.miss(bmap.value([p], target.quantity))

    sols: list[Solution] = []
    failures: list[dict[str, Any]] = []
    for a, b in brackets:
        try:
            p0 = a if a == b else float(brentq(f, a, b, xtol=1e-13 * max(abs(a), abs(b), 1.0),
                                               rtol=1e-15, maxiter=200))
        except ValueError as e:
            failures.append({"bracket": [a, b], "reason": f"Brent failed: {e}"})
            continue
        m = match(bmap, desc_m, [target], [p0], t2_frac=t2_frac, tol=tol)
        if not m["converged"]:
            failures.append({"bracket": [a, b], "start": p0, "reason": m.get("reason", ""),
                             "residual": m.get("residual")})
            continue
        ref = None
        if check:
            lo_b, hi_b = (a, b) if a != b else (max(fp.lo, a - 1e-6 * fp.width),
                                                min(fp.hi, a + 1e-6 * fp.width))
            ref = _shoot_1d(bmap_num, target, lo_b, hi_b) if a != b else \
                _refine_tangent(bmap_num, target, m["p"][0], lo_b, hi_b)
            if ref is None or not _agrees(m["p"], [ref], (fp,)):
                failures.append({"bracket": [a, b], "start": p0, "matching": float(m["p"][0]),
                                 "shooting": ref,
                                 "reason": "the matching solution and the DOP853 shooting "
                                           "reference disagree" if ref is not None else
                                           "the DOP853 shooting reference found no root"})
                continue
        sols.append(_solution(case, bmap, m, desc_m, pair, None if ref is None else [ref]))
    if failures and (not sols or check):
        return TPBVPResult(TPBVPStatus.NOT_CONVERGED, (target,), (fp,), sols, env, bound, pair,
                           f"{len(failures)} of {len(brackets)} bracketed root(s) of {target} "
                           f"over {fp} not confirmed: " +
                           "; ".join(f"{x['reason']}" for x in failures), failures, notes)
    return TPBVPResult(TPBVPStatus.SOLVED, (target,), (fp,), sols, env, bound, pair,
                       f"{len(sols)} solution(s) of {target} over {fp}", failures, notes)


def _refine_tangent(bmap_num, target, p0, lo, hi) -> float | None:
    """A double root (target at an extremum): the extremum of the reference near p0."""
    from scipy.optimize import minimize_scalar
    v0 = bmap_num.value([p0], target.quantity)
    if not math.isfinite(v0):
        return None
    sense = 1.0 if v0 >= target.value else -1.0
    r = minimize_scalar(lambda p: sense * bmap_num.value([p], target.quantity), bounds=(lo, hi),
                        method="bounded", options={"xatol": 1e-13 * max(abs(p0), 1.0)})
    if abs(sense * r.fun - target.value) <= 1e-9 * max(abs(target.value), 1.0):
        return float(r.x)
    return None


def _solve_kd(case, targets, free, bmap, bmap_num, bound, pair, desc_m, tol, t2_frac, check,
              grid, notes) -> TPBVPResult:
    import itertools
    axes = [np.linspace(f.lo, f.hi, grid) for f in free]
    cands = []
    for pt in itertools.product(*axes):
        s = bmap.state(pt)
        if s is None:
            continue
        cands.append((float(np.max(np.abs(target_residual(targets, s)))), pt))
    cands.sort(key=lambda c: c[0])
    found: list[np.ndarray] = []
    failures: list[dict[str, Any]] = []
    for _, pt in cands[: max(4, 2 * len(free) + 2)]:
        p, res = _newton_shoot(bmap, targets, pt)
        if p is None or res > 1e-10:
            continue
        if any(np.all(np.abs(p - q) <= 1e-6 * np.array([f.width for f in free])) for q in found):
            continue
        found.append(p)
    sols: list[Solution] = []
    for p in found:
        m = match(bmap, desc_m, targets, p, t2_frac=t2_frac, tol=tol)
        if not m["converged"]:
            failures.append({"start": p.tolist(), "reason": m.get("reason", "")})
            continue
        ref = None
        if check:
            ref, rres = _newton_shoot(bmap_num, targets, m["p"])
            if ref is None or rres > 1e-10 or not _agrees(m["p"], ref, free):
                failures.append({"start": p.tolist(), "matching": m["p"].tolist(),
                                 "shooting": None if ref is None else ref.tolist(),
                                 "reason": "the matching solution and the DOP853 shooting "
                                           "reference disagree"})
                continue
        sols.append(_solution(case, bmap, m, desc_m, pair, ref))
    names = ", ".join(str(t) for t in targets)
    if failures and (not sols or check):
        return TPBVPResult(TPBVPStatus.NOT_CONVERGED, targets, free, sols, None, bound, pair,
                           f"{len(failures)} candidate solution(s) of {names} not confirmed: " +
                           "; ".join(x["reason"] for x in failures), failures, notes)
    if sols:
        return TPBVPResult(TPBVPStatus.SOLVED, targets, free, sols, None, bound, pair,
                           f"{len(sols)} solution(s) of {names}", failures, notes)
    # a grid and Newton from its best points prove nothing: not found, with what was searched
    best = cands[0][0] if cands else math.inf
    starts = min(len(cands), max(4, 2 * len(free) + 2))
    unfinished = bmap.unfinished_text()
    return TPBVPResult(TPBVPStatus.NOT_FOUND, targets, free, [], None, bound, pair,
                       f"{names}: no solution found over " + ", ".join(str(f) for f in free) +
                       f" by a {grid}^{len(free)} grid ({len(cands)} of {grid ** len(free)} "
                       f"points reached the end of the powered flight"
                       + (f"; {unfinished}" if unfinished else "")
                       + (f"; smallest normalised target miss {best:.3g}" if cands else "") +
                       f") and Newton from its {starts} best point(s); the target is not proven "
                       f"unreachable"
                       + ("; raise max_steps (--max-steps)" if "max_steps" in bmap.unfinished
                          else ""), failures, notes)
