"""How a result was asked for: :class:`Recipe`, the call that made it (a trajectory, a two-point
solve, an envelope, a comparison), which its saved document carries as its head (``kind``,
``case``, ``settings``: the schema :func:`gravturn.rerun` reads,
:data:`gravturn.results.SETTINGS`)."""

from __future__ import annotations

from typing import Any, NamedTuple

__all__ = ["Recipe"]


class Recipe(NamedTuple):
    """The call that made a result.

    Attributes
    ----------
    kind : str
        One of :data:`gravturn.results.KINDS`: ``"gravturn.simulate"`` or
        ``"gravturn.propagate"`` (a trajectory), ``"gravturn.solve"``, ``"gravturn.envelope"``,
        ``"gravturn.compare"``, ``"gravturn.compare_models"``, ``"gravturn.sweep"``,
        ``"gravturn.sensitivity"``, ``"gravturn.covariance"``.
    settings : tuple of (str, value)
        Its arguments besides the case, exactly the keys of ``gravturn.results.SETTINGS[kind]``
        in their order (a tuple: one recipe is shared by every trajectory of a prepared run);
        a key the schema makes optional is left out where it has its default.
    events : tuple of Event
        The events given to the call beside the case's own; the saved case holds them after
        its own, so that a re-run flies them again.
    """

    kind: str
    settings: tuple[tuple[str, Any], ...]
    events: tuple = ()

    def head(self, case: Any) -> dict[str, Any]:
        """The head of the saved document of a trajectory of ``case``: ``kind``, ``case`` (as a
        dict, the recipe's events after the case's own) and ``settings``; empty when the events
        cannot be saved with the case (two of one name)."""
        from dataclasses import replace

        from ..caseio import case_to_dict
        from ..errors import InputError
        if self.events:
            try:
                case = replace(case, events=tuple(case.events) + tuple(self.events))
            except InputError:
                return {}
        return {"kind": self.kind, "case": case_to_dict(case), "settings": dict(self.settings)}

    def document(self, case: Any, body: dict[str, Any]) -> dict[str, Any]:
        """The saved document of a result of ``case`` made by this call: :meth:`head`, then the
        keys of ``body`` the head does not hold (the head's ``case`` is the case itself, not a
        body's name of it)."""
        d = self.head(case)
        d.update({k: v for k, v in body.items() if k not in d})
        return d
