"""``simulate``: the single-point BVP (launch conditions given), by any method.

``simulate(case, method)`` integrates from the launch state to burn-out (or an earlier cut-off
time) with method III (Taylor series in t), I (series in tau), II (series in mu) -- each continued
step by step -- or the numerical reference (scipy DOP853).  The result is a
:class:`gravturn.Trajectory` with a :class:`gravturn.Status`.
"""

from __future__ import annotations

import math
from typing import Any, Iterable

import numpy as np

from . import events as ev
from .dynamics import pack
from .errors import InputError, IntegrationError, LaunchError
from .model import Case
from .series import continuation as cont
from .series import radius
from .series import variables as var
from .trajectory import Segment, State, Status, Trajectory

__all__ = ["simulate", "METHODS", "propagate_state", "TOL_RANGE"]

#: Method names accepted by :func:`simulate`.
METHODS = ("III", "I", "II", "numeric")
_CODE = {"III": cont.METHOD_III, "I": cont.METHOD_I, "II": cont.METHOD_II}
_KERNEL_STATUS = {cont.NONFINITE: Status.NONFINITE, cont.COLLAPSE: Status.STEP_COLLAPSE,
                  cont.MAX_STEPS: Status.MAX_STEPS}

#: Accepted tolerances.
TOL_RANGE = (1e-16, 1e-3)
# DOP853 in scipy refuses rtol below 100 eps.
_SCIPY_MIN_RTOL = 2.3e-14


def _check_args(case: Any, method: Any, tol: Any, max_steps: Any,
                t_end: Any) -> tuple[str, float, int, float]:
    if not isinstance(case, Case):
        raise InputError("case", type(case).__name__, "a gravturn.Case (gt.load_case or gt.preset)")
    if method not in METHODS:
        raise InputError("method", method, "one of " + ", ".join(repr(m) for m in METHODS))
    if isinstance(tol, bool) or not isinstance(tol, (int, float)) or not math.isfinite(tol) \
            or not TOL_RANGE[0] <= tol <= TOL_RANGE[1]:
        raise InputError("tol", tol, f"{TOL_RANGE[0]:g} <= tol <= {TOL_RANGE[1]:g}")
    if isinstance(max_steps, bool) or not isinstance(max_steps, (int, np.integer)) or max_steps < 1:
        raise InputError("max_steps", max_steps, "an integer >= 1")
    t0, t1 = case.launch.t0, case.t1
    if t_end is None:
        t_end = t1
    elif isinstance(t_end, bool) or not isinstance(t_end, (int, float)) or not math.isfinite(t_end) \
            or not t0 < t_end <= t1:
        raise InputError("t_end", t_end, f"{t0:.15g} < t_end <= {t1:.15g} (s), i.e. within the burn")
    return method, float(tol), int(max_steps), float(t_end)


def _check_launch(case: Case) -> None:
    if case.launch.speed == 0.0:
        raise LaunchError(
            "launch.speed", 0.0, "speed > 0 (m/s)",
            "a start from rest is singular for a thrust tied to the velocity direction; "
            "give an initial speed and flight path angle")


