"""The registry of methods: each series method of the paper and the numerical reference, with
what it can fly (like scipy.integrate's ``METHODS`` mapping names to solvers).

:data:`METHODS` is the one source the CLI's ``--method`` choices, the argument checks of
:func:`gravturn.simulate` (and every function that takes a method), the saved-result schema and
the docs' table of methods read.  A new method is one more entry here, its recurrence in
:mod:`gravturn.series` and its code in the dispatch of :mod:`gravturn.series.recurrence`.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Method", "METHODS", "METHOD_NAMES"]


@dataclass(frozen=True)
class Method:
    """One method and its capabilities.

    Attributes
    ----------
    name : str
        The paper's name ("III", "I", "II") or "numeric".
    series_in : str
        The independent variable of its series ("" for the reference).
    paper : str
        Where the paper gives it.
    varying_schedules : bool
        Flies a linear schedule that varies the engine or attitude continuously (methods I and
        II expand in the mass fraction of a constant engine: they refuse it).
    global_series : bool
        Has a single expansion about launch (:func:`gravturn.paper.global_series`).
    two_point : bool
        Serves as the ascending or descending solution of the two-point problem.
    """

    name: str
    series_in: str
    paper: str
    varying_schedules: bool
    global_series: bool
    two_point: bool


METHODS: dict[str, Method] = {m.name: m for m in (
    Method("III", "time t", "section 2.1, eqs (7)-(10)", True, True, True),
    Method("I", "burned-mass fraction tau", "section 2.2, corrected eq (16)", False, True, True),
    Method("II", "residual-mass fraction mu", "section 2.3, corrected eq (25)", False, True,
           True),
    Method("numeric", "", "the independent reference", True, False, False),
)}

#: The method names, in the order of :data:`METHODS`.
METHOD_NAMES = tuple(METHODS)
