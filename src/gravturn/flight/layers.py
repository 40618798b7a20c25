"""The layers of the standard atmosphere along an arc: the layers' form
(:mod:`gravturn.model.atmosphere`) is analytic within a layer only, so a flight that crosses a
boundary goes on there in the next layer, as at a change of a stage's schedule.  A series
method switches the layer inside its step loop (the switching events of
:data:`switching_rows`, :mod:`gravturn.series.layer_switch`); the numeric reference ends its
arc at the boundary (an event of the arc's own, :func:`layer_stops`) and starts the next
(:func:`gravturn.flight.arcs.run_layers`)."""

from __future__ import annotations

import numpy as np

from ..dynamics import E_SWITCH, EV_COLUMNS, I_ATM
from ..model.events import LAYER_EVENTS  # (the arc-ending events at the layers' boundaries)
from ..model.atmosphere import US76_LAYERS, layer_index, layer_indices
from ..series import continuation as cont

__all__ = ["LAYER_EVENTS", "start_layer", "start_layers", "switching_rows", "layer_stops",
           "with_switching", "arc_event_table"]

_NO_EVENTS = np.zeros((0, EV_COLUMNS))  # (the layer's slots set, no switching events)



def start_layer(y0: np.ndarray, t0: float, t_stop: float) -> int:
    """The layer of the standard atmosphere an arc from the state ``y0`` at ``t0`` towards
    ``t_stop`` starts in (on a boundary, the one it moves into)."""
    rising = (y0[3] >= 0.0) == (t_stop >= t0)  # z grows along the integration
    return layer_index(float(y0[1]), rising)


def start_layers(Y: np.ndarray, t0, t_stop) -> np.ndarray:
    """:func:`start_layer` of arcs from the states ``Y`` (k, 4) at ``t0`` towards ``t_stop``
    (one value or one an arc), found at once: the same layers."""
    rising = (Y[:, 3] >= 0.0) == (np.asarray(t_stop) >= np.asarray(t0))
    return layer_indices(Y[:, 1], rising)


#: The switching events of a series arc in the standard atmosphere (type, level, direction,
#: terminal): its layer's bottom and top, their levels set by
#: :func:`gravturn.series.layer_switch.set_layer`.
switching_rows = np.array([[cont.EV_ALTITUDE, 0.0, -1.0, E_SWITCH],
                           [cont.EV_ALTITUDE, 0.0, 1.0, E_SWITCH]])


def layer_stops(prm: np.ndarray, i: int) -> tuple[np.ndarray, tuple]:
    """The arc parameters in the layer ``i`` of the standard atmosphere and the arc's own
    events at the layer's boundaries: leaving it downwards or upwards (directions along the
    integration, as the events' are)."""
    lay = US76_LAYERS[i]
    lprm = np.array(prm, dtype=float)
    cont.set_layer(lprm, _NO_EVENTS, i)
    bounds = []
    if i > 0:
        bounds.append((LAYER_EVENTS[0], cont.EV_ALTITUDE, lay.z_lo, -1.0))
    if i < len(US76_LAYERS) - 1:
        bounds.append((LAYER_EVENTS[1], cont.EV_ALTITUDE, lay.z_hi, 1.0))
    return lprm, tuple(bounds)


def with_switching(evt: np.ndarray, prm: np.ndarray) -> np.ndarray:
    """The event table ``evt`` (type, level, direction, terminal) of a series arc of packed
    parameters ``prm``: in the standard atmosphere with :data:`switching_rows` after its own
    events (their levels set at the arc's start layer, :func:`arc_event_table`), else as it
    is."""
    return np.vstack([evt, switching_rows]) if prm[I_ATM] == 2.0 else evt


def arc_event_table(evt: np.ndarray, code: int, prm: np.ndarray, y0: np.ndarray, t0: float,
                    t_stop: float) -> tuple[np.ndarray, np.ndarray]:
    """``(prm, event table)`` of a series arc from ``y0`` at ``t0`` towards ``t_stop``: its
    events ``evt`` (type, level, direction, terminal) linearised for ``code``; in the standard
    atmosphere with the switching events after them and a copy of ``prm`` in the arc's start
    layer (the step loop moves both from layer to layer)."""
    evt = cont.linearize_events(with_switching(evt, prm), code, prm)
    if prm[I_ATM] == 2.0:
        prm = prm.copy()
        cont.set_layer(prm, evt, start_layer(y0, t0, t_stop))
    return prm, evt
