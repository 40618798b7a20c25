"""How a flight ended: :class:`Status`, whose value is the message a user reads."""

from __future__ import annotations

import enum

__all__ = ["Status", "MessageEnum"]


class MessageEnum(enum.Enum):
    """An outcome whose value is the message a user reads, with a short machine-readable
    :attr:`code` (the statuses of flights and of the two-point problem)."""

    @property
    def code(self) -> str:
        """Short machine-readable name, e.g. ``"burnout"``."""
        return self.name.lower()


class Status(MessageEnum):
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
    def reached_end(self) -> bool:
        """True when the flight reached the requested end (burn-out or cut-off)."""
        return self in (Status.BURNOUT, Status.CUTOFF)

    @property
    def ended_early(self) -> bool:
        """True for a flight that stopped before the requested end for any reason."""
        return not self.reached_end
