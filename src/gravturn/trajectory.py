"""The result of a simulation: one trajectory type for every method, with a status.

:class:`Trajectory` holds the status, the end (and burn-out) state, the list of series segments
(order, step, error and radius estimates) and the dense output: ``traj(t)`` gives the state at any
time of the flight from the stored coefficients.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Callable, NamedTuple

import numpy as np

from .ascent import G0, NOTE_LOW_BURNOUT_M, NOTE_MAX_Q_PA, Ascent, ascent_of, notes_of

if TYPE_CHECKING:  # pragma: no cover
    from .model import Case

__all__ = ["Status", "State", "Segment", "Phase", "Ascent", "Trajectory", "G0",
           "NOTE_MAX_Q_PA", "NOTE_LOW_BURNOUT_M"]



class Status(enum.Enum):
    """How a trajectory ended.  The value is the message a user reads."""

    BURNOUT = "burn-out: the propellant is exhausted"
    CUTOFF = "engine cut-off at the requested end time"
    GROUND_IMPACT = "ground impact before burn-out"
    SPEED_ZERO = ("the speed fell to zero: the gravity-turn model is singular there (thrust and "
                  "drag follow the velocity direction)")
    EVENT = "a terminal event ended the flight"
    NONFINITE = "a non-finite value appeared (the speed reached zero or a value overflowed)"
    STEP_COLLAPSE = "the step size collapsed (a singularity of the solution, e.g. speed near zero)"
    MAX_STEPS = "the step budget (max_steps) was spent before the end"
    INTEGRATOR_FAILED = "the numerical integrator failed"

    @property
    def code(self) -> str:
        """Short machine-readable name, e.g. ``"burnout"``."""
        return self.name.lower()

    @property
    def reached_end(self) -> bool:
        """True when the flight reached the requested end (burn-out or cut-off)."""
        return self in (Status.BURNOUT, Status.CUTOFF)

    @property
    def ended_early(self) -> bool:
        """True for a flight that stopped before the requested end for any reason."""
        return not self.reached_end


class State(NamedTuple):
    """A state of the flight (scalars, or arrays of equal length for several times).

    An immutable named tuple (cheap to make: a sweep creates millions).

    Attributes
    ----------
    t : time, s
    x, z : downrange and altitude, m
    u, w : horizontal and vertical velocity, m/s
    mass : vehicle mass ``m0 - c (t - t0)``, kg
    """

    t: Any
    x: Any
    z: Any
    u: Any
    w: Any
    mass: Any

    @property
    def speed(self) -> Any:
        """Speed ``sqrt(u^2 + w^2)``, m/s."""
        return np.hypot(self.u, self.w) if isinstance(self.u, np.ndarray) else math.hypot(self.u, self.w)

    @property
    def gamma(self) -> Any:
        """Flight path angle ``atan2(w, u)``, rad."""
        return np.arctan2(self.w, self.u) if isinstance(self.u, np.ndarray) else math.atan2(self.w, self.u)

    @property
    def gamma_deg(self) -> Any:
        """Flight path angle, degrees."""
        return np.degrees(self.gamma) if isinstance(self.u, np.ndarray) else math.degrees(self.gamma)

    def as_array(self) -> np.ndarray:
        """``(x, z, u, w)`` as a float array (shape (4,) or (4, n))."""
        return np.array([self.x, self.z, self.u, self.w], dtype=float)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict: t, x, z, u, w, speed, gamma_deg, mass."""
        conv = (lambda a: a.tolist()) if isinstance(self.u, np.ndarray) else float
        return {"t": conv(self.t), "x": conv(self.x), "z": conv(self.z), "u": conv(self.u),
                "w": conv(self.w), "speed": conv(self.speed), "gamma_deg": conv(self.gamma_deg),
                "mass": conv(self.mass)}