def simulate(case: Case, method: str = "III", *, tol: float = 1e-12, max_steps: int = 100_000,
             t_end: float | None = None, events: Iterable[ev.Event] = (),
             throw: bool = False) -> Trajectory:
    """Trajectory from the launch state of ``case`` to burn-out.

    Parameters
    ----------
    case : Case
        The vehicle, environment and launch state (``gt.load_case``, ``gt.preset``).
    method : {"III", "I", "II", "numeric"}
        Series method (paper sections 2.1-2.3), continued step by step, or the numerical
        reference (scipy DOP853).
    tol : float
        Tolerance, relative with floors of 1 m and 1 m/s; the burn-out error is of this size.
    max_steps : int
        Step budget; a flight that needs more ends with ``Status.MAX_STEPS``.
    t_end : float, optional
        Engine cut-off time (s) before burn-out; the flight then ends with ``Status.CUTOFF``.
    events : iterable of Event
        Extra events to locate (apogee, altitude, vertical speed, path angle), recorded in
        ``traj.events``; a terminal one ends the flight.  Ground impact and speed zero are always
        located and end the flight.
    throw : bool
        Raise :class:`IntegrationError` instead of returning a trajectory that did not reach
        its end (ground impact, non-finite value, step collapse, step budget, terminal event).

    Returns
    -------
    Trajectory
    """
    method, tol, max_steps, t_end = _check_args(case, method, tol, max_steps, t_end)
    _check_launch(case)
    lau = case.launch
    y0 = np.array([lau.x0, lau.z0, lau.u0, lau.w0])
    traj = propagate_state(case, method, lau.t0, y0, t_end, tol=tol, max_steps=max_steps,
                           events=tuple(events))
    if throw and not traj.status.reached_end:
        raise IntegrationError(f"{traj.status.value}: {traj.message}", traj)
    return traj


def propagate_state(case: Case, method: str, t0: float, y0: np.ndarray, t_end: float, *,
                    tol: float, max_steps: int = 100_000, ground: bool = True,
                    events: tuple[ev.Event, ...] = ()) -> Trajectory:
    """Propagate the physical state ``y0 = (x, z, u, w)`` from ``t0`` to ``t_end`` (either way).

    The building block of :func:`simulate` (forwards from launch) and of the descending solutions
    of the two-point problem (backwards from burn-out, ``ground=False``).  Arguments are assumed
    valid.
    """
    if method == "numeric":
        return _numeric(case, t0, y0, t_end, tol, ground, events)
    code = _CODE[method]
    prm = pack(case)
    order = cont.order_for_tol(tol)
    ys = np.empty(4)
    var.to_series(code, y0, prm, ys)
    s0 = var.s_of(code, t0, prm)
    s1 = var.s_of(code, t_end, prm)
    if t_end == case.t1:  # land exactly on burn-out in the method's variable
        s1 = {cont.METHOD_III: case.t1, cont.METHOD_I: case.tau1, cont.METHOD_II: case.mu1}[code]
    names, terminal, et, el, ed, eterm = ev.build(events, series=True)
    if not ground:
        ed[0] = 0.0
        eterm[0] = False
        et[0] = cont.EV_ALTITUDE
        el[0] = -math.inf  # never crossed
    with np.errstate(all="ignore"):
        (st, n, S, H, ERR, RHO, COEF, y_end_s, s_end, n_ev, EV_IDX, EV_S) = cont.propagate(
            code, ys, s0, s1, prm, tol, order, max_steps, var.floors(code, prm), et, el, ed,
            eterm, 8)
    y_end = np.empty(4)
    var.to_physical(code, y_end_s, prm, y_end)
    t_reached = t_end if st == cont.DONE else float(var.time_of(code, s_end, prm))
    if st == cont.DONE:
        status = Status.BURNOUT if t_end == case.t1 else Status.CUTOFF
    elif st == cont.EVENT:
        last = names[int(EV_IDX[n_ev - 1])]
        status = {ev.GROUND: Status.GROUND_IMPACT, ev.SPEED_ZERO: Status.SPEED_ZERO}.get(
            last, Status.EVENT)
        if status is Status.SPEED_ZERO:
            y_end[2:] = 0.0  # the located zero of the speed
    else:
        status = _KERNEL_STATUS[st]
    dtds = _dt_ds(code, prm)

    def evaluator(ts: np.ndarray) -> np.ndarray:
        out = np.empty((ts.shape[0], 4))
        if n == 0:
            out[:] = y0
            return out
        var.evaluate(code, S, H, COEF, order, prm, ts, out)
        return out

    def segments() -> tuple[Segment, ...]:
        segs = []
        for k in range(n):
            ta = var.time_of(code, S[k], prm)
            tb = var.time_of(code, S[k] + H[k], prm)
            segs.append(Segment(float(ta), float(tb), order, float(H[k]), float(ERR[k]),
                                float(radius.estimate(COEF[k]) * abs(dtds))))
        return tuple(segs)

    end = _state(case, t_reached, y_end)
    traj_holder: list[Trajectory] = []

    def event_records() -> tuple[ev.EventRecord, ...]:
        recs = []
        for q in range(n_ev):
            i = int(EV_IDX[q])
            te = float(var.time_of(code, EV_S[q], prm))
            is_last_terminal = st == cont.EVENT and q == n_ev - 1
            state = end if is_last_terminal else traj_holder[0](te)
            recs.append(ev.EventRecord(names[i], te, state, bool(terminal[i])))
        return tuple(recs)

    last_event = names[int(EV_IDX[n_ev - 1])] if st == cont.EVENT else ""

    def message() -> str:
        return _message(status, t_reached, y_end, n, H, code, prm, last_event)
    traj = Trajectory(case=case, method=method, tol=tol, status=status, message=message,
                      end=end, t_start=float(t0), n_steps=int(n), order=order,
                      evaluator=evaluator, segment_factory=segments,
                      error_estimate=float(ERR.sum()) if n else 0.0,
                      series=(code, S, H, COEF, order, prm), event_factory=event_records)
    traj_holder.append(traj)
    return traj


