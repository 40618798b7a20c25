"""Every method against the numerical reference on one case, and the global series honestly.

:func:`compare` runs methods I, II, III (continued step by step) and the DOP853 reference at its
tightest tolerance, and reports per method the burn-out error, steps, order and wall time.  It
also evaluates the paper's single global expansion of each method about launch at several
truncation orders N and times, against the reference: inside the radius of convergence the error
falls with N; beyond it the series diverges at any N (the paper's claim that "both series
converge" over the burn does not hold).
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._reference import MIN_RTOL
from .errors import InputError
from .model import Case
from .simulation import simulate
from .trajectory import Recipe, Trajectory

__all__ = ["compare", "Comparison", "MethodResult", "GlobalResult", "rel_error"]

#: The tolerance of the comparison's reference run (the DOP853 floor).
REFERENCE_TOL = MIN_RTOL


def rel_error(a: np.ndarray, b: np.ndarray) -> float:
    """Largest component error of (x, z, u, w) relative to ``b`` with floors 1 m, 1 m/s."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    with np.errstate(all="ignore"):
        e = np.abs(a - b) / np.maximum(np.abs(b), 1.0)
    return float(np.max(e)) if np.all(np.isfinite(e)) else math.inf


@dataclass
class MethodResult:
    """One step-by-step method on the case: end status, error at the end of the flight and
    largest error along it (relative, floors 1 m, 1 m/s) against the reference, steps, order,
    best wall time of one run (s) and the method's own error estimate."""

    method: str
    status: str
    end_error: float
    steps: int
    order: int
    time_s: float
    error_estimate: float | None
    max_error_over_flight: float

    def to_dict(self) -> dict[str, Any]:
        return dict(self.__dict__)


@dataclass
class GlobalResult:
    """The global series of one method about launch: its estimated radius of convergence (s)
    and its error against the reference at each time (s) for each truncation order N."""

    method: str
    radius_s: float
    orders: list[int]
    times: list[float]
    errors: list[list[float]]      # [order][time]; inf where the series overflowed

    t0: float = 0.0
    #: end of the first phase of the flight plan (a rail, a vertical rise, a stage) when the
    #: flight goes on past it: the global series about launch follows that phase only
    follows_until: float | None = None
    follows_what: str = ""

    def claim(self) -> str:
        """What the errors show, in one sentence: inside the radius, does the error fall with
        N (from the lowest to the highest order, at each time)?  Beyond it, does it grow?  Only
        what the numbers say."""
        lo, hi = self.errors[0], self.errors[-1]
        inside = [k for k, t in enumerate(self.times) if t - self.t0 <= self.radius_s]
        beyond = [k for k in range(len(self.times)) if k not in inside]
        rounding = [k for k in inside if max(lo[k], hi[k]) <= 1e-12]  # converged at every N
        falls = [k for k in inside if math.isfinite(hi[k]) and hi[k] < lo[k] or k in rounding]
        grows = [k for k in beyond if not math.isfinite(hi[k]) or hi[k] > lo[k]]
        where = (f"inside the radius (t <= {self.t0 + self.radius_s:.3g} s, {len(inside)} of "
                 f"{len(self.times)} times)")
        if not inside:
            text = f"no time is inside the radius (t <= {self.t0 + self.radius_s:.3g} s)"
        elif len(self.orders) < 2:
            text = f"{where} one order N only"
        elif len(falls) == len(inside):
            text = f"{where} the error falls with N" + (", to rounding" if rounding else "")
        elif not falls:
            text = f"{where} the error does not fall with N"
        else:
            text = f"{where} the error falls with N at {len(falls)} of them only"
        if beyond and len(self.orders) >= 2:
            if len(grows) == len(beyond):
                text += "; beyond it the error grows with N (the series diverges)"
            elif not grows:
                text += "; beyond it the error does not grow with N"
            else:
                text += f"; beyond it the error grows with N at {len(grows)} of {len(beyond)} times"
        if self.follows_until is not None:
            text += (f"; the series about launch describes the {self.follows_what} only, which "
                     f"ends at t = {self.follows_until:.4g} s: later errors are not the "
                     f"series' convergence")
        return text

    def to_dict(self) -> dict[str, Any]:
        return {"method": self.method, "radius_s": self.radius_s, "orders": self.orders,
                "times": self.times,
                "errors": [[e if math.isfinite(e) else None for e in row] for row in self.errors],
                "diverged": [[not math.isfinite(e) for e in row] for row in self.errors],
                "claim": self.claim()}


