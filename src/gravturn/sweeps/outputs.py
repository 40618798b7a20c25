"""The output columns of a sweep chunk (and of a SweepResult) and the status codes of a row:
the layout that the chunks, the resume files and the exports share."""

from __future__ import annotations

from ..trajectory import Status

__all__ = ["STATUS_CODES", "CODE_OF", "INVALID", "BURNOUT", "OUTPUTS", "COLUMN", "N_OUT",
           "END_STATE"]

#: Status names of a sweep row, indexed by the integer code stored in the results: the
#: :class:`gravturn.Status` codes, then ``invalid_input`` for a point whose values are rejected.
STATUS_CODES: tuple[str, ...] = tuple(s.code for s in Status) + ("invalid_input",)
#: Status name -> its integer code.
CODE_OF: dict[str, int] = {name: i for i, name in enumerate(STATUS_CODES)}
#: The code of a point whose values the case validation rejects.
INVALID = CODE_OF["invalid_input"]
#: The code of a point that reached burn-out.
BURNOUT = CODE_OF["burnout"]

#: Output columns of a chunk (and of :class:`SweepResult`), with their units.
OUTPUTS: tuple[tuple[str, str], ...] = (
    ("status", ""), ("n_steps", ""), ("t", "s"), ("x", "m"), ("z", "m"), ("u", "m/s"),
    ("w", "m/s"), ("mass", "kg"), ("error_estimate", ""))
#: Output column name -> its index in a chunk's array.
COLUMN: dict[str, int] = {name: i for i, (name, _) in enumerate(OUTPUTS)}
#: Number of output columns.
N_OUT = len(OUTPUTS)
#: The columns of the end state, in the order of :class:`gravturn.State`.
END_STATE: tuple[str, ...] = ("t", "x", "z", "u", "w", "mass")