def _state(case: Case, t: float, y: np.ndarray) -> State:
    mass = case.vehicle.m0 - case.vehicle.mass_flow * (t - case.launch.t0)
    return State(float(t), float(y[0]), float(y[1]), float(y[2]), float(y[3]), float(mass))


def _dt_ds(code: int, prm: np.ndarray) -> float:
    if code == cont.METHOD_III:
        return 1.0
    return float(prm[2] / prm[1]) * (1.0 if code == cont.METHOD_I else -1.0)


def _message(status: Status, t: float, y: np.ndarray, n: int, H, code, prm, event: str) -> str:
    where = (f"at t = {t:.6f} s (x = {y[0]:.6g} m, z = {y[1]:.6g} m, u = {y[2]:.6g} m/s, "
             f"w = {y[3]:.6g} m/s, speed = {math.hypot(y[2], y[3]):.6g} m/s)")
    if status is Status.BURNOUT:
        return f"burn-out at t = {t:.6f} s after {n} steps"
    if status is Status.CUTOFF:
        return f"cut-off at t = {t:.6f} s after {n} steps"
    if status is Status.GROUND_IMPACT:
        return (f"ground impact at t = {t:.6f} s, x = {y[0]:.3f} m, u = {y[2]:.3f} m/s, "
                f"w = {y[3]:.3f} m/s")
    if status is Status.SPEED_ZERO:
        return f"the speed reached zero {where}"
    if status is Status.EVENT:
        return f"terminal event {event} {where}"
    last_h = abs(H[-1]) * abs(_dt_ds(code, prm)) if n else float("nan")
    if status is Status.NONFINITE:
        return f"non-finite series coefficient {where}"
    if status is Status.STEP_COLLAPSE:
        return f"step size collapsed {where}; last step {last_h:.3g} s"
    return f"stopped after {n} steps {where}"


