"""The flight plan: lift-off, stages, schedules and coasts flown as a sequence of arcs.

An *arc* is a stretch of flight with constant engine and attitude parameters and one kind of
motion: ``rest`` (the analytic start from rest along gamma*, one series segment), ``rail``
(constrained along the launch rail or the vertical rise before a kick), ``burn`` (powered gravity
turn by the chosen method) or ``coast`` (unpowered).  Arcs never straddle a schedule change,
a staging or a release, so no series segment does either.  Each arc becomes a *piece* of the
trajectory's dense output; the arcs of one stage or lift-off mode form a *phase* of the report.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import events as ev
from .dynamics import (I_C, I_GSTAR, I_M0, I_RCOS, I_RSIN, I_RX, I_RZ, I_VARY, mass_of,
                       pack_arc, with_gamma_star)
from .errors import InputError, LaunchError
from .model import Case, cos_sin_deg
from .series import codegen
from .series import continuation as cont
from .series import liftoff
from .series import radius
from .series import variables as var
from .trajectory import Phase, State, Status

__all__ = ["fly", "Piece", "run_arc", "last_arc", "stage_arcs", "GAMMA_STAR_TOL_DEG"]

#: A launch angle given for a start from rest is accepted if within this of gamma* (deg).
GAMMA_STAR_TOL_DEG = 1e-3

_CODE = {"III": cont.METHOD_III, "I": cont.METHOD_I, "II": cont.METHOD_II}
_KERNEL_STATUS = {cont.NONFINITE: Status.NONFINITE, cont.COLLAPSE: Status.STEP_COLLAPSE,
                  cont.MAX_STEPS: Status.MAX_STEPS}
_SCIPY_MIN_RTOL = 2.3e-14


class Piece:
    """Dense output of one arc over ``[t_a, t_b]`` (either order of the two).

    ``kind`` is "series" (segments ``SEG`` and coefficient blocks ``COEF`` of method ``code``)
    or "numeric" (a DOP853 interpolant ``sol`` and its step times).
    """

    __slots__ = ("t_a", "t_b", "kind", "prm", "code", "BLOCK", "order", "sol", "y_a",
                 "rail", "_steps")

    def __init__(self, t_a, t_b, kind, prm, *, code=3, BLOCK=None, order=0, sol=None,
                 y_a=None, rail=False, steps=None):
        self.t_a = t_a
        self.t_b = t_b
        self.kind = kind
        self.prm = prm
        self.code = code
        self.BLOCK = BLOCK
        self.order = order
        self.sol = sol
        self.y_a = y_a
        self.rail = rail
        self._steps = steps

    @property
    def SEG(self):
        """(start, signed step, error estimate) of each segment."""
        return self.BLOCK[:, 4, :3]

    @property
    def COEF(self):
        """Coefficient blocks (segments, 4, order + 1)."""
        return self.BLOCK[:, :4, :]

    @property
    def S(self):
        return self.BLOCK[:, 4, 0]

    @property
    def segments(self) -> list:
        """(t_start, t_end, order, step, error estimate, (coefficients, dt/ds) | None)."""
        if self.kind == "numeric":
            ts = self._steps
            return [(float(ts[k]), float(ts[k + 1]), 8, float(ts[k + 1] - ts[k]), None, None)
                    for k in range(len(ts) - 1)]
        code, prm = self.code, self.prm
        dtds = 1.0 if code >= 3 else float(prm[I_M0] / prm[I_C]) * (1.0 if code == 1 else -1.0)
        out = []
        B = self.BLOCK
        for k in range(B.shape[0]):
            sk, hk, ek = B[k, 4, 0], B[k, 4, 1], B[k, 4, 2]
            out.append((float(var.time_of(code, sk, prm)), float(var.time_of(code, sk + hk, prm)),
                        self.order, float(hk), float(ek), (B[k, :4], abs(dtds))))
        return out

    def evaluate(self, ts: np.ndarray) -> np.ndarray:
        out = np.empty((ts.shape[0], 4))
        if self.kind == "series":
            if self.BLOCK.shape[0] == 0:
                out[:] = self.y_a
            else:
                var.evaluate(self.code, self.BLOCK, self.order, self.prm, ts, out)
            return out
        if self.sol is None:
            out[:] = self.y_a
            return out
        return np.asarray(self.sol(ts)).T.reshape(ts.shape[0], 4)

    def mass(self, ts: np.ndarray) -> np.ndarray:
        return mass_of(self.prm, ts)


@dataclass
class ArcResult:
    status: Status | None       # None: reached the arc's end
    stop_event: str              # name of the terminal event, if any
    t: float
    y: np.ndarray
    piece: Piece
    n_steps: int
    err: float
    events: list                 # (t, name, terminal)


def launch_warnings(la) -> list[str]:
    """Warnings about the launch state itself (shared by every path of :func:`gravturn.simulate`)."""
    if la.mode == "regular" and 0.0 < la.speed < 1.0:
        return [f"the start speed {la.speed:g} m/s is nearly rest: the trajectory is very "
                f"sensitive to the initial direction (solutions depart from gamma* as "
                f"t^lambda); consider the analytic start from rest (speed = 0)"]
    return []


def run_arc(method: str, prm: np.ndarray, t0: float, y0: np.ndarray, t_stop: float, *,
            tol: float, max_steps: int, user_events: tuple = (), extra: tuple = (),
            ground: bool = True, code: int | None = None, end_at: float | None = None,
            first_arc: bool = True) -> ArcResult:
    """Integrate one arc from ``(t0, y0)`` (physical) towards ``t_stop``.

    ``method`` is "I", "II", "III" or "numeric"; ``code`` overrides the series kernel (rail,
    rest); ``extra`` holds arc-specific terminal events ``(name, type, level, direction)``.
    ``end_at`` is the exact end in the method's own variable (burn-out landing).
    ``first_arc``: the arc starts a new state (the flight, or the free flight after a kick or a
    rail release), where an event function that is zero to rounding holds and is no crossing
    (:mod:`gravturn.events`).
    """
    if method == "numeric" and code != cont.REST:
        return _numeric_arc(prm, t0, y0, t_stop, tol, user_events, extra, ground,
                            rail=code == cont.RAIL, fresh=first_arc)
    if code is None:
        code = _CODE[method]
        if code != cont.METHOD_III and prm[I_C] == 0.0:
            code = cont.METHOD_III  # tau and mu need a propellant flow: coasts use method III
    order = cont.order_for_tol(tol)
    names, terminal, evt = ev.build(user_events, series=True)
    for name, etype, level, direction in extra:
        names.append(name)
        terminal.append(True)
        evt = np.vstack([evt, [etype, level, direction, 1.0]])
    if not ground:  # the descending solutions of the two-point problem fly below nothing
        names, terminal, evt = names[1:], terminal[1:], evt[1:]
    ys = np.empty(4)
    var.to_series(code, y0, prm, ys)
    s0 = var.s_of(code, t0, prm)
    s1 = end_at if end_at is not None else var.s_of(code, t_stop, prm)
    steps = 1 if code == cont.REST else max_steps
    # the unrolled kernels are those of constant parameters; an arc of a linear schedule runs
    # the loop kernel (gravturn.series.method3._varying)
    prop = (None if prm[I_VARY] else codegen.generated_propagate(code, order)) or cont.propagate
    job = cont.make_job(s0, s1, tol, order, steps, var.floors(code, prm), 8, first_arc)
    evt = cont.linearize_events(evt, code, prm)
    with np.errstate(all="ignore"):
        st, n, BLOCK, s_end, q0, q1, q2, q3, EVR = prop(code, ys, prm, job, evt)
    ye_s = np.array([q0, q1, q2, q3])
    n_ev = EVR.shape[0]
    EV_IDX = EVR[:, 0].astype(np.int64)
    EV_S = EVR[:, 1]
    y_end = np.empty(4)
    var.to_physical(code, ye_s, prm, y_end)
    t_end = t_stop if st == cont.DONE else float(var.time_of(code, s_end, prm))
    status: Status | None = None
    stop = ""
    if st == cont.EVENT:
        stop = names[int(EV_IDX[n_ev - 1])]
        if stop == ev.GROUND:
            status = Status.GROUND_IMPACT
        elif stop == ev.SPEED_ZERO:
            status = Status.SPEED_ZERO
            y_end[2:] = 0.0
        elif stop in [x[0] for x in extra]:
            status = None  # an arc-specific end (release, kick)
        else:
            status = Status.EVENT
    elif st != cont.DONE and not (code == cont.REST and st == cont.MAX_STEPS):
        status = _KERNEL_STATUS[st]
    if code == cont.REST and st == cont.MAX_STEPS:
        t_end = float(var.time_of(code, s_end, prm))
    piece = Piece(t0, t_end, "series", prm, code=code, BLOCK=BLOCK, order=order,
                  y_a=y0.copy(), rail=code == cont.RAIL)
    recs = [(float(var.time_of(code, EV_S[q], prm)), names[int(EV_IDX[q])],
             bool(terminal[int(EV_IDX[q])])) for q in range(n_ev)]
    recs = [r for r in recs if r[1] not in [x[0] for x in extra]]
    return ArcResult(status, stop, t_end, y_end, piece, int(n), cont.summed_error(BLOCK, n), recs)


def _numeric_arc(prm, t0, y0, t_stop, tol, user_events, extra, ground, rail,
                 fresh=True) -> ArcResult:
    from . import _reference

    rtol = max(tol, _SCIPY_MIN_RTOL)
    v_min = 1e-9 * max(1.0, float(np.hypot(y0[2], y0[3])))
    fns = ev.scipy_functions(user_events, v_min)
    # scipy reports a function that is zero at t0 as an event at t0 (and stops there if it is
    # terminal); here, as in the series methods, that is no crossing: such events are run
    # non-terminal, their roots at the start dropped and terminality applied below
    held = [fresh and ev.holds(e, y0) for e in user_events]
    for j, h in enumerate(held):
        if h:
            fns[j + 1].terminal = False
    t_near = t0 + 1e-9 * abs(t_stop - t0) * (1.0 if t_stop >= t0 else -1.0)
    if not ground:
        fns[0] = _never
    if rail:
        fns[-1] = _never  # the rail starts from rest: no speed-zero guard
    names_extra = []
    for name, etype, level, direction in extra:
        fns.append(_reference.rail_event(etype, level, direction, prm))
        names_extra.append(name)
    res = _reference.integrate_arc(prm, t0=t0, y0=y0, t_end=t_stop, rtol=rtol, atol=tol,
                                   events=fns, rail=rail)
    sol = res.sol
    n_user = len(user_events)
    recs: list[tuple[float, str, bool]] = []
    for j, times in enumerate(res.t_events):
        for te in times:
            if j == 0:
                name, term = ev.GROUND, True
            elif j <= n_user:
                e = user_events[j - 1]
                if te == t0 or (held[j - 1] and (te - t_near) * (t_stop - t0) <= 0.0):
                    continue  # zero at the start: it holds there (no crossing)
                if rail and e.kind == "path_angle":
                    continue  # the path angle on a rail is the rail's (as in the series)
                if e.kind == "path_angle":
                    yy = sol(te)
                    if yy[2] * math.cos(e.level) + yy[3] * math.sin(e.level) <= 0.0:
                        continue
                name, term = e.name, e.terminal
            elif j == n_user + 1:
                name, term = ev.SPEED_ZERO, True
            else:
                name, term = names_extra[j - n_user - 2], True
            recs.append((float(te), name, term))
    recs.sort()
    kept = []
    stop = None
    for r in recs:
        kept.append(r)
        if r[2]:
            stop = r
            break
    status: Status | None = None
    stop_name = ""
    if stop is not None:
        t_end = stop[0]
        y_end = np.asarray(sol(t_end), dtype=float)
        stop_name = stop[1]
        if stop[1] == ev.GROUND:
            status = Status.GROUND_IMPACT
            y_end[1] = 0.0
        elif stop[1] == ev.SPEED_ZERO:
            status = Status.SPEED_ZERO
        elif stop[1] in names_extra:
            status = None
        else:
            status = Status.EVENT
    elif res.status == "done":
        t_end, y_end = t_stop, np.asarray(res.y_end, dtype=float)
    else:
        t_end, y_end = res.t_end, np.asarray(res.y_end, dtype=float)
        status = Status.NONFINITE if not np.all(np.isfinite(y_end)) else Status.INTEGRATOR_FAILED
    ts = res.t_steps
    ts = ts[(ts - t_end) * np.sign(t_stop - t0 or 1.0) <= 0]
    if ts.size == 0 or ts[-1] != t_end:
        ts = np.append(ts, t_end)
    piece = Piece(t0, t_end, "numeric", prm, sol=sol, y_a=y0.copy(), rail=rail, steps=ts)
    kept = [r for r in kept if r[1] not in names_extra]
    return ArcResult(status, stop_name, t_end, y_end, piece, len(ts) - 1, 0.0, kept)


def _never(t, y):
    return 1.0


# --------------------------------------------------------------------------------------------


def rest_direction(case: Case, thrust: float, alpha_deg: float, eps_deg: float) -> float:
    """gamma* (rad) for a start from rest, or raise :class:`LaunchError` explaining why not."""
    la, m0, g = case.launch, case.vehicle.m0, case.environment.g
    cae, sae = cos_sin_deg(alpha_deg + eps_deg)
    alternatives = ("start with a speed > 0 and its flight path angle, a launch rail "
                    "([launch] gamma_deg with rail_length or rail_release_speed), or a vertical "
                    "rise with a pitch-over kick ([launch] kick_time or kick_speed, kick_deg)")
    if g == 0.0 and sae == 0.0:
        if la.gamma_deg is None:
            raise LaunchError("launch.gamma_deg", None, "-180 < gamma_deg <= 180 (deg)",
                              "without gravity and with the thrust on the axis every direction "
                              "from rest is consistent: give one")
        return math.radians(la.gamma_deg)
    gs = liftoff.gamma_star(thrust, m0, g, cae, sae)
    if gs is None:
        raise LaunchError(
            "launch.speed", 0.0, "a start from rest with T sin(alpha+eps) <= m0 g and "
            "T cos(alpha+eps) > m0 g sin(gamma*)",
            f"no launch direction from rest is consistent for T = {thrust:g} N, m0 = {m0:g} kg, "
            f"alpha+eps = {alpha_deg + eps_deg:g} deg; {alternatives}")
    gstar, lam, a0 = gs
    n_res = round(lam)
    if n_res >= 1 and abs(lam - n_res) < 1e-9 and sae != 0.0:
        raise LaunchError(
            "launch.speed", 0.0, "a start from rest whose exponent lambda is not an integer",
            f"lambda = g sin(gamma*) / [(T/m0) cos(alpha+eps) - g sin(gamma*)] = {lam:.12g} is "
            f"resonant: the solution from rest has t^{n_res} log(t) terms and no power series; "
            f"change T, m0 or alpha+eps slightly, or {alternatives}")
    if la.gamma_deg is not None and abs(la.gamma_deg - math.degrees(gstar)) > GAMMA_STAR_TOL_DEG:
        raise LaunchError(
            "launch.gamma_deg", la.gamma_deg,
            f"gamma* = {math.degrees(gstar):.6f} deg (within {GAMMA_STAR_TOL_DEG:g} deg) or absent "
            "for a start from rest",
            f"from rest the velocity direction must satisfy cos(gamma*) = T sin(alpha+eps)/(m0 g); "
            f"any other direction has no unique trajectory (gamma* repels neighbouring solutions "
            f"as t^{lam:.4f}); {alternatives}")
    return gstar


def _rest_radius(prm: np.ndarray, y0: np.ndarray, order: int = 60) -> float:
    C = liftoff.rest_series(prm, float(y0[0]), float(y0[1]), order)
    return float(radius.estimate(C))


def _rail_prm(prm: np.ndarray, gamma_deg: float, x: float, z: float) -> np.ndarray:
    prm = prm.copy()
    c_r, s_r = cos_sin_deg(gamma_deg)
    prm[I_RCOS], prm[I_RSIN], prm[I_RX], prm[I_RZ] = c_r, s_r, x, z
    return prm


def _check_rail(p: dict, m: float, g: float, gamma_deg: float, v_along: float) -> None:
    """Refuse a rail on which the vehicle starting at rest cannot accelerate."""
    thrust_along = p["thrust"] * cos_sin_deg(p["alpha_deg"] + p["eps_deg"])[0]
    weight_along = m * g * cos_sin_deg(gamma_deg)[1]
    if v_along == 0.0 and thrust_along <= weight_along:
        raise LaunchError("launch.gamma_deg", gamma_deg,
                          "a rail angle with T cos(alpha+eps) > m g sin(gamma0)",
                          f"the vehicle cannot accelerate on the rail: thrust along it "
                          f"{thrust_along:.6g} N <= weight along it {weight_along:.6g} N")


def _turned(y: np.ndarray, gamma_deg: float) -> np.ndarray:
    sp = math.hypot(y[2], y[3])
    c, s = cos_sin_deg(gamma_deg)
    return np.array([y[0], y[1], sp * c, sp * s])


def fly(case: Case, method: str, *, tol: float, max_steps: int, t_end: float | None,
        user_events: tuple) -> dict:
    """Fly the whole flight plan of ``case``; returns the parts of a :class:`Trajectory`."""
    env, la = case.environment, case.launch
    t = la.t0
    y = np.array([la.x0, la.z0, la.u0, la.w0], dtype=float)
    t_limit = math.inf if t_end is None else t_end
    pieces: list[Piece] = []
    phases: list[Phase] = []
    recs: list[tuple[float, str, bool]] = []
    info: dict[str, Any] = {"stage_burnouts": []}
    acc = {"steps": 0, "err": 0.0, "left": max_steps}
    status: Status | None = None
    stop_name = ""
    mode = la.mode
    burnout_state: State | None = None
    kick_at = la.t0 + la.kick_time if la.kick_time is not None else math.inf

    def state(tt, yy, prm):
        return State(float(tt), float(yy[0]), float(yy[1]), float(yy[2]), float(yy[3]),
                     float(mass_of(prm, tt)))

    fresh = [True]  # the next arc starts a new state (the flight, after a kick or a release)

    def run(*args, **kw):
        arc = run_arc(*args, tol=tol, max_steps=acc["left"], user_events=user_events,
                      first_arc=fresh[0], **kw)
        fresh[0] = False
        pieces.append(arc.piece)
        acc["steps"] += arc.n_steps
        acc["left"] -= arc.n_steps
        acc["err"] += arc.err
        recs.extend(arc.events)
        return arc

    for k, stage in enumerate(case.stages):
        t_ign = t
        veh = stage.vehicle
        phase_name = f"stage {k + 1} burn" if len(case.stages) > 1 else "powered flight"
        phase_start: State | None = None
        phase_steps0 = acc["steps"]
        for (_, tb, p, prm) in stage_arcs(case, stage, t_ign):
            t_to = t_ign + tb
            while t < min(t_to, t_limit) and status is None:
                stop_at = min(t_to, t_limit)
                m_now = float(mass_of(prm, t))
                start = state(t, y, prm)
                if mode in ("rail", "kick", "rest") and prm[I_VARY]:
                    _refuse_varying_liftoff(mode, k, t)
                if mode in ("rail", "kick"):
                    gdeg = la.gamma_deg if mode == "rail" else 90.0
                    _check_rail(p, m_now, env.g, gdeg, float(math.hypot(y[2], y[3])))
                    rprm = _rail_prm(prm, gdeg, la.x0, la.z0)
                    if mode == "rail" and la.rail_release_speed is not None:
                        extra = (("rail release", cont.EV_SPEED, la.rail_release_speed, 1.0),)
                    elif mode == "rail":
                        extra = (("rail release", cont.EV_RAIL_DISTANCE, la.rail_length, 1.0),)
                    elif la.kick_speed is not None:
                        extra = (("pitch-over kick", cont.EV_SPEED, la.kick_speed, 1.0),)
                    else:
                        extra = ()
                        stop_at = min(stop_at, kick_at)
                    arc = run(method, rprm, t, y, stop_at, extra=extra, code=cont.RAIL)
                    t, y = arc.t, arc.y
                    if arc.status is not None:
                        status, stop_name = arc.status, arc.stop_event
                        break
                    if arc.stop_event or (mode == "kick" and t >= kick_at):
                        label = "launch rail" if mode == "rail" else "vertical rise"
                        phases.append(Phase(label, mode, method, start, state(t, y, prm),
                                            arc.n_steps))
                        y_rise = y
                        if mode == "kick":
                            y = _turned(y, 90.0 - la.kick_deg)
                        name = "rail release" if mode == "rail" else "pitch-over kick"
                        recs.append((t, name, False))
                        info[name.replace(" ", "_").replace("-", "_") + "_time"] = t
                        mode = "regular"
                        phase_start = state(t, y, prm)
                        phase_steps0 = acc["steps"]
                        fresh[0] = True
                        # an event crossed by the instantaneous turn of the kick is at the kick
                        for e in ev.jump(user_events, y_rise, y):
                            recs.append((t, e.name, e.terminal))
                            if e.terminal:
                                status, stop_name = Status.EVENT, e.name
                                break
                    continue
                if mode == "rest":
                    rprm = with_gamma_star(prm, rest_direction(case, p["thrust"], p["alpha_deg"],
                                                               p["eps_deg"]))
                    gs = liftoff.gamma_star(p["thrust"], m_now, env.g,
                                            *cos_sin_deg(p["alpha_deg"] + p["eps_deg"]))
                    info["gamma_star_deg"] = math.degrees(rprm[I_GSTAR])
                    if gs is not None:
                        info["lambda"] = gs[1]
                    arc = run("III", rprm, t, y, stop_at, code=cont.REST)
                    # the radius of the series from rest, estimated at a high order (the step's
                    # own order gives a rough value): ~102 s for the paper's vehicle
                    info["rest_radius_s"] = _rest_radius(rprm, y)
                    t, y = arc.t, arc.y
                    phases.append(Phase("lift-off from rest", "rest", "series", start,
                                        state(t, y, prm), arc.n_steps))
                    phase_steps0 = acc["steps"]
                    mode = "regular"
                    if arc.status is not None:
                        status, stop_name = arc.status, arc.stop_event
                        break
                    continue
                if phase_start is None:
                    phase_start = start
                exact = None
                if stop_at == t_to and tb == stage.exhaust_time and method in ("I", "II") \
                        and p["mass_flow"] > 0.0:
                    exact = {"I": 1.0 - stage.mass_at(tb) / float(prm[I_M0]),
                             "II": stage.mass_at(tb) / float(prm[I_M0])}[method]
                arc = run(method, prm, t, y, stop_at, end_at=exact)
                t, y = arc.t, arc.y
                if arc.status is not None:
                    status, stop_name = arc.status, arc.stop_event
                    break
                if acc["left"] <= 0 and t < stop_at:
                    status = Status.MAX_STEPS
                    break
            if status is not None or t >= t_limit:
                break
        end_prm = pieces[-1].prm
        if phase_start is not None:
            phases.append(Phase(phase_name, "burn", method, phase_start, state(t, y, end_prm),
                                acc["steps"] - phase_steps0))
        if status is not None or t >= t_limit:
            break
        burnout_state = state(t, y, end_prm)
        info["stage_burnouts"].append(burnout_state)
        if stage.coast_time > 0.0:
            prm = pack_arc(env, thrust=0.0, mass_flow=0.0, m_start=veh.m1 - stage.jettison_mass,
                           t_start=t, x_ref=la.x0, z_ref=la.z0, **stage.coast_aerodynamics())
            start = state(t, y, prm)
            arc = run(method, prm, t, y, min(t + stage.coast_time, t_limit))
            t, y = arc.t, arc.y
            phases.append(Phase(f"coast {k + 1}", "coast", "numeric" if method == "numeric" else "III",
                                start, state(t, y, prm), arc.n_steps))
            if arc.status is not None:
                status, stop_name = arc.status, arc.stop_event
                break
            if t >= t_limit:
                break
    warnings: list[str] = []
    if mode in ("rail", "kick") and pieces:
        what = "launch rail" if mode == "rail" else "vertical rise"
        until = (f"rail_release_speed = {la.rail_release_speed:g} m/s" if la.rail_release_speed
                 else f"rail_length = {la.rail_length:g} m" if la.rail_length
                 else f"kick_speed = {la.kick_speed:g} m/s" if la.kick_speed
                 else f"kick_time = {la.kick_time:g} s")
        warnings.append(f"the {what} was never left ({until} not reached): the flight was "
                        f"constrained to gamma0 until t = {t:.6f} s")
        first = pieces[0]
        phases.insert(0, Phase(what, mode, method, state(la.t0, first.y_a, first.prm),
                               state(t, y, pieces[-1].prm), acc["steps"]))
    warnings.extend(launch_warnings(la))
    if status is None:
        status = Status.CUTOFF if (t_end is not None and t < case.t_final) else Status.BURNOUT
    recs.sort()
    return dict(status=status, stop_name=stop_name, t=t, y=y, pieces=pieces, phases=phases,
                events=recs, n_steps=acc["steps"], error_estimate=acc["err"], info=info,
                burnout=burnout_state if status is Status.BURNOUT else None, warnings=warnings)


def stage_arcs(case: Case, stage, t_ign: float) -> list[tuple[float, float, dict, np.ndarray]]:
    """The powered arcs of ``stage`` ignited at ``t_ign``: ``(t_a, t_b, params, prm)`` for each
    interval of its schedule (:meth:`gravturn.Stage.intervals`, times after ignition), with
    the packed parameters (rates included for a linear schedule)."""
    env, la, veh = case.environment, case.launch, stage.vehicle
    out = []
    for ta, tb, p in stage.intervals():
        prm = pack_arc(env, thrust=p["thrust"], mass_flow=p["mass_flow"], m_start=p["m_start"],
                       t_start=t_ign + ta, area=veh.area, cd=veh.cd, cl=veh.cl,
                       alpha_deg=p["alpha_deg"], eps_deg=p["eps_deg"], x_ref=la.x0,
                       z_ref=la.z0, thrust_rate=p["thrust_rate"],
                       mass_flow_rate=p["mass_flow_rate"], alpha_deg_rate=p["alpha_deg_rate"],
                       eps_deg_rate=p["eps_deg_rate"])
        out.append((ta, tb, p, prm))
    return out


def _refuse_varying_liftoff(mode: str, k: int, t: float) -> None:
    what = {"rest": "a start from rest", "rail": "a launch rail",
            "kick": "a vertical rise"}[mode]
    raise InputError(f"stage.{k + 1}.interpolate", "linear",
                     f"schedules that hold their values while {what} is flown",
                     f"a scheduled quantity varies at t = {t:.6g} s, before the lift-off "
                     f"phase ends (its series assume a constant engine and attitude); start "
                     f"the ramp with an entry after lift-off, or use interpolate = \"step\"")


def last_arc(case: Case) -> tuple[np.ndarray, float, float]:
    """Packed parameters, start and end time of the last powered constant-parameter arc of the
    flight plan (the last schedule interval of the last stage), assuming every stage ignites on
    time; the descending solutions of the two-point problem live there."""
    la = case.launch
    t = la.t0
    for k, st in enumerate(case.stages):
        if k == len(case.stages) - 1:
            ta, tb, _, prm = stage_arcs(case, st, t)[-1]
            return prm, t + ta, t + tb
        t += st.exhaust_time + st.coast_time
    raise AssertionError("a case has at least one stage")
