"""The arc's layer of the standard atmosphere, switched inside the step loop: where the
altitude crosses a boundary of its layer (an event whose terminal column is
:data:`~gravturn.layout.E_SWITCH`) the step ends there, the arc's layer slots take the next
layer's numbers from the table its parameters carry (:data:`~gravturn.layout.L_COLUMNS` per
layer after the :data:`~gravturn.layout.N_PARAMS` slots) and the loop goes on: one series
solution across every layer, as many kernel calls as steps (docs/theory.md, "The standard
atmosphere")."""

from __future__ import annotations

from .._jit import inline_kernel
from ..layout import (E_A1, E_C, E_DIR, E_LEVEL, E_SWITCH, E_TERM, I_ER, I_HB, I_K1,
                      I_K2, I_LA, I_LAYER, I_PA, I_PB, I_RB, I_XA, I_ZB, L_COLUMNS, L_ER, L_HB,
                      L_K1, L_K2, L_LA, L_PB, L_RB, L_ZB, L_ZHI, L_ZLO, N_PARAMS)

__all__ = ["set_layer", "switch_layer", "leave_layer", "deflate"]


@inline_kernel
def set_layer(prm, ev, i):
    """Put layer ``i`` of the table in ``prm`` into its layer slots (its base pressure in
    ``I_PB``, ``exit area x base pressure`` in ``I_PA``) and the layer's bottom and top into the levels (and the linear
    forms, ``z - level``) of the switching events of ``ev``; in place."""
    base = N_PARAMS + i * L_COLUMNS
    prm[I_LAYER] = i
    prm[I_RB] = prm[base + L_RB]
    prm[I_HB] = prm[base + L_HB]
    prm[I_ZB] = prm[base + L_ZB]
    prm[I_K1] = prm[base + L_K1]
    prm[I_K2] = prm[base + L_K2]
    prm[I_LA] = prm[base + L_LA]
    prm[I_ER] = prm[base + L_ER]
    prm[I_PB] = prm[base + L_PB]
    prm[I_PA] = prm[I_XA] * prm[I_PB]
    for e in range(ev.shape[0]):
        if ev[e, E_TERM] == E_SWITCH:
            lv = prm[base + L_ZLO] if ev[e, E_DIR] < 0.0 else prm[base + L_ZHI]
            ev[e, E_LEVEL] = lv
            ev[e, E_C] = -lv * ev[e, E_A1]


@inline_kernel
def switch_layer(prm, ev, e):
    """The arc crossed the boundary of switching event ``e``: into the layer above (direction
    +1 along the integration: its top) or below (-1: its bottom)."""
    set_layer(prm, ev, int(prm[I_LAYER]) + (1 if ev[e, E_DIR] > 0.0 else -1))


@inline_kernel
def leave_layer(prm, ev, C, direction):
    """At a step's start (the coefficients ``C`` of the state there, in physical variables):
    if the altitude is on a boundary of the arc's layer (to 1e-9 of it) and moves out of the
    layer along the integration (``direction`` +1 or -1: by ``z'``, or by ``z''`` where ``z'``
    is 0, an apogee on the boundary), or is beyond the boundary, the arc moves into the layer
    beyond (:func:`set_layer`); True if it did.  What a crossing event cannot see: a start
    just below a boundary it rises through, a start on it falling."""
    base = N_PARAMS + int(prm[I_LAYER]) * L_COLUMNS
    z = C[1, 0]
    dz = direction * C[1, 1]
    ddz = C[1, 2]
    tol = 1e-9 * max(abs(z), 1.0)
    up, down = prm[base + L_ZHI], prm[base + L_ZLO]
    if z > up + tol or (z >= up - tol and (dz > 0.0 or (dz == 0.0 and ddz > 0.0))):
        set_layer(prm, ev, int(prm[I_LAYER]) + 1)
        return True
    if z < down - tol or (z <= down + tol and (dz < 0.0 or (dz == 0.0 and ddz < 0.0))):
        set_layer(prm, ev, int(prm[I_LAYER]) - 1)
        return True
    return False


@inline_kernel
def deflate(g, order, sign):
    """``g`` (coefficients ``0..order`` of a polynomial in the signed step ``h``) replaced by
    ``(g(h) - g(0))/|h|`` (``sign``: that of ``h``): the coefficients shifted down one order,
    times ``sign``, so that the deflated polynomial has ``g``'s sign beyond 0."""
    for n in range(order):
        g[n] = sign * g[n + 1]
    g[order] = 0.0