@dataclass
class Comparison:
    """Outcome of :func:`compare`: per-method results, the global-series errors and notes."""

    case: Case
    tol: float
    reference: Trajectory
    methods: list[MethodResult]
    global_series: list[GlobalResult]
    warnings: list[str] = field(default_factory=list)
    #: the call of :func:`compare` (the head of :meth:`to_dict`), None when made otherwise
    call: Recipe | None = None

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict; made by :func:`compare`, its head (``kind``, ``case`` -- the case
        itself, else its name --, ``settings``) says how, and :func:`gravturn.rerun` compares
        again from it."""
        ref = self.reference
        body = {"case": self.case.name, "tol": self.tol,
                "reference": {"method": "numeric (DOP853)", "tol": REFERENCE_TOL,
                              "status": ref.status.code, "end": ref.end.to_dict()},
                "methods": [m.to_dict() for m in self.methods],
                "global_series": [g.to_dict() for g in self.global_series],
                "warnings": self.warnings}
        return body if self.call is None else self.call.document(self.case, body)

    def report(self) -> str:
        lines = [f"gravturn compare: {self.case.display_name}  (tol {self.tol:g}; reference "
                 f"DOP853 at rtol {REFERENCE_TOL:g})", "",
                 "Step-by-step solutions: error at the end of the flight vs the reference",
                 "  method   status       end error   max error   steps  order   time/run"]
        for m in self.methods:
            lines.append(f"  {m.method:8s} {m.status:12s} {m.end_error:10.2e} "
                         f"{m.max_error_over_flight:10.2e} {m.steps:7d} {m.order:6d} "
                         f"{m.time_s * 1e6:9.1f} us")
        lines.append("")
        lines.append("Global single series about launch (the paper's form): error vs the "
                     "reference by time (columns, s) and truncation order N (rows)")
        for g in self.global_series:
            lines.append(f"  method {g.method}: estimated radius of convergence {g.radius_s:.4g} s")
            head = "      N " + "".join(f"{t:10.3g}" for t in g.times)
            lines.append(head)
            for N, row in zip(g.orders, g.errors):
                cells = "".join(f"{e:10.1e}" if math.isfinite(e) else "  diverged" for e in row)
                lines.append(f"  {N:5d} {cells}")
            lines.append(f"    {g.claim()}")
            if g.times and g.times[-1] - g.t0 > g.radius_s:
                lines.append("    (evaluated beyond its radius deliberately: the paper uses the "
                             "global series over the whole burn)")
        return "\n".join(lines)


def _best_time(fn, repeat: int) -> float:
    best = math.inf
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def compare(case: Case, *, tol: float = 1e-12, orders: tuple[int, ...] = (5, 10, 20, 40),
            n_times: int = 12, repeat: int = 3, max_steps: int = 100_000) -> Comparison:
    """Compare methods I, II, III with the numerical reference on ``case`` (see module doc).

    Parameters
    ----------
    case : Case
    tol : float
        Tolerance of the step-by-step solutions.
    orders : tuple of int
        Truncation orders N of the global series.
    n_times : int
        Evenly spaced evaluation times over the flight (plus times around the radius).
    repeat : int
        Runs per method for the best wall time.

    Returns
    -------
    Comparison
    """
    if not orders or any((not isinstance(n, (int, np.integer))) or n < 1 or n > 200 for n in orders):
        raise InputError("orders", orders, "integers 1 <= N <= 200")
    if not isinstance(n_times, (int, np.integer)) or not 2 <= n_times <= 1000:
        raise InputError("n_times", n_times, "an integer 2 <= n_times <= 1000")
    ref = simulate(case, "numeric", tol=REFERENCE_TOL, max_steps=max_steps)
    t0, t_end = case.launch.t0, ref.t_end
    if not t_end > t0:
        raise InputError("case", case.name or "case", "a flight that leaves its start",
                         f"the reference flight ends at its start t = {t0:g} s "
                         f"({ref.status.code}: {ref.message}): nothing to compare")
    ts_flight = np.linspace(t0, t_end, 41)
    notes: list[str] = []
    methods = _method_results(case, ref, ts_flight, tol, repeat, max_steps, notes)
    globals_ = _global_results(case, ref, orders, n_times, notes)
    call = Recipe("gravturn.compare", (("tol", float(tol)), ("orders", [int(n) for n in orders]),
                                       ("n_times", int(n_times)), ("max_steps", int(max_steps))))
    return Comparison(case, tol, ref, methods, globals_, notes, call)


def _method_results(case: Case, ref: Trajectory, ts_flight: np.ndarray, tol: float,
                    repeat: int, max_steps: int, notes: list[str]) -> list[MethodResult]:
    """Each method (III, I, II, numeric) against the reference: end and flight errors, steps,
    wall time; a method that cannot fly the case is skipped with a note."""
    from .simulation import check_method
    t_end = ref.t_end
    y_ref_flight = ref(ts_flight).as_array()
    methods = []
    for m in ("III", "I", "II"):
        try:
            check_method(m, case)
        except InputError as e:
            notes.append(f"method {m} skipped: {e}")
            continue
        traj = simulate(case, m, tol=tol, max_steps=max_steps)
        dt = _best_time(lambda: simulate(case, m, tol=tol, max_steps=max_steps), repeat)
        end_err = rel_error(traj.end.as_array(), ref.end.as_array()) \
            if abs(traj.end.t - ref.end.t) <= 1e-9 * max(1.0, abs(ref.end.t)) else math.inf
        tt = ts_flight[ts_flight <= min(traj.t_end, t_end)]
        flight_err = max(rel_error(traj(t).as_array(), y_ref_flight[:, k])
                         for k, t in enumerate(tt))
        methods.append(MethodResult(m, traj.status.code, end_err, traj.n_steps, traj.order, dt,
                                    traj.error_estimate, flight_err))
    dt_ref = _best_time(lambda: simulate(case, "numeric", tol=tol, max_steps=max_steps), repeat)
    rn = simulate(case, "numeric", tol=tol, max_steps=max_steps)
    methods.append(MethodResult("numeric", rn.status.code,
                                rel_error(rn.end.as_array(), ref.end.as_array()), rn.n_steps, 8,
                                dt_ref, None,
                                max(rel_error(rn(t).as_array(), y_ref_flight[:, k])
                                    for k, t in enumerate(ts_flight[ts_flight <= rn.t_end]))))
    return methods


def _global_results(case: Case, ref: Trajectory, orders: tuple[int, ...], n_times: int,
                    notes: list[str]) -> list[GlobalResult]:
    """The global series of each method about launch, truncated at each order, against the
    reference at times spread over the flight and around the series' radius."""
    from .global_series import BeyondRadiusWarning, global_series
    t0, t_end = case.launch.t0, ref.t_end
    globals_ = []
    max_order = max(orders)
    for m in ("III", "I", "II"):
        if case.launch.speed == 0.0 and m != "III":
            notes.append(f"global series of method {m} skipped: a start from rest has no series "
                         f"in tau or mu (use method III)")
            continue
        try:
            gs = global_series(case, m, max_order)
        except InputError as e:
            notes.append(f"global series of method {m} skipped: {e}")
            continue
        r = gs.radius_s
        fr = np.array([0.1, 0.25, 0.5, 0.75, 0.9, 1.1, 1.5, 2.0])
        near = t0 + r * fr if math.isfinite(r) and r > 0.0 else np.empty(0)
        times = np.unique(np.concatenate([near, np.linspace(t0, t_end, n_times)[1:]]))
        times = times[(times > t0) & (times <= t_end)]
        if times.size == 0:
            notes.append(f"global series of method {m} skipped: no evaluation time inside the "
                         f"flight (t0 = {t0:g} s to {t_end:g} s)")
            continue
        y_ref = ref(times).as_array()
        errs = []
        for N in orders:
            g = gs.truncated(int(N))
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", BeyondRadiusWarning)
                with np.errstate(all="ignore"):
                    s = g(times)
            Y = s.as_array()
            errs.append([rel_error(Y[:, k], y_ref[:, k]) for k in range(times.size)])
        globals_.append(GlobalResult(m, r, [int(n) for n in orders], times.tolist(), errs, t0,
                                     *_first_phase(ref)))
    return globals_


def _first_phase(ref: Trajectory) -> tuple[float | None, str]:
    """End and name of the first phase of the flight plan that the global series about launch
    follows (the lift-off from rest is part of the powered flight after it), when the flight
    goes on after it; (None, "") otherwise."""
    phases = [p for p in ref.phases if p.kind != "rest"]
    if len(phases) < 2:
        return None, ""
    return float(phases[0].end.t), phases[0].name