@dataclass(frozen=True, slots=True)
class Segment:
    """One piece of a piecewise solution.

    Attributes
    ----------
    t_start, t_end : float
        Time span of the segment, s.
    order : int
        Series order (8 for the DOP853 reference).
    step : float
        Step in the method's own independent variable (t in s, tau or mu).
    error_estimate : float or None
        Relative size of the last retained term (None for the numerical reference).
    radius_estimate : float or None
        Estimate of the radius of convergence about ``t_start`` (Domb-Sykes, or the root test
        where it does not apply; see :mod:`gravturn.series.radius`), in seconds.
    """

    t_start: float
    t_end: float
    order: int
    step: float
    error_estimate: float | None
    radius_estimate: float | None

    def to_dict(self) -> dict[str, Any]:
        return {"t_start": self.t_start, "t_end": self.t_end, "order": self.order,
                "step": self.step, "error_estimate": self.error_estimate,
                "radius_estimate": self.radius_estimate}


@dataclass(frozen=True, slots=True)
class Phase:
    """A named part of the flight (lift-off from rest, launch rail, vertical rise, a stage's
    burn, a coast) with its start and end states."""

    name: str
    kind: str
    method: str
    start: State
    end: State
    steps: int

    @property
    def t_start(self) -> float:
        return self.start.t

    @property
    def t_end(self) -> float:
        return self.end.t

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "kind": self.kind, "method": self.method,
                "steps": self.steps, "start": self.start.to_dict(), "end": self.end.to_dict()}


class _Later:
    """The type of :data:`LATER`: one instance, kept as itself by copy and pickle (a bare
    ``object()`` would come back from them as a different object, no longer recognised)."""

    __slots__ = ()

    def __reduce__(self) -> str:
        return "LATER"

    def __repr__(self) -> str:
        return "LATER"


#: A field of a :class:`Trajectory` to be made on first use from the pair ``(make, data)``
#: its lean constructor keeps (see ``Trajectory._resolved``).
LATER = _Later()


