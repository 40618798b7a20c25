"""The error tree of gravturn.

Every refusal raises a subclass of :class:`GravturnError`; nothing else is raised on purpose::

    GravturnError                  base of everything gravturn raises on purpose
    ├── InputError (ValueError)    a value, key or combination the model does not accept;
    │   │                          the message names the field, the value and the allowed range
    │   ├── CaseFileError          a case file that cannot be read or parsed (path, line)
    │   └── LaunchError            launch conditions with no well-defined trajectory
    │                              (e.g. a start from rest; see the lift-off docs)
    └── IntegrationError           a trajectory that could not be computed when the caller
                                   asked for an exception instead of a status (``throw=True``)

A flight that ends early (ground impact, a non-finite value, a collapsing step) is *not* an
exception: it is a :class:`gravturn.Status` on the returned trajectory.  The CLI maps the tree to
exit codes (see ``gravturn --help``).
"""

from __future__ import annotations

__all__ = [
    "GravturnError",
    "InputError",
    "CaseFileError",
    "LaunchError",
    "IntegrationError",
]


class GravturnError(Exception):
    """Base class of every error gravturn raises on purpose."""


class InputError(GravturnError, ValueError):
    """A configuration value, key or combination that gravturn does not accept.

    Parameters
    ----------
    field : str
        Dotted name of the offending field, e.g. ``"vehicle.m0"``.
    value : object
        The value that was given.
    allowed : str
        The allowed range or set, in words, e.g. ``"0 < m0 < inf (kg)"``.
    reason : str, optional
        Extra explanation appended to the one-line message.
    """

    def __init__(self, field: str, value: object, allowed: str, reason: str | None = None):
        self.field = field
        self.value = value
        self.allowed = allowed
        self.reason = reason
        msg = f"{field} = {value!r} is not allowed; allowed: {allowed}"
        if reason:
            msg += f" ({reason})"
        super().__init__(msg)


class CaseFileError(InputError):
    """A case file that cannot be found, read or parsed."""

    def __init__(self, path: str, problem: str):
        self.path = path
        self.problem = problem
        GravturnError.__init__(self, f"case file {path}: {problem}")
        self.field = "case file"
        self.value = path
        self.allowed = "a readable TOML case file"
        self.reason = problem


class LaunchError(InputError):
    """Launch conditions for which no unique trajectory exists (or that gravturn cannot start)."""


class IntegrationError(GravturnError):
    """A trajectory could not be computed and the caller asked for an exception.

    Attributes
    ----------
    trajectory : object
        The partial result, with its status and the numbers that explain it.
    """

    def __init__(self, message: str, trajectory: object = None):
        super().__init__(message)
        self.trajectory = trajectory
