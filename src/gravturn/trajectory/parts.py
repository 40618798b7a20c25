"""The parts of a computed flight: the series :class:`Segment` (one step of a method, or of the
reference) and the named :class:`Phase` (lift-off, a stage's burn, a coast)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from .state import State

__all__ = ["Segment", "Phase"]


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