class Trajectory:
    """A computed flight: status, end state, phases, segments, events and dense output.

    Call it with a time (or an array of times) in the flight to get a :class:`State`.
    Instances are made by :func:`gravturn.simulate`; treat them as read-only.
    """

    __slots__ = ("case", "method", "tol", "status", "_message", "end", "_error_estimate",
                 "t_start", "n_steps", "order", "warnings", "_pieces", "_phases", "_info",
                 "_burnout", "_segments", "_events", "_raw_events", "_later", "_ascent",
                 "_notes")

    def __init__(self, *, case: "Case", method: str, tol: float, status: Status,
                 message: str | _Later, end: State, t_start: float, n_steps: int,
                 order: int, pieces: list, phases: tuple = (), raw_events: list = (),
                 error_estimate: float | None = None, burnout: State | None = None,
                 info: dict | None = None, warnings: tuple[str, ...] = (),
                 later: tuple[Callable[[Any, str], Any], Any] | None = None):
        self._fill(case, method, tol, status, message, end, t_start, n_steps, order, pieces,
                   tuple(phases), info if info is not None else {}, error_estimate, burnout,
                   warnings, list(raw_events), later)

    @classmethod
    def _lean(cls, *args) -> "Trajectory":
        """The constructor of the lean single-kernel paths: the positional arguments of
        :meth:`_fill`, taken as they are (``pieces``, ``phases``, ``info``, ``message`` and
        ``error_estimate`` may be :data:`LATER`, made on first use)."""
        self = object.__new__(cls)
        self._fill(*args)
        return self

    def _fill(self, case, method, tol, status, message, end, t_start, n_steps, order, pieces,
              phases, info, error_estimate, burnout, warnings, raw_events=(), later=None):
        self._later = later
        self.case = case
        self.method = method
        self.tol = tol
        self.status = status
        self._message = message
        self.end = end
        self.t_start = t_start
        self.n_steps = n_steps
        self.order = order
        self._pieces = pieces
        self._phases = phases
        self._error_estimate = error_estimate
        self._info = info
        self.warnings = warnings
        self._burnout = burnout
        self._raw_events = raw_events
        self._segments: tuple[Segment, ...] | None = None
        self._events: tuple[Any, ...] | None = None
        self._ascent: Ascent | None = None
        self._notes: tuple[str, ...] | None = None

    def _resolved(self, slot: str, convert: Callable | None = None) -> Any:
        """The value in ``slot``; where the constructor left :data:`LATER`, it is made on first
        use by ``make(data, slot)`` of the pair ``(make, data)`` given as ``later`` (one tuple
        of the kernel's outputs instead of a closure per field: the hot path of sweeps and
        benchmarks makes a trajectory in a few microseconds), passed through ``convert`` and
        stored."""
        value = getattr(self, slot)
        if value is not LATER:
            return value
        make, data = self._later
        value = make(data, slot)
        if convert is not None:
            value = convert(value)
        setattr(self, slot, value)
        return value

    @property
    def pieces(self) -> list:
        """The dense-output pieces of the flight (one per arc)."""
        return self._resolved("_pieces")

    # --- results --------------------------------------------------------------------------
    @property
    def phases(self) -> tuple[Phase, ...]:
        """The named parts of the flight (lift-off, stage burns, coasts), with start/end states."""
        return self._resolved("_phases", tuple)

    @property
    def info(self) -> dict:
        """Extra results: gamma*, lambda and the radius of the start from rest, the burn-out state
        of every stage, rail release and kick times."""
        return self._resolved("_info")

    @property
    def message(self) -> str:
        """What happened, with the numbers (time and state at the end)."""
        return self._resolved("_message")

    @property
    def error_estimate(self) -> float | None:
        """Sum over steps of the relative size of the last retained term (None for the numerical
        reference)."""
        return self._resolved("_error_estimate")

    @property
    def burnout(self) -> State | None:
        """The (last stage's) burn-out state, or None if the flight ended before burn-out."""
        return self._burnout

    @property
    def t_end(self) -> float:
        """Time at which the trajectory ends, s."""
        return float(self.end.t)

    @property
    def segments(self) -> tuple[Segment, ...]:
        """The pieces of the solution, in time order."""
        if self._segments is None:
            from .series import radius
            segs = []
            for pc in self.pieces:
                for ta, tb, order, step, err, rad in pc.segments:
                    r = None if rad is None else float(radius.estimate(rad[0]) * rad[1])
                    segs.append(Segment(ta, tb, order, step, err, r))
            segs.sort(key=lambda g: min(g.t_start, g.t_end))  # time order, also for backward arcs
            self._segments = tuple(segs)
        return self._segments

    @property
    def events(self) -> tuple[Any, ...]:
        """Located events (:class:`gravturn.EventRecord`), in time order."""
        if self._events is None:
            from .events import EventRecord
            out = []
            for te, name, term in self._raw_events:
                st = self.end if (term and te == self.end.t) else self(te)
                out.append(EventRecord(name, float(te), st, bool(term)))
            self._events = tuple(out)
        return self._events

    # --- ascent figures and notes (made on first use: sweeps make millions of trajectories) --
    @property
    def ascent(self) -> Ascent:
        """The ascent figures (max dynamic pressure, max sensed accelerations) of the flight,
        found from the dense output (see :class:`Ascent` and :func:`gravturn.ascent.ascent_of`)."""
        if self._ascent is None:
            self._ascent = ascent_of(self)
        return self._ascent

    @property
    def max_q(self) -> float:
        """Max dynamic pressure ``rho v^2 / 2`` over the flight, Pa (:class:`Ascent`)."""
        return self.ascent.max_q

    @property
    def t_max_q(self) -> float:
        """Time of the max dynamic pressure, s."""
        return self.ascent.t_max_q

    @property
    def z_max_q(self) -> float:
        """Altitude of the max dynamic pressure, m."""
        return self.ascent.z_max_q

    @property
    def max_accel_g(self) -> float:
        """Max sensed acceleration ``|thrust + aerodynamic force| / m`` (the g load), in units
        of :data:`G0` (:class:`Ascent`)."""
        return self.ascent.max_accel_g

    @property
    def t_max_accel_g(self) -> float:
        """Time of the max sensed acceleration, s."""
        return self.ascent.t_max_accel_g

    @property
    def max_axial_accel_g(self) -> float:
        """Max sensed acceleration along the rocket axis ``R(alpha) vhat``, in g."""
        return self.ascent.max_axial_accel_g

    @property
    def t_max_axial_accel_g(self) -> float:
        """Time of the max axial sensed acceleration, s."""
        return self.ascent.t_max_axial_accel_g

    @property
    def max_mach(self) -> float | None:
        """Max Mach number: None, the exponential atmosphere has no speed of sound."""
        return self.ascent.max_mach

    @property
    def notes(self) -> tuple[str, ...]:
        """One-line notes on physically surprising results, each tested against a fixed
        threshold:

        * the flight path angle passes 90 deg (u changes sign while climbing: the rocket flies
          backwards, x decreasing), or is above 90 deg from the start;
        * burn-out less than :data:`NOTE_LOW_BURNOUT_M` (2 km) above the launch altitude;
        * a max dynamic pressure above :data:`NOTE_MAX_Q_PA` (100 kPa; launchers are designed
          for about 30-60 kPa).
        """
        if self._notes is None:
            self._notes = notes_of(self)
        return self._notes

    def _piece_index(self, ts: np.ndarray) -> np.ndarray:
        starts = np.array([min(p.t_a, p.t_b) for p in self.pieces])
        return np.clip(np.searchsorted(starts, ts, side="right") - 1, 0, len(self.pieces) - 1)

    def __call__(self, t: Any) -> State:
        """State at time(s) ``t`` from the dense output.

        Parameters
        ----------
        t : float or array_like of float
            A time, or a 1-D sequence or array of times, s, within the span of the trajectory
            (Python or numpy reals; bools, None, strings, complex and n-D arrays are refused).

        Returns
        -------
        State
            Floats for a scalar ``t``, arrays for a sequence.

        Raises
        ------
        InputError
            For a ``t`` of another type or shape, or a time that is not finite or outside the
            span.
        """
        lo, hi = sorted((self.t_start, self.t_end))
        span = f"{lo:.15g} <= t <= {hi:.15g} (s), the span of this trajectory"
        ts, scalar = _times(t, span)
        tol = 1e-12 * max(hi - lo, 1.0)
        bad = ~np.isfinite(ts) | (ts < lo - tol) | (ts > hi + tol)
        if np.any(bad):
            from .errors import InputError
            raise InputError("t", float(ts[bad][0]), span)
        ts = np.clip(ts, lo, hi)
        Y = np.empty((ts.shape[0], 4))
        mass = np.empty(ts.shape[0])
        if len(self.pieces) == 1:
            Y[:] = self.pieces[0].evaluate(ts)
            mass[:] = self.pieces[0].mass(ts)
        else:
            idx = self._piece_index(ts)
            for k in np.unique(idx):
                sel = idx == k
                Y[sel] = self.pieces[k].evaluate(ts[sel])
                mass[sel] = self.pieces[k].mass(ts[sel])
        if scalar:
            return State(float(ts[0]), float(Y[0, 0]), float(Y[0, 1]), float(Y[0, 2]),
                         float(Y[0, 3]), float(mass[0]))
        return State(ts, Y[:, 0].copy(), Y[:, 1].copy(), Y[:, 2].copy(), Y[:, 3].copy(), mass)

    def sample(self, n: int = 201, *, include_segment_ends: bool = False) -> State:
        """States at ``n`` evenly spaced times over the flight (optionally plus segment ends)."""
        ts = np.linspace(self.t_start, self.t_end, max(int(n), 2))
        if include_segment_ends:
            ends = [s.t_end for s in self.segments]
            ts = np.unique(np.concatenate([ts, ends]))
        return self(ts)

    def to_dict(self, *, include_segments: bool = True) -> dict[str, Any]:
        """JSON-ready summary: status, method, tol, segments, phases, events, the end or
        burn-out state, the ascent figures under their attribute names (``max_q``, ``t_max_q``,
        ``z_max_q``, ``max_accel_g``, ``t_max_accel_g``, ``max_axial_accel_g``,
        ``t_max_axial_accel_g``, ``max_mach``), ``notes`` and ``gravturn_version``."""
        d: dict[str, Any] = {
            "status": self.status.code,
            "status_message": self.status.value,
            "message": self.message,
            "method": self.method,
            "tol": self.tol,
            "order": self.order,
            "steps": self.n_steps,
            "error_estimate": self.error_estimate,
            "t_start": self.t_start,
        }
        if self.status is Status.BURNOUT:
            d["burnout"] = self.burnout.to_dict()
        else:
            d["end"] = self.end.to_dict()
        d["final"] = self.end.to_dict()
        d["phases"] = [p.to_dict() for p in self.phases]
        d["events"] = [e.to_dict() for e in self.events]
        if include_segments:
            d["segments"] = [s.to_dict() for s in self.segments]
        else:
            d["segments"] = len(self.segments)
        info = {}
        for k, v in self.info.items():
            if k == "stage_burnouts":
                info[k] = [b.to_dict() for b in v]
            else:
                info[k] = v
        d["info"] = info
        d["warnings"] = list(self.warnings)
        d.update(self.ascent.to_dict())
        d["notes"] = list(self.notes)
        from . import __version__
        d["gravturn_version"] = __version__
        return d

    def __repr__(self) -> str:
        """At most 5 lines of at most 100 characters: status, end state, ascent figures."""
        e, a = self.end, self.ascent
        notes = len(self.notes)
        lines = [f"<Trajectory method={self.method} status={self.status.code} "
                 f"t_end={e.t:.6g} s steps={self.n_steps}",
                 f" end: x={e.x:.6g} m z={e.z:.6g} m u={e.u:.6g} m/s w={e.w:.6g} m/s "
                 f"gamma={e.gamma_deg:.5g} deg",
                 f" max_q={a.max_q / 1e3:.5g} kPa at t={a.t_max_q:.5g} s, max accel "
                 f"{a.max_accel_g:.4g} g at t={a.t_max_accel_g:.5g} s"
                 + (f"; {notes} note{'s' if notes > 1 else ''}>" if notes else ">")]
        return "\n".join(line[:100] for line in lines)

    def _repr_html_(self) -> str:
        """A compact HTML table for Jupyter (:func:`gravturn.display.trajectory_html`):
        status, the burn-out (or end) state with units, the ascent figures and the notes;
        with matplotlib, a small inline PNG of z(x).  No external resources."""
        from .display import trajectory_html
        return trajectory_html(self)


def _times(t: Any, span: str) -> tuple[np.ndarray, bool]:
    """``t`` as a 1-D float array and whether it was a scalar, or an InputError naming ``t``."""
    from .errors import InputError
    allowed = f"a real time or a 1-D array of real times, {span}"
    if t is None or isinstance(t, (bool, np.bool_, str, bytes)):
        raise InputError("t", t, allowed)
    try:
        a = np.asarray(t)
    except (TypeError, ValueError, OverflowError):  # ragged sequences, failing __array__
        raise InputError("t", type(t).__name__, allowed) from None
    if a.ndim > 1 or a.dtype.kind not in "iuf":
        raise InputError("t", f"{a.dtype} array of shape {a.shape}" if a.ndim else t, allowed)
    try:
        ts = np.atleast_1d(a.astype(float))
    except (TypeError, ValueError, OverflowError):
        raise InputError("t", t, allowed) from None
    return ts, a.ndim == 0
