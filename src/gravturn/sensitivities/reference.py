"""Sensitivities by the numeric reference (``method="numeric"``): the state and its first-order
variational equations integrated together by scipy's DOP853 to the end of the flight, on the
flat or the round earth, one stage or the arcs of several (stages, coasts).

The right-hand side is the engine's augmented system, generated from the one definition of
eq (1) (:func:`gravturn.engine.variational.variational` of method III's formulation on the
case's earth) and compiled like method III's kernels: its coefficient kernel at order 1 (code
``METHOD_III``, or :data:`~gravturn.series.formulations.ROUND` on a round earth), whose
coefficients of order 1 are the derivative (``y' = C[:, 1]``), called through ctypes.  Each arc
of the plan (one stage: one arc) is flown in its local time to its planned end (burn-out, a
coast's end) or to the ground ``z = 0`` located by a DOP853 event (:func:`fly_arc`), and the
arcs are composed by :func:`.multiarc.compose_arcs`, as method III's are.

Tolerances: ``rtol = max(tol, MIN_RTOL)`` for every row, as the numeric flight; ``atol = tol``
for the state rows (x, z, u, w in SI, as the numeric flight) and ``tol / max(|q_j|, 1)`` for
the rows of ``S_j = dy/dq_j`` (``q_j`` the value of the kernel quantity: a parameter or an
initial value): the state's displacement ``q_j S_j`` under a change of ``q_j`` by its own size
is held to the state's absolute tolerance (a quantity smaller than one unit: ``S_j`` itself).
"""

from __future__ import annotations

import ctypes
import functools
from typing import Any, Callable, Sequence

import numpy as np

from .._reference import MIN_RTOL
from ..dynamics import I_T0
from ..errors import IntegrationError
from ..layout import I_ATM, I_MU, I_VARY
from ..model import Case
from ..series.formulations import ROUND, method_iii
from ..series.job import METHOD_III
from ..engine.llvm import SIGNATURE
from ..series.kernels import variational_kernel_address
from .event_sensitivity import EventPoint
from .multiarc import RATE_ROWS, ArcEnd, ArcPoint, ArcStart, compose_arcs, kernel_wrt
from .reference_columns import fly_columns
from .reference_events import event_crossings, scipy_events
from .stage_keys import PARAMS, FlightChain

__all__ = ["reference_arcs_jacobian", "arc_flyer", "augmented_rhs", "kernel_rhs", "fly_arc",
           "sensitivity_atol"]

_P = ctypes.POINTER(ctypes.c_double)


@functools.lru_cache(maxsize=64)
def _system(wrt: tuple[str, ...], round_earth: bool = False):
    """``(system, variational or None)``: method III (on a round earth: its ``ROUND``
    formulation) augmented with the variational equations of ``wrt`` (the plain system when
    ``wrt`` names nothing)."""
    base = method_iii(round_earth=round_earth)
    if not wrt:
        return base, None
    from ..engine.variational import variational
    var = variational(base, wrt)
    return var.system, var


def _is_round(prm: np.ndarray) -> bool:
    """Whether the packed parameters ``prm`` are a round earth's (``mu`` not 0)."""
    return bool(prm[I_MU] != 0.0)


def augmented_rhs(prm: np.ndarray, wrt: tuple[str, ...]) -> Callable:
    """``f(tau, Y) -> Y'`` of method III augmented with the variational equations of ``wrt``
    (quantities of :data:`.keys.INTERNAL`) for the packed parameters ``prm`` (a flat or a
    round earth's), ``tau`` the time since the arc's start (the launch of one stage): the
    order-1 coefficients of the compiled variational kernel."""
    round_earth = _is_round(prm)
    system = _system(wrt, round_earth)[0]
    addr = variational_kernel_address(ROUND if round_earth else METHOD_III, 1, wrt)
    return kernel_rhs(addr, system, prm)


def kernel_rhs(addr: Any, system: Any, prm: np.ndarray) -> Callable:
    """``f(tau, Y) -> Y'``: the order-1 coefficients of the compiled kernel at ``addr`` (its
    address, or its Python caller under GRAVTURN_NO_JIT) of the formulation ``system`` (its
    state, its output rows) for the packed parameters ``prm``, called through ctypes."""
    n = len(system.state)
    p = np.array(prm, dtype=np.float64)  # (the kernel's own copy: a pointer is held to it)
    y = np.zeros(n)
    C = np.zeros((n, 2))
    W = np.zeros((max(system.output_rows, default=0) + 1, 2))
    if callable(addr):  # GRAVTURN_NO_JIT: the kernel's Python caller (through ctypes)
        def f(tau: float, Y: np.ndarray) -> np.ndarray:
            y[:] = Y
            addr(tau, y, 1, p, C, W)
            return C[:, 1].copy()
        return f
    fn = SIGNATURE(addr)  # the kernels' C ABI
    yp, pp, cp, wp = (a.ctypes.data_as(_P) for a in (y, p, C, W))

    def f(tau: float, Y: np.ndarray) -> np.ndarray:
        y[:] = Y
        fn(tau, yp, 1, pp, cp, 2, wp, 2)
        return C[:, 1].copy()
    f.buffers = (p, y, C, W)  # (kept alive with the pointers)
    return f


