"""The ascent figures of a trajectory (max dynamic pressure, max sensed and axial
accelerations) found from its dense output, and the notes on physically surprising results."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

__all__ = ["Ascent", "ascent_of", "notes_of", "G0", "NOTE_MAX_Q_PA", "NOTE_LOW_BURNOUT_M"]

#: Standard gravity (m/s^2), the unit of the accelerations given in g (not the case's ``g``).
G0 = 9.80665
#: A max dynamic pressure above this (Pa) gets a note: launchers are designed for about 30-60 kPa.
NOTE_MAX_Q_PA = 100e3
#: A burn-out less than this (m) above the launch altitude gets a note.
NOTE_LOW_BURNOUT_M = 2000.0


@dataclass(frozen=True, slots=True)
class Ascent:
    """Ascent figures of a flight: the largest dynamic pressure and accelerations, with their
    times.

    Attributes
    ----------
    max_q : float
        Max dynamic pressure ``q = rho v^2 / 2`` over the flight, Pa, with the density of the
        case's atmosphere (the exponential one's ``rho0 exp(-(z - z0)/ell)``, eq (4b), or the
        standard atmosphere's at ``z``), ``v`` the speed relative to the air.
    t_max_q, z_max_q : float
        Its time (s) and altitude (m).
    max_accel_g : float
        Max magnitude of the sensed acceleration (the specific force an accelerometer on board
        measures, the "g load"), in units of the standard gravity :data:`G0` = 9.80665 m/s^2:
        ``|dv/dt - g|`` with ``g`` gravity and, on a round earth, the rotating local frame's
        terms (the free flight's rate without thrust and air), i.e. ``|thrust + aerodynamic
        force| / m`` in free flight, eq (1); on a launch rail it includes the rail's reaction.
    t_max_accel_g : float
        Its time, s.
    max_axial_accel_g : float
        Max of the sensed acceleration along the rocket axis ``R(alpha) vhat`` (positive forward:
        ``(T cos(eps) - q S CD)/m`` in free flight, CD being the axial-force coefficient of (3b)),
        in g.
    t_max_axial_accel_g : float
        Its time, s.
    max_mach : float or None
        Max Mach number ``v / a(z)`` (the speed relative to the air, the standard atmosphere's
        speed of sound, :meth:`gravturn.Environment.speed_of_sound`) below 86 km, where the
        standard gives a temperature; None in the exponential atmosphere, which has no speed
        of sound.
    t_max_mach : float or None
        Its time, s.
    """

    max_q: float
    t_max_q: float
    z_max_q: float
    max_accel_g: float
    t_max_accel_g: float
    max_axial_accel_g: float
    t_max_axial_accel_g: float
    max_mach: float | None = None
    t_max_mach: float | None = None

    def to_dict(self) -> dict[str, Any]:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}



# --- ascent figures ------------------------------------------------------------------------
#: Sample points per series segment (or numeric step) before the refinement: a segment is
#: shorter than the radius of convergence, so q and the accelerations are smooth and at most
#: unimodal on a few samples.
_SAMPLES_PER_SEGMENT = 8
#: Absolute time tolerance of the bounded Brent refinement, s.
_XATOL = 1e-10


def _piece_grid(pc) -> np.ndarray:
    """Sample times of one dense-output piece: every segment's ends and points between."""
    lo, hi = sorted((float(pc.t_a), float(pc.t_b)))
    if hi <= lo:
        return np.array([lo])
    knots = {lo, hi}
    for seg in pc.segments:
        knots.add(seg[0])
        knots.add(seg[1])
    knots = np.array(sorted(k for k in knots if lo <= k <= hi))
    fr = np.linspace(0.0, 1.0, _SAMPLES_PER_SEGMENT + 1)[:-1]
    ts = (knots[:-1, None] + np.diff(knots)[:, None] * fr).ravel()
    return np.append(ts, hi)


def _without_forces(prm: np.ndarray) -> np.ndarray:
    """A copy of the packed ``prm`` of an arc without thrust and air (its rate is gravity and
    the round earth's frame terms alone), in the exponential atmosphere's slot layout."""
    from .dynamics import I_ATM, I_DT, I_KA, I_PA, I_T, I_XA
    p = np.array(prm, dtype=float)
    p[[I_T, I_DT, I_KA, I_PA, I_XA, I_ATM]] = 0.0
    return p


def _piece_figures(case, pc) -> Callable[[np.ndarray], np.ndarray]:
    """``f(ts) -> (4, n)``: dynamic pressure (Pa), sensed acceleration magnitude and its axial
    component (m/s^2), Mach number (-inf without a speed of sound) on one piece at times
    ``ts`` (-inf where undefined)."""
    from .dynamics import (I_AL, I_ATM, I_DAL, I_GCOS, I_GSIN, I_RCOS, I_RSIN, I_T0,
                           air_ratios, layered_prm)
    from .series.job import METHOD_III, RAIL
    from .series.kernels import rate
    prm = pc.prm
    # the density: rho_ref times the arc's density ratio (rho0, or 1 for the standard
    # atmosphere's layers, whose ratio is the density)
    env = case.environment
    layered = prm[I_ATM] == 2.0
    rho_ref = 1.0 if layered else env.rho0
    al0, dal, t_arc = float(prm[I_AL]), float(prm[I_DAL]), float(prm[I_T0])
    code = RAIL if pc.rail else METHOD_III
    e_rest = (float(prm[I_RCOS]), float(prm[I_RSIN])) if pc.rail else \
        (float(prm[I_GCOS]), float(prm[I_GSIN]))  # (the rail's; the start from rest's gamma*)
    unforced = _without_forces(prm)

    def f(ts: np.ndarray) -> np.ndarray:
        Y = pc.evaluate(ts)
        res = np.empty((4, ts.shape[0]))
        for i in range(ts.shape[0]):
            y = Y[i]
            v = math.hypot(y[2], y[3])
            if v > 0.0:
                eu, ew = (y[2] / v, y[3] / v) if not pc.rail else e_rest
            else:  # at rest: the velocity direction is that of the start
                eu, ew = e_rest
                y = np.array([y[0], y[1], 1e-150 * eu, 1e-150 * ew])
            # a series piece in the standard atmosphere crosses layers: each sample in its own
            p = layered_prm(prm, float(Y[i, 1]))
            out = rate(code, float(ts[i]) - t_arc, y, p)
            # the sensed acceleration: dv/dt less gravity and the round earth's frame terms
            # (the free flight's rate with no thrust and no air)
            frame = rate(METHOD_III, float(ts[i]) - t_arc, y, unforced)
            au, aw = out[2] - frame[2], out[3] - frame[3]
            alpha = al0 + dal * (float(ts[i]) - t_arc)  # the arc's angle of attack at t
            ca, sa = math.cos(alpha), math.sin(alpha)
            res[0, i] = 0.5 * rho_ref * air_ratios(float(Y[i, 1]), p)[0] * v * v
            res[1, i] = math.hypot(au, aw)
            res[2, i] = au * (ca * eu - sa * ew) + aw * (sa * eu + ca * ew)
            a_snd = env.speed_of_sound(float(Y[i, 1]))
            res[3, i] = -math.inf if a_snd is None else v / a_snd
        return np.where(np.isfinite(res), res, -np.inf)
    return f


def _finite(v: float) -> float:
    """``v``, or the largest double for a figure undefined there (+inf: the Mach number above
    86 km), which Brent's parabolas cannot take."""
    return float(v) if math.isfinite(v) else 1.7976931348623157e308


def ascent_of(traj: Any) -> Ascent:  # traj: a gravturn.Trajectory
    """The :class:`Ascent` figures of ``traj`` from its dense output.

    Each piece (an arc between phase boundaries, schedule changes, stagings) is sampled at
    :data:`_SAMPLES_PER_SEGMENT` points per series segment, its ends included (so the jump of
    the acceleration at a staging is seen from both sides), and the best sampled maxima are
    refined by bounded Brent minimisation (``scipy.optimize.minimize_scalar``) between their
    neighbouring samples.
    """
    from scipy.optimize import minimize_scalar
    best = [(-math.inf, traj.t_start)] * 4
    for pc in traj.pieces:
        f = _piece_figures(traj.case, pc)
        ts = _piece_grid(pc)
        vals = f(ts)
        for j in range(4):
            row = vals[j]
            if not np.isfinite(row).any():
                continue  # (no figure on this piece: no Mach number without a temperature)
            cand = [int(np.argmax(row))]
            if ts.size > 2:  # the largest sampled local maxima, then refined
                inner = np.flatnonzero((row[1:-1] >= row[:-2]) & (row[1:-1] >= row[2:])) + 1
                cand += [int(i) for i in inner[np.argsort(row[inner])[::-1][:3]]]
            for i in dict.fromkeys(cand):
                if row[i] > best[j][0]:
                    best[j] = (float(row[i]), float(ts[i]))
                if 0 < i < ts.size - 1:
                    r = minimize_scalar(lambda t: _finite(-f(np.array([t]))[j, 0]),
                                        method="bounded",
                                        bounds=(ts[i - 1], ts[i + 1]), options={"xatol": _XATOL})
                    if -r.fun > best[j][0]:
                        best[j] = (float(-r.fun), float(r.x))
    (q, tq), (a, ta), (ax, tax), (mach, tm) = best
    zq = float(traj(tq).z) if math.isfinite(q) else math.nan
    known = math.isfinite(mach)
    return Ascent(max_q=q, t_max_q=tq, z_max_q=zq, max_accel_g=a / G0, t_max_accel_g=ta,
                  max_axial_accel_g=ax / G0, t_max_axial_accel_g=tax,
                  max_mach=mach if known else None, t_max_mach=tm if known else None)


def notes_of(traj: Any) -> tuple[str, ...]:
    """The notes of :attr:`Trajectory.notes`."""
    from scipy.optimize import brentq
    notes = []
    t_back = None
    for pc in traj.pieces:
        ts = _piece_grid(pc)
        Y = pc.evaluate(ts)
        u, w = Y[:, 2], Y[:, 3]
        cross = np.flatnonzero((u[:-1] > 0.0) & (u[1:] < 0.0) & (w[1:] > 0.0))
        if cross.size:
            i = int(cross[0])
            t_back = brentq(lambda t: pc.evaluate(np.array([t]))[0, 2], ts[i], ts[i + 1],
                            xtol=1e-9)
            break
    s0 = traj(traj.t_start)
    if s0.u < 0.0 and s0.w > 0.0:
        notes.append(f"the flight path angle is above 90 deg from the start "
                     f"({s0.gamma_deg:.4g} deg: the rocket flies backwards, x decreasing)")
    elif t_back is not None:
        notes.append(f"the flight path angle passed 90 deg at t = {t_back:.4f} s (the rocket "
                     f"flies backwards, x decreasing)")
    b, z0 = traj.burnout, traj.case.launch.z0
    if b is not None and b.z - z0 < NOTE_LOW_BURNOUT_M:
        where = "below 2 km" if z0 == 0.0 else f"less than 2 km above the launch (z0 = {z0:.6g} m)"
        notes.append(f"burn-out {where} (z1 = {b.z:.6g} m)")
    q = traj.max_q
    if q > NOTE_MAX_Q_PA:
        notes.append(f"max dynamic pressure {q / 1e3:.4g} kPa (t = {traj.t_max_q:.4g} s) exceeds "
                     f"{NOTE_MAX_Q_PA / 1e3:g} kPa, beyond what launchers are designed for")
    return tuple(notes)


