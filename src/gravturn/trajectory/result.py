"""The one result type of a flight, :class:`Trajectory`: the status, the end (and burn-out)
state, the phases, segments and events, the ascent figures, and the dense output --
``traj(t)`` gives the state at any time of the flight from the stored coefficients."""

from __future__ import annotations

from functools import cached_property
from operator import attrgetter
from typing import TYPE_CHECKING, Any

import numpy as np

from ..ascent import Ascent, ascent_of, notes_of
from .dense import state_at, times_in_span
from .output import FlightOutput
from .recipe import Recipe
from .parts import Phase, Segment
from .state import State, on_earth
from .status import Status

if TYPE_CHECKING:  # pragma: no cover
    from ..model import Case

__all__ = ["Trajectory"]


def _output(name: str, doc: str) -> property:
    """A read-only attribute of the trajectory: the field ``name`` of its flight output."""
    return property(attrgetter(f"output.{name}"), doc=doc)


def _on_earth(name: str, doc: str) -> property:
    """A read-only state of the trajectory: the field ``name`` of its flight output, on a
    round earth as a :class:`~gravturn.trajectory.state.RoundState` (its inertial velocity
    and orbit)."""
    def get(self):
        return on_earth(getattr(self.output, name), self.case.environment)
    return property(get, doc=doc + "  On a round earth, a ``RoundState`` (with "
                    "``speed_inertial``, ``gamma_inertial_deg``, ``apoapsis_alt``, "
                    "``periapsis_alt``, ``energy``; None on a flat earth).")


def _figure(name: str, doc: str) -> property:
    """A read-only attribute of the trajectory: the ascent figure ``name`` (:class:`Ascent`)."""
    return property(attrgetter(f"ascent.{name}"), doc=doc)