def sensitivity_atol(tol: float, prm: np.ndarray, y_a: np.ndarray,
                     wrt: tuple[str, ...], base: Any = None) -> np.ndarray:
    """The absolute tolerance of each row of the augmented state (module docstring): ``tol``
    for the state, ``tol / max(|q_j|, 1)`` for the sensitivities to ``wrt[j]`` (``q_j`` a
    parameter's slot of ``prm`` in the formulation ``base``, by default method III's on the
    earth of ``prm``, or a component of the initial state ``y_a``)."""
    base = _system((), _is_round(prm))[0] if base is None else base
    value = {**dict(zip(base.params, (prm[i] for i in base.slots))), **dict(zip(base.state, y_a))}
    scale = [max(abs(float(value[q])), 1.0) for q in wrt]
    return np.concatenate([np.full(4, tol)] + [np.full(4, tol / s) for s in scale])


def _integrate(prm: np.ndarray, wrt: tuple[str, ...], Y0: np.ndarray, length: float,
               tol: float, located: tuple = ()) -> tuple[np.ndarray, Any]:
    """The augmented state ``Y0`` (of the variational equations of ``wrt``) carried by DOP853
    over an arc of packed parameters ``prm`` for the local time ``length``, the event
    functions ``located`` (scipy's, of the state rows) located on it: ``(Y at the arc's
    end, the solve_ivp solution)`` (its ``t_events``, ``y_events`` the crossings; a terminal
    one ended it)."""
    from scipy.integrate import solve_ivp
    with np.errstate(all="ignore"):
        sol = solve_ivp(augmented_rhs(prm, wrt), (0.0, length), Y0, method="DOP853",
                        rtol=max(tol, MIN_RTOL), atol=sensitivity_atol(tol, prm, Y0[:4], wrt),
                        events=list(located) or None)
    if sol.status not in (0, 1) or not np.all(np.isfinite(sol.y[:, -1])):
        raise IntegrationError(f"the flight with its sensitivities failed ({sol.message}): no "
                               f"derivatives of its end")
    return np.array(sol.y[:, -1]), sol


def fly_arc(k: int, arc: Any, y0: np.ndarray, start: ArcStart, *, wrt: tuple[str, ...],
            tol: float, events: Sequence = ()) -> ArcEnd:
    """The numeric reference's :data:`.multiarc.ArcFlyer`: arc ``k`` of the plan (its packed
    parameters, its planned end) flown by DOP853 from the state ``y0`` with the variational
    equations of ``wrt`` (:func:`.multiarc.kernel_wrt`: the parameters the keys move and the
    initial state) to its end or to a terminal event, the always-on events and ``events``
    (the case's and the caller's) located on it as the plain numeric flight locates them
    (:mod:`.reference_events`); at each point the keys' derivatives at fixed local time
    ``Phi_q dq + Phi_y dy`` from the transitions."""
    Y0 = _system(wrt, _is_round(arc.prm))[1].initial_state(y0)
    fns, held = scipy_events(events, y0)
    length = arc.t_b - arc.prm[I_T0]
    Y, sol = _integrate(arc.prm, wrt, Y0, length, tol, fns)
    rows = [PARAMS.index(p) for p in wrt[:-4]]

    def point(row: int, s: float, Z: np.ndarray) -> ArcPoint:
        Phi = Z[4:].reshape(len(wrt), 4).T
        return ArcPoint(row, s, np.array(Z[:4]),
                        Phi[:, :-4] @ start.dq[rows] + Phi[:, -4:] @ start.dy)

    found = event_crossings(sol, events, held, length)
    points = [point(row, s, Z) for row, s, Z, _ in found]
    if points and found[-1][3]:  # a terminal event ended the arc
        return ArcEnd(points[-1], points)
    return ArcEnd(point(-1, length, Y), points)


def reference_arcs_jacobian(case: Case, arcs: Sequence, chain: FlightChain, tol: float,
                            events: Sequence = ()
                            ) -> tuple[int, np.ndarray, list[EventPoint]]:
    """:func:`.multiarc.arcs_jacobian` by the numeric reference: the end of the flight of the
    planned ``arcs`` of ``case`` (the flat or the round earth) with ``events`` (the case's
    and the caller's), each arc flown by :func:`fly_arc`, and the total derivatives of its
    end and at every located event with respect to the keys of ``chain``, composed arc to
    arc by :func:`.multiarc.compose_arcs`; in the standard atmosphere, with an exit area or
    a linear schedule each arc by :func:`.reference_columns.fly_columns` (a column per key, layer by
    layer)."""
    return compose_arcs(case, arcs, chain, arc_flyer(arcs, chain, tol, events), events)


def arc_flyer(arcs: Sequence, chain: FlightChain, tol: float, events: Sequence = ()) -> Any:
    """The numeric reference's :data:`.multiarc.ArcFlyer` of the planned ``arcs`` (their
    ``chain``) at ``tol`` with ``events``: :func:`fly_arc` (the variational equations of
    every key the chain moves), or, where an arc flies the standard atmosphere, an exit area
    or a linear schedule, :func:`.reference_columns.fly_columns` (a column per key, layer by
    layer) for every arc."""
    if any(arc.prm[I_ATM] != 0.0 or arc.prm[I_VARY] != 0.0 or np.any(ac.params[RATE_ROWS])
           for arc, ac in zip(arcs, chain.arcs)):  # the new air, exit areas, linear schedules
        return functools.partial(fly_columns, tol=tol, events=tuple(events))
    return functools.partial(fly_arc, wrt=kernel_wrt(chain), tol=tol, events=tuple(events))
