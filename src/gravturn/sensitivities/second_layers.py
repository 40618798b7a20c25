"""Second derivatives of an arc in the 1976 standard atmosphere (``gt.sensitivity(...,
order=2)``, :mod:`.second_arcs`): the arc flown layer by layer by the second-order kernel of
its layered formulation, with the second-order saltation at each boundary.

At a layer boundary ``z = z_b`` the density (and the pressure) is continuous, so the right-
hand sides of the two layers agree there for every state and parameter: their difference
``D = f+ - f-`` vanishes on the boundary, ``D_y = delta e_z^T`` there, ``delta = d(f+ -
f-)/dz``.  The first derivatives at a fixed time are continuous (the first-order saltation
``(f+ - f-) tau_a`` is 0); the second ones jump: the flow after the crossing at ``tau`` differs
from the continuation of the flow before by ``D_y f (t - tau)^2/2 + O((t - tau)^3)``, whose
second derivative at ``t = tau+`` is ``delta z' tau_a tau_b``, and ``tau_a = -z_a/z'`` (the
crossing ``z(tau) = z_b``; ``z_a`` the fixed-time derivatives)::

    H+_ab = H-_ab + delta z_a z_b / z'

for the kernel's quantities ``a, b`` (parameters and initial values).  ``delta`` is read off
the first-order kernel of each layer (its ``z`` column's rate at ``S_z = e_z``).
docs/theory.md, "Second derivatives".
"""

from __future__ import annotations

import math
from typing import Callable, Sequence

import numpy as np

from ..layout import I_LAYER
from ..model import Event
from ..model.atmosphere import US76_LAYERS, layer_index
from ..series import continuation as cont
from ..series import variables as var
from ..series import warmup
from ..series.kernels import (coefficients_by, second_variational_kernel_address,
                              variational_kernel_address)
from ..series.layer_switch import set_layer
from .endpoint import end_row
from .event_sensitivity import GROUND_ROW, event_table
from .second import RATES_ORDER, second_blocks, second_system

__all__ = ["fly_layered", "series_piece", "saltation2"]


def fly_layered(code: int, order: int, start: tuple, wrt: tuple[str, ...],
                events: Sequence = (), s0: float = 0.0, piece: Callable | None = None
                ) -> tuple:
    """:func:`~.second.fly_second` of an arc in the standard atmosphere, from ``start = (y0,
    prm, length, (tol, steps left, fresh))``, with the ``events`` (the case's and the
    caller's): each layer's piece to a boundary (a terminal altitude event of its own), the
    saltation (:func:`saltation2`), the next layer; ``s0`` the local time of ``y0`` (a free
    flight after a lift-off, :mod:`.second_liftoff`; ``length`` the arc's end).  ``piece``
    flies each layer's piece (default :func:`series_piece`'s, method III's step loop; the
    numeric reference's: :func:`.reference_second.numeric_piece`).  Returns ``(fly_second's
    tuple, the packed parameters in the end's layer)``."""
    y_a, prm, length, (tol, left, fresh) = start
    v1, v2 = second_system(code, wrt)
    n = len(wrt)
    piece = series_piece(code, order, wrt, tol) if piece is None else piece
    prm = np.array(prm, dtype=float)
    Y = v2.initial_state(v1.initial_state(y_a))
    set_layer(prm, event_table(events, prm), layer_index(float(y_a[1]), y_a[3] >= 0.0))
    s, steps, user = float(s0), 0, len(tuple(events))
    while True:
        lay = US76_LAYERS[int(prm[I_LAYER])]
        bounds = [(z, d, m) for z, d, m in ((lay.z_hi, "rising", 1), (lay.z_lo, "falling", -1))
                  if math.isfinite(z)]
        layered = tuple(events) + tuple(Event(kind="altitude", value=z, direction=d,
                                              terminal=True) for z, d, _ in bounds)
        row, s, Y, k = piece(Y, prm, (s, length), layered, (left - steps, fresh and s == s0))
        steps += k
        if row < 2 + user:  # (the arc's end, the ground, an event of the flight)
            break
        before = prm.copy()
        set_layer(prm, event_table(layered, prm), int(prm[I_LAYER]) + bounds[row - 2 - user][2])
        saltation2(Y, (v1, v2), (code, wrt), (s, before, prm))
    Y1, S, H = second_blocks((v1, v2), Y, n)
    return (row == GROUND_ROW, float(s), Y1, S, H, steps, row), prm


def series_piece(code: int, order: int, wrt: tuple[str, ...], tol: float) -> Callable:
    """The piece flyer of :func:`fly_layered` by method III's second-order kernel of ``code``
    at ``order``: ``piece(Y, prm, (s, length), events, (steps left, fresh)) -> (row, s, Y,
    steps)``, the step loop from local time ``s`` toward ``length`` with the event table of
    ``events`` (the flight's, then the layer's boundaries), ``row`` the terminal event's
    that ended it (:func:`~.endpoint.end_row`)."""
    kernel = second_variational_kernel_address(code, order, wrt)
    warmup.state_loop(order)

    def piece(Y, prm, span, events, budget):
        (s, length), (left, fresh) = span, budget
        job = cont.make_job(s, length, tol, order, left, var.floors(cont.METHOD_III, prm), 8,
                            fresh)
        st, k, _, s, Y, EVR = cont.propagate_state(kernel, cont.METHOD_III, Y, prm, job,
                                                   event_table(events, prm))
        return end_row(st, k, EVR), float(s), Y, int(k)
    return piece


def saltation2(Y: np.ndarray, systems: tuple, how: tuple, crossing: tuple) -> None:
    """Add the second-order saltation (module docstring) to the second-order augmented state
    ``Y`` (of ``systems = (v1, v2)``, :func:`~.second.second_system`) at a layer boundary:
    ``how = (code, wrt)`` (the rates at the boundary from the kernel of order
    :data:`~.second.RATES_ORDER`), ``crossing = (s, the packed parameters in the layer
    before, in the layer after)``; in place."""
    (v1, v2), (code, wrt), (s, before, after) = systems, how, crossing
    n1, iz = len(v1.system.state), wrt.index("z")
    k1 = variational_kernel_address(code, RATES_ORDER, wrt)
    rz = list(v1.rows(iz))
    Y1 = np.array(Y[:n1], dtype=float)
    Y1[rz] = (0.0, 1.0, 0.0, 0.0)  # (S_z = e_z: its rate is J e_z, the z column of J)
    C0 = coefficients_by(k1, s, Y1, RATES_ORDER, before, n1)
    C1 = coefficients_by(k1, s, Y1, RATES_ORDER, after, n1)
    delta, zdot = C1[rz, 1] - C0[rz, 1], float(C0[1, 1])
    Sz = np.array([Y[list(v1.rows(i))][1] for i in range(len(wrt))])
    for j in range(len(wrt)):
        block = np.array(list(v2.rows(j)))
        for i in range(len(wrt)):
            Y[block[list(v1.rows(i))]] += delta * (Sz[i] * Sz[j] / zdot)
