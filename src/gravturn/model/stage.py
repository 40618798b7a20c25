"""Stages and their schedules: step or linear changes of thrust, flow and attitude, pitch
programs, jettison and coasts; :meth:`Stage.intervals` is the one source of a stage's engine
and mass history."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Iterable

from ..errors import InputError
from .checks import MAX_BURN_TIME, MAX_COAST_TIME, Range, is_real, validate
from .vehicle import VEHICLE_RANGES, Vehicle


@dataclass(frozen=True, kw_only=True, slots=True)
class ScheduleEntry:
    """A change of the engine or attitude within a stage, at ``t`` seconds after ignition.

    With the stage's ``interpolate = "step"`` (the default) the given values replace the
    vehicle's from ``t`` on (the paper's "step-by-step variation" after eq (10)); with
    ``interpolate = "linear"`` they are knots of piecewise-linear schedules (see
    :class:`Stage`).  Series segments never straddle an entry.

    Parameters
    ----------
    t : float
        Time after ignition, s (> 0, before the propellant is exhausted).
    thrust, mass_flow : float, optional
        New thrust (N) and propellant flow (kg/s), e.g. throttling.
    alpha_deg, eps_deg : float, optional
        New angle of attack and thrust-vector angle, degrees.
    """

    t: float
    thrust: float | None = None
    mass_flow: float | None = None
    alpha_deg: float | None = None
    eps_deg: float | None = None

    def __post_init__(self) -> None:
        validate(self, "schedule", SCHEDULE_RANGES)
        if all(getattr(self, k) is None for k in SCHEDULE_QUANTITIES):
            raise InputError("schedule", f"t = {self.t:g}",
                             "at least one of thrust, mass_flow, alpha_deg, eps_deg")


#: The quantities a schedule can change (the keys of a :class:`ScheduleEntry` besides ``t``).
SCHEDULE_QUANTITIES = ("thrust", "mass_flow", "alpha_deg", "eps_deg")

#: How a stage's schedule fills the time between its entries: "step" (piecewise-constant, each
#: entry's values hold until the next) or "linear" (piecewise-linear through the entries).
INTERPOLATIONS = ("step", "linear")

SCHEDULE_RANGES: dict[str, Range] = {
    "t": (0.0, MAX_BURN_TIME, True, False, "s after ignition"),
    "thrust": (0.0, 1.0e12, False, False, "N"),
    "mass_flow": (0.0, 1.0e9, True, False, "kg/s"),
    "alpha_deg": (-90.0, 90.0, True, True, "deg"),
    "eps_deg": (-90.0, 90.0, True, True, "deg"),
}


#: The angles a pitch program can give (:class:`Stage` ``pitch_angle``).
PITCH_ANGLES = ("alpha_deg", "eps_deg")


def pitch_rows(rows: Any, angle: str) -> tuple[tuple[float, float], ...]:
    """A pitch table as a tuple of ``(t, value)`` floats, or an InputError naming the row."""
    allowed = "a list of [t, deg] rows, e.g. pitch = [[10.0, 0.5], [60.0, 3.0]]"
    if isinstance(rows, (str, bytes, dict)) or not isinstance(rows, Iterable):
        raise InputError("stage.pitch", rows, allowed)
    out: list[tuple[float, float]] = []
    lo, hi = SCHEDULE_RANGES[angle][:2]
    for j, row in enumerate(rows, 1):
        if (isinstance(row, (str, bytes, dict)) or not isinstance(row, Iterable)
                or len(row := tuple(row)) != 2 or not all(is_real(v) for v in row)
                or not all(math.isfinite(float(v)) for v in row)):
            raise InputError(f"stage.pitch.{j}", row, "a row [t, value] of two finite numbers "
                             "(s after ignition, deg)")
        t, value = float(row[0]), float(row[1])
        prev = out[-1][0] if out else 0.0
        if not (prev < t <= MAX_BURN_TIME):
            raise InputError(f"stage.pitch.{j}", list(row), f"t > {prev:g} (s): rows in "
                             f"increasing time after ignition")
        if not lo < value < hi:
            raise InputError(f"stage.pitch.{j}", list(row), f"{lo:g} < {angle} < {hi:g} (deg)")
        out.append((t, value))
    return tuple(out)


@dataclass(frozen=True, kw_only=True, slots=True)
class Stage:
    """One powered stage flown in sequence (the paper's "any subsequent powered upper stage").

    Parameters
    ----------
    vehicle : Vehicle
        The stage's mass at ignition (``m0``), engine, propellant and aerodynamics.
    schedule : tuple of ScheduleEntry
        Changes of thrust, flow, alpha, eps (times after ignition).
    interpolate : {"step", "linear"}
        "step" (default): each entry's values hold from its time until the next entry that
        changes them (piecewise-constant).  "linear": each quantity is piecewise-linear through
        its knots -- the vehicle's value at ignition and every entry that gives it -- and holds
        its last knot's value after it; so a thrust given at 60 s only ramps linearly from the
        ignition value to it over 0..60 s (add an entry with the old value to hold it first).
        The mass then falls quadratically within an interval of varying flow.  Linear schedules
        fly with method III and the numeric reference; methods I and II and the two-point
        problem refuse a varying schedule, and so does a lift-off phase flown while a quantity
        varies: a launch rail or a vertical rise needs the values constant while it lasts, a
        start from rest (one series segment) a constant first interval.
    pitch : tuple of (t, value)
        A pitch program: ``pitch_angle`` (deg) at times after ignition (s, > 0, increasing,
        before the propellant is exhausted), as knots of that angle beside the vehicle's value
        at ignition; interpolated as the schedule is (``interpolate``).  The schedule entries
        then do not give that angle.
    pitch_angle : {"alpha_deg", "eps_deg"}
        The angle the pitch program gives: the angle of attack (default) or the thrust angle.
    jettison_mass : float
        Mass dropped at this stage's burn-out (its dry mass), kg.
    coast_time : float
        Unpowered flight after burn-out (and jettison) before the next stage ignites, s.
    coast_area, coast_cd, coast_cl, coast_alpha_deg : float or None
        The aerodynamics of that coast (reference area in m^2, drag and lift coefficients,
        angle of attack in deg).  None (the default) keeps the stage's own: the coast flies
        with the burned-out stage's ``area``, ``cd``, ``cl`` and its vehicle table's
        ``alpha_deg`` (not the last schedule entry's), thrust zero.  See
        :meth:`coast_aerodynamics`.
    """

    vehicle: Vehicle
    schedule: tuple[ScheduleEntry, ...] = ()
    interpolate: str = "step"
    pitch: tuple[tuple[float, float], ...] = ()
    pitch_angle: str = "alpha_deg"
    jettison_mass: float = 0.0
    coast_time: float = 0.0
    coast_area: float | None = None
    coast_cd: float | None = None
    coast_cl: float | None = None
    coast_alpha_deg: float | None = None

    def coast_aerodynamics(self) -> dict[str, float]:
        """``area``, ``cd``, ``cl``, ``alpha_deg``, ``eps_deg`` of the coast after this stage:
        the ``coast_*`` values where given, else the stage vehicle's own (the convention of
        every coast: see the class docstring)."""
        v = self.vehicle
        pick = (lambda own, mine: own if mine is None else mine)
        return {"area": pick(v.area, self.coast_area), "cd": pick(v.cd, self.coast_cd),
                "cl": pick(v.cl, self.coast_cl),
                "alpha_deg": pick(v.alpha_deg, self.coast_alpha_deg), "eps_deg": v.eps_deg}

    def __post_init__(self) -> None:
        if not isinstance(self.vehicle, Vehicle):
            raise InputError("stage.vehicle", type(self.vehicle).__name__, "a gravturn.Vehicle")
        if not isinstance(self.schedule, (tuple, list)):
            raise InputError("stage.schedule", type(self.schedule).__name__,
                             "a tuple or list of gravturn.ScheduleEntry")
        object.__setattr__(self, "schedule", tuple(self.schedule))
        if not isinstance(self.interpolate, str) or self.interpolate not in INTERPOLATIONS:
            raise InputError("stage.interpolate", self.interpolate,
                             'one of "step", "linear"')
        if not isinstance(self.pitch_angle, str) or self.pitch_angle not in PITCH_ANGLES:
            raise InputError("stage.pitch_angle", self.pitch_angle,
                             'one of "alpha_deg", "eps_deg"')
        object.__setattr__(self, "pitch", pitch_rows(self.pitch, self.pitch_angle))
        if not self.pitch and self.pitch_angle != "alpha_deg":
            raise InputError("stage.pitch_angle", self.pitch_angle,
                             "a pitch_angle other than alpha_deg only with a pitch program "
                             "(pitch = [[t, deg], ...])")
        validate(self, "stage", STAGE_RANGES)
        prev = 0.0
        for j, e in enumerate(self.schedule, 1):
            if not isinstance(e, ScheduleEntry):
                raise InputError(f"stage.schedule.{j}", type(e).__name__, "ScheduleEntry items")
            if e.t <= prev:
                raise InputError(f"stage.schedule.{j}.t", e.t,
                                 f"t > {prev:g} (s), entries in increasing time")
            prev = e.t
            if self.pitch and getattr(e, self.pitch_angle) is not None:
                raise InputError(f"stage.schedule.{j}.{self.pitch_angle}",
                                 getattr(e, self.pitch_angle),
                                 f"no {self.pitch_angle} in the schedule of a stage whose "
                                 f"pitch program gives it (pitch_angle)")
        ivs = self.intervals()
        t_exh = ivs[-1][1]
        if self.schedule and self.schedule[-1].t >= t_exh:
            raise InputError(f"stage.schedule.{len(self.schedule)}.t", self.schedule[-1].t,
                             f"0 < t < {t_exh:.6g} (s), before the propellant is exhausted")
        if self.pitch and self.pitch[-1][0] >= t_exh:
            raise InputError(f"stage.pitch.{len(self.pitch)}", list(self.pitch[-1]),
                             f"rows with 0 < t < {t_exh:.6g} (s), before the propellant is "
                             f"exhausted")
        if not t_exh <= MAX_BURN_TIME:
            flows = [j for j, e in enumerate(self.schedule, 1) if e.mass_flow is not None]
            if not flows:  # (the vehicle's own flow, its burn time at the limit to rounding)
                raise InputError("stage.mass_flow", self.vehicle.mass_flow,
                                 f"a flow that burns the propellant within {MAX_BURN_TIME:g} s "
                                 f"of ignition", f"the propellant would last {t_exh:.17g} s")
            # (else a schedule's smaller flow lengthens the vehicle's bounded burn time)
            j = max(flows)
            raise InputError(f"stage.schedule.{j}.mass_flow", self.schedule[j - 1].mass_flow,
                             f"a flow that burns the propellant within {MAX_BURN_TIME:g} s "
                             f"of ignition", f"the propellant would last {t_exh:.6g} s")
        if self.jettison_mass >= self.vehicle.m1:
            raise InputError("stage.jettison_mass", self.jettison_mass,
                             f"0 <= jettison_mass < m1 = {self.vehicle.m1:g} (kg)")

    @property
    def varies(self) -> bool:
        """True if some scheduled quantity changes continuously (a linear schedule with an
        entry that changes a value)."""
        return any(p[k + "_rate"] != 0.0 for _, _, p in self.intervals()
                   for k in SCHEDULE_QUANTITIES)

    def _knots(self) -> dict[str, list[tuple[float, float]]]:
        v = self.vehicle
        knots = {k: [(0.0, float(getattr(v, k)))] for k in SCHEDULE_QUANTITIES}
        for e in self.schedule:
            for k in SCHEDULE_QUANTITIES:
                if getattr(e, k) is not None:
                    knots[k].append((e.t, float(getattr(e, k))))
        knots[self.pitch_angle].extend(self.pitch)
        return knots

    def intervals(self) -> list[tuple[float, float, dict[str, float]]]:
        """The schedule's intervals ``(t_from, t_to, params)`` in s after ignition, up to the
        exhaustion of the propellant; the single source of a stage's engine and mass history.

        ``params`` holds, at ``t_from``: ``thrust``, ``mass_flow``, ``alpha_deg``,
        ``eps_deg``, their rates of change over the interval (``thrust_rate`` in N/s,
        ``mass_flow_rate`` in kg/s^2, ``alpha_deg_rate``, ``eps_deg_rate`` in deg/s; zero for
        a step schedule) and the mass ``m_start`` (kg).
        """
        knots = self._knots()
        linear = self.interpolate == "linear"
        edges = sorted({0.0, *(e.t for e in self.schedule), *(t for t, _ in self.pitch)})
        out = []
        m = self.vehicle.m0
        left = self.vehicle.propellant_mass
        for j, ta in enumerate(edges):
            p: dict[str, float] = {}
            for k in SCHEDULE_QUANTITIES:
                kn = knots[k]
                i = max(i for i, (tk, _) in enumerate(kn) if tk <= ta)
                if linear and i + 1 < len(kn):
                    (t0, v0), (t1, v1) = kn[i], kn[i + 1]
                    rate = (v1 - v0) / (t1 - t0)
                    p[k], p[k + "_rate"] = v0 + rate * (ta - t0), rate
                else:
                    p[k], p[k + "_rate"] = kn[i][1], 0.0
            p["m_start"] = m
            c, r = p["mass_flow"], p["mass_flow_rate"]
            tb = edges[j + 1] if j + 1 < len(edges) else math.inf
            used = c * (tb - ta) + 0.5 * r * (tb - ta) ** 2 if tb < math.inf else math.inf
            if used >= left:
                # exhausted within: c s + r s^2/2 = left (the flow stays positive, so the
                # root is real); the form without cancellation
                s = 2.0 * left / (c + math.sqrt(max(c * c + 2.0 * r * left, 0.0)))
                out.append((ta, ta + s, p))
                return out
            out.append((ta, tb, p))
            m -= used
            left -= used
        raise AssertionError("the last interval is unbounded")

    @property
    def ideal_delta_v(self) -> float:
        """Ideal velocity increment of the stage, m/s: the integral of ``T(t)/m(t)`` over its
        burn (no gravity, drag or steering losses) -- the rocket equation
        ``(T/c) ln(m_a/m_b)`` on each interval of constant thrust and flow, and on an interval
        of a varying linear schedule Gauss-Legendre quadrature (8 panels of 16 points: the
        integrand is analytic there, so this is exact to rounding)."""
        import numpy as np  # numpy's Gauss-Legendre rule; the model imports it only here
        x, wq = np.polynomial.legendre.leggauss(16)
        dv = 0.0
        for ta, tb, p in self.intervals():
            m, c, r = p["m_start"], p["mass_flow"], p["mass_flow_rate"]
            if p["thrust_rate"] == 0.0 and r == 0.0:
                dv += p["thrust"] / c * math.log(m / (m - c * (tb - ta)))
                continue
            for k in range(8):
                a, b = (tb - ta) * k / 8, (tb - ta) * (k + 1) / 8
                s_ = 0.5 * (b - a) * x + 0.5 * (a + b)
                dv += 0.5 * (b - a) * float(np.sum(
                    wq * (p["thrust"] + p["thrust_rate"] * s_) / (m - (c + 0.5 * r * s_) * s_)))
        return dv

    def mass_at(self, t_after_ignition: float) -> float:
        """Mass of the stage at ``t_after_ignition`` (s) with its flow schedule, kg."""
        for ta, tb, p in self.intervals():
            if t_after_ignition <= tb:
                s = t_after_ignition - ta
                return p["m_start"] - p["mass_flow"] * s - 0.5 * p["mass_flow_rate"] * s * s
        return self.vehicle.m1

    @property
    def exhaust_time(self) -> float:
        """Time after ignition when the propellant is exhausted (with the schedule), s."""
        return self.intervals()[-1][1]


STAGE_RANGES: dict[str, Range] = {
    "jettison_mass": (0.0, None, False, True, "kg"),
    "coast_time": (0.0, MAX_COAST_TIME, False, False, "s"),
    "coast_area": VEHICLE_RANGES["area"],
    "coast_cd": VEHICLE_RANGES["cd"],
    "coast_cl": VEHICLE_RANGES["cl"],
    "coast_alpha_deg": VEHICLE_RANGES["alpha_deg"],
}
