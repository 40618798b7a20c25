"""The event functions, written once: each event type's function of the physical state
``(x, z, u, w)``, zero at the event, as an expression of the equation engine
(:mod:`gravturn.engine.expr`) in the state, the event's ``level`` and, for a launch rail,
its direction and foot ``rcos, rsin, rx, rz`` (:func:`gravturn.flight.launch.rail_prm`).

Everything else that needs an event's meaning is made from these definitions:

- :func:`value_function`: the value as a Python function of the state (the numeric
  reference's event functions for scipy's DOP853, :func:`gravturn.events.scipy_functions`,
  :func:`gravturn._reference.rail_event`, and :func:`gravturn.events.value`), generated from
  the expression;
- :func:`gradient` and :func:`hessian`: its derivatives in the state, by the engine's
  differentiation (the event times' first and second derivatives,
  :mod:`gravturn.sensitivities`);
- :func:`linear_form`: the coefficients of an affine function, the event polynomial of the
  series step loops in method III's physical variables and on the rail
  (:func:`~.event_location.linearize_events`);
- :func:`on_branch`: the path angle's function also vanishes at ``level + 180 deg``; the
  event is the zero where the velocity points along ``level``.

The compiled step loops evaluate the events in each method's own variables
(:func:`~.event_location.event_value`; methods I and II carry eta or xi and their
derivatives, not z and w): that form is checked against these definitions at random states
for every type and method (tests/test_event_functions.py).
"""

from __future__ import annotations

import functools

import numpy as np

from ..engine.derivatives import jacobian
from ..engine.expr import Expr, cos, evaluator, params, sin, sqrt, state, walk
from ..layout import EV_ALTITUDE, EV_PATH_ANGLE, EV_RAIL_DISTANCE, EV_SPEED, EV_VERTICAL_SPEED

__all__ = ["FUNCTIONS", "ON_RAIL", "BRANCH", "NO_RAIL", "value_function", "gradient",
           "hessian", "linear_form", "on_branch"]

_STATE = state("x z u w")
x, z, u, w = _STATE
level, rcos, rsin, rx, rz = params("level rcos rsin rx rz")

#: The function of each event type (its zero is the event): an altitude ``z = level`` (m,
#: the ground at 0, a layer boundary of the standard atmosphere), a vertical speed ``w =
#: level`` (m/s; an apogee at 0), a path angle ``gamma = level`` (rad: ``v sin(gamma -
#: level)``, positive above it), a speed ``|v| = level`` (m/s: the speed-zero guard, a
#: release or kick speed) and the distance along a rail from its foot.
FUNCTIONS: dict[int, Expr] = {
    EV_ALTITUDE: z - level,
    EV_VERTICAL_SPEED: w - level,
    EV_PATH_ANGLE: w * cos(level) - u * sin(level),
    EV_SPEED: sqrt(u * u + w * w) - level,
    EV_RAIL_DISTANCE: (x - rx) * rcos + (z - rz) * rsin - level,
}

#: On a rail the velocity is along the rail: the speed is its component there (affine, an
#: event polynomial), where the free flight's is the norm.
ON_RAIL: dict[int, Expr] = {**FUNCTIONS, EV_SPEED: u * rcos + w * rsin - level}

#: Where a function has a second zero that is not the event: the event's zero is where this
#: is positive (the path angle: the velocity along ``level``, not against it).
BRANCH: dict[int, Expr] = {EV_PATH_ANGLE: u * cos(level) + w * sin(level)}

#: The rail parameters of an event off a rail.
NO_RAIL = (0.0, 0.0, 0.0, 0.0)

#: The leaves of the functions and their values in the generated functions' parameters
#: ``y, level, rcos=0, rsin=0, rx=0, rz=0`` (``y = (x, z, u, w)``).
_LEAVES = ("x", "z", "u", "w", "level", "rcos", "rsin", "rx", "rz")
_SOURCES = ("y[0]", "y[1]", "y[2]", "y[3]", "level", "rcos", "rsin", "rx", "rz")
_PARAMS = "y, level, rcos=0.0, rsin=0.0, rx=0.0, rz=0.0"


