"""The registry of methods: each series method of the paper and the numerical reference, with
what it can fly (like scipy.integrate's ``METHODS`` mapping names to solvers).

:data:`METHODS` is the one source the CLI's ``--method`` choices, the argument checks of
:func:`gravturn.simulate` (and every function that takes a method), the saved-result schema and
the docs' table of methods read.  A new method is one more entry here, its equations in
:mod:`gravturn.series.formulations` and its kernel code in :mod:`gravturn.series.kernels`.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Method", "METHODS", "METHOD_NAMES", "ROUND_METHODS"]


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
    round_earth : bool
        Flies a round (and rotating) earth, ``environment.earth = "round"`` (methods I and II
        are written in the paper's flat-earth variables, uniform g: they refuse it).
    sensitivities : bool
        Gives the derivatives of :func:`gravturn.sensitivity` (in its series kernels, or for
        the reference by the same variational equations integrated with DOP853).
    layered_air : bool
        Flies the standard atmosphere (``environment.atmosphere = "us76"``) and thrust against
        ambient pressure (``exit_area``): methods I and II's variables are made of the
        exponential atmosphere and a constant thrust (they refuse them).
    """

    name: str
    series_in: str
    paper: str
    varying_schedules: bool
    global_series: bool
    two_point: bool
    round_earth: bool
    sensitivities: bool
    layered_air: bool


METHODS: dict[str, Method] = {m.name: m for m in (
    Method("III", "time t", "section 2.1, eqs (7)-(10)", True, True, True, True, True, True),
    Method("I", "burned-mass fraction tau", "section 2.2, corrected eq (16)", False, True, True,
           False, False, False),
    Method("II", "residual-mass fraction mu", "section 2.3, corrected eq (25)", False, True,
           True, False, False, False),
    Method("numeric", "", "the reference by another integrator", True, False, False, True, True, True),
)}

#: The method names, in the order of :data:`METHODS`.
METHOD_NAMES = tuple(METHODS)
#: The methods that fly a round earth (:attr:`Method.round_earth`).
ROUND_METHODS = tuple(m.name for m in METHODS.values() if m.round_earth)