def _numeric(case: Case, t0: float, y0: np.ndarray, t_end: float, tol: float, ground: bool,
             events: tuple[ev.Event, ...]) -> Trajectory:
    from . import _reference

    warnings: tuple[str, ...] = ()
    rtol = tol
    if rtol < _SCIPY_MIN_RTOL:
        rtol = _SCIPY_MIN_RTOL
        warnings = (f"numeric: DOP853 cannot take rtol = {tol:g}; used {rtol:g}",)
    v_min = 1e-9 * max(1.0, float(np.hypot(y0[2], y0[3])))
    fns = ev.scipy_functions(events, v_min)
    if not ground:
        fns[0] = _never
    res = _reference.integrate(case, t0=t0, y0=y0, t_end=t_end, rtol=rtol, atol=tol, events=fns)
    sol = res.sol
    # events: 0 ground, 1..k user (non-terminal in scipy; terminal ones are applied here), last
    # the speed-zero guard
    recs: list[tuple[float, str, bool]] = []
    stop: tuple[float, str] | None = None
    for j, times in enumerate(res.t_events):
        for te in times:
            if j == 0:
                name, term = ev.GROUND, True
            elif j == len(fns) - 1:
                name, term = ev.SPEED_ZERO, True
            else:
                e = events[j - 1]
                if e.kind == "path_angle":
                    yy = sol(te)
                    if yy[2] * math.cos(e.level) + yy[3] * math.sin(e.level) <= 0.0:
                        continue
                name, term = e.name, e.terminal
            recs.append((float(te), name, term))
    recs.sort()
    kept = []
    for te, name, term in recs:
        kept.append((te, name, term))
        if term:
            stop = (te, name)
            break
    if stop is not None:
        t_reached = stop[0]
        y_end = np.asarray(sol(t_reached), dtype=float) if sol is not None else res.y_end
        status = {ev.GROUND: Status.GROUND_IMPACT, ev.SPEED_ZERO: Status.SPEED_ZERO}.get(
            stop[1], Status.EVENT)
        if stop[1] == ev.GROUND:
            y_end = np.asarray(res.y_end, dtype=float)
    elif res.status == "done":
        status = Status.BURNOUT if t_end == case.t1 else Status.CUTOFF
        t_reached = t_end
        y_end = np.asarray(res.y_end, dtype=float)
    else:
        status = Status.NONFINITE if not np.all(np.isfinite(res.y_end)) else Status.INTEGRATOR_FAILED
        t_reached = res.t_end
        y_end = np.asarray(res.y_end, dtype=float)
    end = _state(case, t_reached, y_end)
    ts = res.t_steps[res.t_steps <= t_reached] if t_reached >= t0 else res.t_steps
    if ts[-1] != t_reached:
        ts = np.append(ts, t_reached)
    if status.reached_end:
        msg = (f"{'burn-out' if status is Status.BURNOUT else 'cut-off'} at t = {t_reached:.6f} s "
               f"after {len(ts) - 1} DOP853 steps")
    elif status is Status.GROUND_IMPACT:
        msg = (f"ground impact at t = {t_reached:.6f} s, x = {y_end[0]:.3f} m, "
               f"u = {y_end[2]:.3f} m/s, w = {y_end[3]:.3f} m/s")
    elif status in (Status.SPEED_ZERO, Status.EVENT):
        msg = _message(status, t_reached, y_end, len(ts) - 1, np.array([0.0]), 3, None,
                       stop[1] if stop else "")
    else:
        msg = f"{res.message} at t = {t_reached:.6f} s"

    def evaluator(tq: np.ndarray) -> np.ndarray:
        if sol is None:
            return np.tile(y0, (tq.shape[0], 1))
        return np.asarray(sol(tq)).T.reshape(tq.shape[0], 4)

    def segments() -> tuple[Segment, ...]:
        return tuple(Segment(float(ts[k]), float(ts[k + 1]), 8, float(ts[k + 1] - ts[k]), None, None)
                     for k in range(len(ts) - 1))

    traj_holder: list[Trajectory] = []

    def event_records() -> tuple[ev.EventRecord, ...]:
        return tuple(ev.EventRecord(name, te, end if (stop and te == stop[0]) else traj_holder[0](te), term)
                     for te, name, term in kept)

    traj = Trajectory(case=case, method="numeric", tol=tol, status=status, message=msg, end=end,
                      t_start=float(t0), n_steps=len(ts) - 1, order=8, evaluator=evaluator,
                      segment_factory=segments, error_estimate=None, series=None,
                      warnings=warnings, event_factory=event_records)
    traj_holder.append(traj)
    return traj


def _never(t, y):
    return 1.0
