"""The one result type of a flight, :class:`Trajectory`: the status, the end (and burn-out)
state, the phases, segments and events, the ascent figures, and the dense output --
``traj(t)`` gives the state at any time of the flight from the stored coefficients."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Callable

import numpy as np

from ..ascent import Ascent, ascent_of, notes_of
from .dense import state_at, times_in_span
from .parts import Phase, Segment
from .state import State
from .status import Status

if TYPE_CHECKING:  # pragma: no cover
    from ..model import Case

__all__ = ["Trajectory", "LATER"]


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
            from ..series import radius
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
            from ..events import EventRecord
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
        ts, scalar = times_in_span(t, self.t_start, self.t_end)
        return state_at(self.pieces, ts, scalar)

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
        from .. import __version__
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
        from ..display import trajectory_html
        return trajectory_html(self)

