"""The lift-off phases: the launch forms (a regular start, the analytic start from rest, a launch
rail, a vertical rise and pitch-over kick) as a tagged union, and what flying them needs (the
direction gamma* from rest, the rail's parameters and checks, the kick's turn)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..dynamics import I_RCOS, I_RSIN, I_RX, I_RZ, ArcEngine
from ..errors import InputError, LaunchError
from ..model import Case, Launch, cos_sin_deg
from ..model.events import PITCH_OVER, RAIL_RELEASE
from ..series import liftoff, rest_round
from ..series import radius

__all__ = ["Regular", "FromRest", "Rail", "Rise", "Liftoff", "liftoff_of", "until_text",
           "rest_direction", "rest_balance", "rest_prm",
           "rest_radius", "rail_prm", "check_rail", "release_checks", "kick_speed", "turned",
           "launch_warnings",
           "refuse_varying_liftoff", "GAMMA_STAR_TOL_DEG", "near_resonance", "NEAR_RESONANCE"]

#: A launch angle given for a start from rest is accepted if within this of gamma* (deg).
GAMMA_STAR_TOL_DEG = 1e-3


@dataclass(frozen=True)
class Regular:
    """A start with a speed > 0 along its flight path angle: free flight from the first step."""

    mode = "regular"


@dataclass(frozen=True)
class FromRest:
    """The analytic start from rest along gamma* (one series segment, then free flight)."""

    mode = "rest"


@dataclass(frozen=True)
class Rail:
    """A launch rail at ``gamma_deg``, left at ``length`` (m along it) or ``release_speed``
    (m/s), whichever is given."""

    gamma_deg: float
    length: float | None
    release_speed: float | None
    mode = "rail"
    label = "launch rail"
    event = RAIL_RELEASE


@dataclass(frozen=True)
class Rise:
    """A vertical rise from rest, ended by the pitch-over kick at ``kick_time`` (s after t0) or
    ``kick_speed`` (m/s), which tilts the velocity ``kick_deg`` downrange."""

    kick_time: float | None
    kick_speed: float | None
    kick_deg: float
    gamma_deg = 90.0
    mode = "kick"
    label = "vertical rise"
    event = PITCH_OVER


Liftoff = Regular | FromRest | Rail | Rise


def liftoff_of(la: Launch) -> Liftoff:
    """The lift-off form of a launch (decoded once from its optional fields)."""
    mode = la.mode
    if mode == "rail":
        return Rail(la.gamma_deg, la.rail_length, la.rail_release_speed)
    if mode == "kick":
        return Rise(la.kick_time, la.kick_speed, la.kick_deg)
    return FromRest() if mode == "rest" else Regular()


def until_text(form: Rail | Rise) -> str:
    """What ends a constrained lift-off phase, as the case gives it."""
    if isinstance(form, Rail):
        return (f"rail_release_speed = {form.release_speed:g} m/s" if form.release_speed
                else f"rail_length = {form.length:g} m")
    return (f"kick_speed = {form.kick_speed:g} m/s" if form.kick_speed
            else f"kick_time = {form.kick_time:g} s")


def thrust_warning(stage: int, where: str, t: float, z: float, acting: float) -> list[str]:
    """The warning, if any, that the thrust acting on stage ``stage`` (1-based), ``thrust -
    p(z) exit_area``, is negative at ``where`` (time ``t``, altitude ``z``): the ambient
    pressure pushes the vehicle back (the case's check covers the first stage at z0 only)."""
    if acting >= 0.0:
        return []
    return [f"stage {stage}: the thrust acting, thrust - p(z) exit_area, is negative at "
            f"{where}, t = {t:.6f} s, z = {z:.6g} m ({acting:.6g} N): the ambient pressure "
            f"pushes the vehicle back"]


def launch_warnings(la) -> list[str]:
    """Warnings about the launch state itself (shared by every path of :func:`gravturn.simulate`)."""
    if la.mode == "regular" and 0.0 < la.speed < 1.0:
        return [f"the start speed {la.speed:g} m/s is nearly rest: the trajectory is very "
                f"sensitive to the initial direction (solutions depart from gamma* as "
                f"t^lambda); consider the analytic start from rest (speed = 0)"]
    return []


def rest_balance(case: Case, thrust: float) -> tuple[float, float]:
    """What the order 0 of a start from rest balances: the thrust acting at the launch point,
    ``thrust - p(z0) exit_area`` (N, as the kernels expand it), and the effective gravity there,
    ``g`` on the flat earth, ``mu/r0^2 - Om^2 r0`` on a round one (m/s^2; the Coriolis term
    vanishes at rest; docs/theory.md, "Lift-off from rest")."""
    la, env = case.launch, case.environment
    g = env.weight_at(la.z0)
    if not case.layered_air:
        return thrust, g
    from ..dynamics import pack, thrust_loss
    return thrust - thrust_loss(pack(case), la.z0), g


#: A start from rest whose exponent lambda is within this of an integer >= 1 gets a warning.
NEAR_RESONANCE = 1e-2


def near_resonance(lam: float) -> list[str]:
    """The warning of a start from rest near resonance: ``lambda`` within
    :data:`NEAR_RESONANCE` of an integer ``n >= 1`` (refused within 1e-9:
    :func:`rest_direction`), where the series' order-``n`` coefficient grows as
    ``1/(n - lambda)`` and the neighbouring solutions, departing as ``t^lambda``, are nearly
    power series themselves: the analytic start is still the one power series, but a short
    one, and the flight hangs on the vehicle's numbers."""
    n = round(lam)
    if n < 1 or abs(lam - n) >= NEAR_RESONANCE:
        return []
    return [f"the start from rest is near resonance: lambda = {lam:.9g} is within "
            f"{abs(lam - n):.2g} of {n} (its series' order {n} grows as 1/({n} - lambda), its "
            f"radius shrinks, and the flight from rest is very sensitive to T, m0 and "
            f"alpha+eps); a launch rail or a vertical rise with a kick avoids it"]


def rest_direction(case: Case, thrust: float, alpha_deg: float, eps_deg: float) -> float:
    """gamma* (rad) for a start from rest, or raise :class:`LaunchError` explaining why not
    (the balance of :func:`rest_balance`: ``cos(gamma*) = Ta sin(alpha+eps) / (m0 g_eff)``)."""
    la, m0 = case.launch, case.vehicle.m0
    thrust, g = rest_balance(case, thrust)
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
            f"lambda = g sin(gamma*) / [(T/m0) cos(alpha+eps) - g sin(gamma*)] = {lam:.12g} (g "
            f"the effective gravity, T the thrust acting at launch) is "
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


def rest_prm(case: Case) -> np.ndarray:
    """A copy of the first arc's packed parameters (:func:`gravturn.dynamics.pack`) with the
    direction gamma* of the case's start from rest: what every series about a start from rest
    expands with (the flight's first segment, the global series, the paper's Table 2, the
    recipe).  Refused (InputError) when that arc's linear schedule varies: the series from
    rest assume a constant engine."""
    from ..dynamics import I_VARY, pack, with_gamma_star
    prm = pack(case)
    if prm[I_VARY]:
        raise InputError("stage.1.interpolate", "linear", "a constant first interval for a "
                         "series about a start from rest",
                         "the series from rest assume a constant engine and attitude")
    v = case.vehicle
    return with_gamma_star(prm, rest_direction(case, v.thrust, v.alpha_deg, v.eps_deg))


def rest_radius(prm: np.ndarray, y0: np.ndarray, order: int = 60) -> float:
    """The radius of convergence (s) of the series from rest of ``prm`` at ``y0``, estimated at
    ``order``: the paper's recurrence (:mod:`gravturn.series.liftoff`) on its flat earth and
    air, else :mod:`gravturn.series.rest_round`'s."""
    from ..dynamics import I_ATM, I_MU
    series = rest_round.round_rest_series if prm[I_MU] != 0.0 or prm[I_ATM] != 0.0 \
        else liftoff.rest_series
    C = series(prm, float(y0[0]), float(y0[1]), order)
    return float(radius.estimate(C))


def rail_prm(prm: np.ndarray, gamma_deg: float, x: float, z: float) -> np.ndarray:
    prm = prm.copy()
    c_r, s_r = cos_sin_deg(gamma_deg)
    prm[I_RCOS], prm[I_RSIN], prm[I_RX], prm[I_RZ] = c_r, s_r, x, z
    return prm


def check_rail(engine: ArcEngine, m: float, g: float, gamma_deg: float, v_along: float) -> None:
    """Refuse a rail on which the vehicle starting at rest cannot accelerate."""
    thrust_along = engine.thrust * cos_sin_deg(engine.alpha_deg + engine.eps_deg)[0]
    weight_along = m * g * cos_sin_deg(gamma_deg)[1]
    if v_along == 0.0 and thrust_along <= weight_along:
        raise LaunchError("launch.gamma_deg", gamma_deg,
                          "a rail angle with T cos(alpha+eps) > m g sin(gamma0)",
                          f"the vehicle cannot accelerate on the rail: thrust along it "
                          f"{thrust_along:.6g} N <= weight along it {weight_along:.6g} N")


def release_checks(events, form) -> tuple:
    """The events checked where a rail or a vertical rise ends (:func:`gravturn.flight.fly`:
    one that holds at the release and was crossed since the launch ends the flight there,
    before the release or the kick): the terminal ones, on a rail but the path angle's (the
    rail's own angle)."""
    return tuple(e for e in events if e.terminal and not (
        e.kind == "path_angle" and isinstance(form, Rail)))


def kick_speed(u, w):
    """The speed a pitch-over kick keeps, ``sqrt(u^2 + w^2)`` (floats or arrays): correctly
    rounded from the same products and sum either way, so that a sweep's rows turned at once
    and one flight's state agree to the bit (``math.hypot`` and numpy's differ in the last
    bit)."""
    return np.sqrt(u * u + w * w)


def turned(y: np.ndarray, gamma_deg: float) -> np.ndarray:
    """The state ``y`` with its velocity turned to the path angle ``gamma_deg`` at its speed
    (:func:`kick_speed`): the pitch-over kick."""
    sp = float(kick_speed(float(y[2]), float(y[3])))
    c, s = cos_sin_deg(gamma_deg)
    return np.array([y[0], y[1], sp * c, sp * s])


def refuse_varying_liftoff(form: "Liftoff", case: Case, k: int, t_ign: float, t: float,
                           engine: ArcEngine) -> None:
    """Refuse a lift-off phase flown while a linear schedule varies, naming the knot that ends
    the ramp (the schedule entry or pitch row), the quantity and how the phase ends."""
    from ..model import SCHEDULE_QUANTITIES
    stage = case.stages[k]
    q = next(q for q in SCHEDULE_QUANTITIES if getattr(engine, q + "_rate") != 0.0)
    t_rel = t - t_ign
    if stage.pitch and q == stage.pitch_angle:
        j = next(j for j, (tk, _) in enumerate(stage.pitch, 1) if tk > t_rel)
        field, value, t_knot = f"stage.{k + 1}.pitch.{j}", list(stage.pitch[j - 1]), \
            stage.pitch[j - 1][0]
    else:
        j = next(j for j, e in enumerate(stage.schedule, 1)
                 if e.t > t_rel and getattr(e, q) is not None)
        field, value, t_knot = f"stage.{k + 1}.schedule.{j}.{q}", \
            getattr(stage.schedule[j - 1], q), stage.schedule[j - 1].t
    if isinstance(form, FromRest):
        phase = "the start from rest (one series segment of constant engine and attitude)"
    else:
        phase = f"the {form.label} (until {until_text(form)})"
    raise InputError(field, value, f"a knot that leaves {q} constant during {phase}",
                     f"interpolate = \"linear\" ramps {q} towards this knot at {t_knot:g} s "
                     f"after ignition, and the lift-off phase was still on at {t_rel:.6g} s; "
                     f"hold {q} with a knot after lift-off, or use interpolate = \"step\"")