class Trajectory:
    """A computed flight: status, end state, phases, segments, events and dense output.

    Call it with a time (or an array of times) in the flight to get a :class:`State`.
    Instances are made by :func:`gravturn.simulate` (and :func:`gravturn.propagate`) from what
    the flight produced; treat them as read-only.

    Parameters
    ----------
    output : FlightOutput
        What the flight produced (:class:`gravturn.trajectory.FlightOutput`); every other
        field of the trajectory is made from it on first use.
    case : Case
        The case flown.
    recipe : Recipe, optional
        The call that made it (:class:`gravturn.trajectory.Recipe`), which :meth:`to_dict`
        writes so that :func:`gravturn.rerun` runs it again; None for a trajectory that is a
        part of another result (a matched two-point solution, a descending arc).
    """

    __slots__ = ("output", "case", "recipe", "__dict__")  # the dict: the fields made on first use

    def __init__(self, output: FlightOutput, case: "Case", recipe: Recipe | None = None) -> None:
        self.output = output
        self.case = case
        self.recipe = recipe

    method = _output("method", "The method that flew it.")
    tol = _output("tol", "The tolerance asked for.")
    order = _output("order", "The series order of ``tol`` (8 for the numerical reference).")
    status = _output("status", "How the flight ended (:class:`Status`).")
    end = _on_earth("end", "The state at the end of the trajectory.")
    t_start = _output("t_start", "Time at which the trajectory starts, s.")
    n_steps = _output("n_steps", "Steps taken over the whole flight.")
    warnings = _output("warnings", "Warnings about the flight (tuple of str).")
    burnout = _on_earth("burnout", "The (last stage's) burn-out state, or None if the flight "
                                   "ended before burn-out.")
    pieces = _output("pieces", "The dense-output pieces of the flight (one per arc).")

    @property
    def t_end(self) -> float:
        """Time at which the trajectory ends, s."""
        return float(self.output.end.t)

    # --- results made on first use (sweeps make millions of trajectories) -------------------
    @cached_property
    def phases(self) -> tuple[Phase, ...]:
        """The named parts of the flight (lift-off, stage burns, coasts), with start/end states."""
        return tuple(Phase(*span) for span in self.output.phases)

    @cached_property
    def info(self) -> dict:
        """Extra results: gamma*, lambda and the radius of the start from rest, the burn-out state
        of every stage, rail release and kick times."""
        out = self.output
        env = self.case.environment
        return {"stage_burnouts": [on_earth(b, env) for b in out.stage_burnouts],
                **dict(out.liftoff_figures)}

    @cached_property
    def message(self) -> str:
        """What happened, with the numbers (time and state at the end)."""
        out = self.output
        if out.message:
            return out.message
        from ..messages import stop_message
        return stop_message(out.status, out.end, out.n_steps, out.stop_name, list(out.pieces))

    @cached_property
    def error_estimate(self) -> float | None:
        """Sum over steps of the relative size of the last retained term, in the order flown
        (None for the numerical reference)."""
        out = self.output
        if out.method == "numeric":
            return None
        flown = out.pieces if out.end.t >= out.t_start else reversed(out.pieces)
        err = 0.0
        for pc in flown:
            err += pc.error_estimate
        return err

    @cached_property
    def segments(self) -> tuple[Segment, ...]:
        """The pieces of the solution, in time order."""
        from ..series import radius
        segs = []
        for pc in self.output.pieces:
            for ta, tb, order, step, err, rad in pc.segments:
                r = None if rad is None else float(radius.estimate(rad[0]) * rad[1])
                segs.append(Segment(ta, tb, order, step, err, r))
        segs.sort(key=lambda g: min(g.t_start, g.t_end))  # time order, also for backward arcs
        return tuple(segs)

    @cached_property
    def events(self) -> tuple[Any, ...]:
        """Located events (:class:`gravturn.EventRecord`), in time order."""
        from ..events import EventRecord
        end, out = self.output.end, []
        for te, name, term in self.output.events:
            st = end if (term and te == end.t) else self(te)
            out.append(EventRecord(name, float(te), st, bool(term)))
        return tuple(out)

    # --- ascent figures and notes (made on first use: sweeps make millions of trajectories) --
    @cached_property
    def ascent(self) -> Ascent:
        """The ascent figures (max dynamic pressure, max sensed accelerations) of the flight,
        found from the dense output (see :class:`Ascent` and :func:`gravturn.ascent.ascent_of`)."""
        return ascent_of(self)

    max_q = _figure("max_q", "Max dynamic pressure ``rho v^2 / 2`` over the flight, Pa "
                              "(:class:`Ascent`).")
    t_max_q = _figure("t_max_q", "Time of the max dynamic pressure, s.")
    z_max_q = _figure("z_max_q", "Altitude of the max dynamic pressure, m.")
    max_accel_g = _figure("max_accel_g", "Max sensed acceleration ``|thrust + aerodynamic "
                                         "force| / m`` (the g load), in units of :data:`G0` "
                                         "(:class:`Ascent`).")
    t_max_accel_g = _figure("t_max_accel_g", "Time of the max sensed acceleration, s.")
    max_axial_accel_g = _figure("max_axial_accel_g", "Max sensed acceleration along the rocket "
                                                     "axis ``R(alpha) vhat``, in g.")
    t_max_axial_accel_g = _figure("t_max_axial_accel_g",
                                  "Time of the max axial sensed acceleration, s.")
    max_mach = _figure("max_mach", "Max Mach number: None, the exponential atmosphere has no "
                                   "speed of sound.")

    @cached_property
    def notes(self) -> tuple[str, ...]:
        """One-line notes on physically surprising results, each tested against a fixed
        threshold:

        * the flight path angle passes 90 deg (u changes sign while climbing: the rocket flies
          backwards, x decreasing), or is above 90 deg from the start;
        * burn-out less than :data:`NOTE_LOW_BURNOUT_M` (2 km) above the launch altitude;
        * a max dynamic pressure above :data:`NOTE_MAX_Q_PA` (100 kPa; launchers are designed
          for about 30-60 kPa).
        """
        return notes_of(self)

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
        """JSON-ready summary: first how it was made -- ``kind``, ``case`` and ``settings``, the
        saved-result schema :func:`gravturn.rerun` reads (:data:`gravturn.results.SETTINGS`;
        absent for a trajectory that is part of another result) -- then status, method, tol,
        segments, phases, events, the end or burn-out state, the ascent figures under their
        attribute names (``max_q``, ``t_max_q``, ``z_max_q``, ``max_accel_g``,
        ``t_max_accel_g``, ``max_axial_accel_g``, ``t_max_axial_accel_g``, ``max_mach``),
        ``notes`` and ``gravturn_version``."""
        d: dict[str, Any] = {} if self.recipe is None else self.recipe.head(self.case)
        d.update({
            "status": self.status.code,
            "status_message": self.status.value,
            "message": self.message,
            "method": self.method,
            "tol": self.tol,
            "order": self.order,
            "steps": self.n_steps,
            "error_estimate": self.error_estimate,
            "t_start": self.t_start,
        })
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

