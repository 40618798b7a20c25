"""What a flight produced, as one typed record: :class:`FlightOutput` -- the runner's fold of
the flight plan's arcs (:func:`gravturn.flight.fly`), the one kernel call of a prepared run
(:func:`gravturn.prepared.run_prepared`), a propagation from a state or a matched two-point
solution -- from which :class:`~gravturn.trajectory.Trajectory` makes everything else on first
use (the phases, the info dictionary, the message, the error estimate, segments, events and
ascent figures)."""

from __future__ import annotations

import dataclasses
from typing import Any, NamedTuple

from .parts import Phase
from .state import State
from .status import Status

__all__ = ["FlightOutput", "PhaseSpan"]


#: A phase as a flight records it: the fields of :class:`~gravturn.Phase`, in order, as a named
#: tuple, which the trajectory makes a Phase on first use (a frozen dataclass costs ten times
#: more to make, and simulate's lean path records one phase a call).
PhaseSpan = NamedTuple("PhaseSpan", [(f.name, f.type) for f in dataclasses.fields(Phase)])


class FlightOutput(NamedTuple):
    """What a flight produced.

    An immutable record (a named tuple rather than a frozen dataclass: simulate's lean path
    makes one per call, in a tenth of the time).

    Attributes
    ----------
    method : str
        The method that flew it (``"III+II"`` for a matched two-point solution).
    tol : float
        The tolerance asked for.
    order : int
        The series order of ``tol`` (8 for the numerical reference).
    status : Status
        How the flight ended.
    stop_name : str
        The terminal event that ended it, if one did, else ``""``.
    t_start : float
        The start time, s.
    end : State
        The state at the end.
    n_steps : int
        Steps taken over the whole flight.
    pieces : tuple of Piece
        The dense output, one piece per arc, in time order
        (:class:`gravturn.flight.SeriesPiece`, :class:`gravturn.flight.NumericPiece`).
    phases : tuple of PhaseSpan
        The named parts of the flight, in flight order.
    events : tuple of (float, str, bool)
        The located events ``(t, name, terminal)``, in time order.
    burnout : State or None
        The (last stage's) burn-out state, None if the flight ended before it.
    stage_burnouts : tuple of State
        The burn-out state of every stage reached.
    liftoff_figures : tuple of (str, float)
        The lift-off's figures in the order found: ``gamma_star_deg``, ``lambda`` and
        ``rest_radius_s`` of a start from rest, ``rail_release_time``,
        ``pitch_over_kick_time``.
    warnings : tuple of str
        Warnings about the flight (a launch nearly at rest, the rtol of the reference).
    message : str
        What happened in words; ``""``: the stop message of the status
        (:func:`gravturn.messages.stop_message`), made on first use.
    """

    method: str
    tol: float
    order: int
    status: Status
    stop_name: str
    t_start: float
    end: State
    n_steps: int
    pieces: tuple[Any, ...]
    phases: tuple[PhaseSpan, ...]
    events: tuple[tuple[float, str, bool], ...]
    burnout: State | None
    stage_burnouts: tuple[State, ...]
    liftoff_figures: tuple[tuple[str, float], ...]
    warnings: tuple[str, ...]
    message: str
