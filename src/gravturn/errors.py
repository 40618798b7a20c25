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
    "MISSING",
    "short_repr",
]

#: The ``value`` of an :class:`InputError` for a key or table that was not given at all.
MISSING = type("Missing", (), {"__repr__": lambda self: "<missing>"})()

#: Longest text of a value in a message (longer ones are cut, with an ellipsis).
VALUE_TEXT_LIMIT = 40


def short_repr(value: object, limit: int = VALUE_TEXT_LIMIT) -> str:
    """The ``repr`` of ``value`` for a one-line message, at most ``limit`` characters.

    Floats are written with ``repr`` (every digit that matters), integers too long to print
    whole (a 400-digit number) show their leading digits and their number of digits, and any
    text longer than ``limit`` is cut and ends with ``...``.  Control characters never reach
    the message (``repr`` escapes them), and a value whose ``repr`` fails is shown by its type.

    Parameters
    ----------
    value : object
        The value to show.
    limit : int, optional
        Longest text returned.

    Returns
    -------
    str
        One line of at most ``limit`` characters.
    """
    try:
        if isinstance(value, int) and not isinstance(value, bool):
            bits = abs(value).bit_length()
            if bits > 13_000:  # beyond Python's int -> str limit (4300 digits)
                return f"<an integer of about {int(bits * 0.30103) + 1} digits>"
            text = repr(value)
            if len(text) > limit:
                digits = len(text.lstrip("-"))
                head = text[: max(limit - 20, 8)]
                return f"{head}... ({digits} digits)"
            return text
        text = repr(value)
    except Exception:  # noqa: BLE001 - a repr that fails (recursion, a hostile __repr__)
        text = f"<{type(value).__name__}>"
    text = one_line(text)
    if len(text) > limit:
        text = text[: limit - 3] + "..."
    return text


def one_line(text: str) -> str:
    """``text`` with every line break and other control character escaped (``\\n``...)."""
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else c.encode("unicode_escape").decode("ascii")
                   for c in text)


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

    Notes
    -----
    The message is one line: the value is shown by :func:`short_repr` (at most 40 characters),
    and control characters in the field, the allowed range or the reason are escaped.  A value
    of :data:`MISSING` reads ``"<field> is missing; needs <allowed>"``.
    """

    def __init__(self, field: str, value: object, allowed: str, reason: str | None = None):
        self.field = field
        self.value = value
        self.allowed = allowed
        self.reason = reason
        if value is MISSING:
            msg = f"{_clip(field)} is missing; needs {allowed}"
        else:
            msg = f"{_clip(field)} = {short_repr(value)} is not allowed; allowed: {allowed}"
        if reason:
            msg += f" ({reason})"
        super().__init__(one_line(msg))


def _clip(text: str, limit: int = 200) -> str:
    text = str(text)
    return text if len(text) <= limit else text[: limit - 3] + "..."


class CaseFileError(InputError):
    """A case file that cannot be found, read or parsed."""

    def __init__(self, path: str, problem: str):
        self.path = path
        self.problem = problem
        GravturnError.__init__(self, one_line(f"case file {_clip(path)}: {_clip(problem, 400)}"))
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