def _compiled(exprs, single: bool = False):
    """``f(y, level, rcos=0, rsin=0, rx=0, rz=0)``: the engine's generated code
    (:func:`gravturn.engine.expr.evaluator`) of the expressions ``exprs`` at ``y = (x, z,
    u, w)``, their values a tuple, or the one's value (``single``)."""
    return evaluator(exprs, _LEAVES, (_PARAMS, _SOURCES, single))


def _table(on_rail: bool) -> dict[int, Expr]:
    return ON_RAIL if on_rail else FUNCTIONS


@functools.lru_cache(maxsize=None)
def value_function(etype: int, on_rail: bool = False):
    """The function of event type ``etype`` as a Python function of the physical state,
    generated from :data:`FUNCTIONS`.

    Parameters
    ----------
    etype : int
        An event type of :data:`FUNCTIONS` (``EV_*`` of :mod:`gravturn.layout`).
    on_rail : bool
        :data:`ON_RAIL`'s function (the speed along a rail).

    Returns
    -------
    callable
        ``f(y, level, rcos=0, rsin=0, rx=0, rz=0)``: its value at ``y = (x, z, u, w)``.
    """
    if type(on_rail) is not bool:
        raise TypeError("on_rail is a flag (the rail's parameters go to the function made)")
    return _compiled([_table(on_rail)[etype]], True)


@functools.lru_cache(maxsize=None)
def _derivatives(etype: int, on_rail: bool):
    f = _table(on_rail)[etype]
    g = jacobian([f], _STATE)[0]
    H = jacobian(g, _STATE)
    return _compiled(g), _compiled([e for row in H for e in row])


def gradient(etype: int, y, lv: float, rail: tuple = NO_RAIL, on_rail: bool = False
             ) -> np.ndarray:
    """``g_y``: the gradient in ``(x, z, u, w)`` of the function of ``etype`` at ``y``.

    Parameters
    ----------
    etype : int
        An event type of :data:`FUNCTIONS`.
    y : sequence of float
        The physical state ``(x, z, u, w)``.
    lv : float
        The event's level.
    rail : tuple of float
        The rail's ``(rcos, rsin, rx, rz)`` (a distance along it).
    on_rail : bool
        :data:`ON_RAIL`'s function.

    Returns
    -------
    ndarray, shape (4,)
    """
    return np.array(_derivatives(etype, on_rail)[0](y, lv, *rail), dtype=float)


def hessian(etype: int, y, lv: float, rail: tuple = NO_RAIL, on_rail: bool = False
            ) -> np.ndarray:
    """``g_yy``: the Hessian in ``(x, z, u, w)`` of the function of ``etype`` at ``y``
    (the arguments as :func:`gradient`'s).

    Returns
    -------
    ndarray, shape (4, 4)
    """
    return np.array(_derivatives(etype, on_rail)[1](y, lv, *rail), dtype=float).reshape(4, 4)


def linear_form(etype: int, lv: float, rail: tuple = NO_RAIL, on_rail: bool = False):
    """The coefficients of the function of ``etype`` where it is affine in the state (its
    gradient holds no state variable).

    Parameters
    ----------
    etype, lv, rail, on_rail
        As for :func:`gradient`.

    Returns
    -------
    tuple of float or None
        ``(a_x, a_z, a_u, a_w, c)`` with ``g = a . (x, z, u, w) + c``; None where the
        function is not affine (the speed off a rail).
    """
    parts = _affine(etype, on_rail)
    if parts is None:
        return None
    return parts(_ORIGIN, lv, *rail)


_ORIGIN = (0.0, 0.0, 0.0, 0.0)


@functools.lru_cache(maxsize=None)
def _affine(etype: int, on_rail: bool):
    """The function of ``(a_x, a_z, a_u, a_w, c)`` of an affine event function (its gradient
    and, at the origin, its value), else None."""
    f = _table(on_rail)[etype]
    g = jacobian([f], _STATE)[0]
    if any(n.op == "var" for n in walk(g)):
        return None
    return _compiled(tuple(g) + (f,))


def on_branch(etype: int, y, lv: float) -> bool:
    """True where a zero of the function of ``etype`` at ``y`` is the event (:data:`BRANCH`;
    every zero of a function without a second one)."""
    b = BRANCH.get(etype)
    return True if b is None else _branch(etype)(y, lv) > 0.0


@functools.lru_cache(maxsize=None)
def _branch(etype: int):
    return _compiled([BRANCH[etype]], True)
