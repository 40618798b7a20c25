"""The dense output of a flight evaluated: the times asked for checked against its span, each
time's piece found, the pieces' states and masses gathered into one :class:`State`."""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from .state import State

__all__ = ["state_at", "times_in_span"]


def times_in_span(t: Any, t_start: float, t_end: float) -> tuple[np.ndarray, bool]:
    """``t`` as a 1-D float array clipped to the span ``[t_start, t_end]`` (either order) and
    whether it was a scalar, or an InputError naming ``t`` (a time of another type or shape,
    not finite, or outside the span)."""
    from ..errors import InputError
    lo, hi = sorted((t_start, t_end))
    span = f"{lo:.15g} <= t <= {hi:.15g} (s), the span of this trajectory"
    ts, scalar = _times(t, span)
    tol = 1e-12 * max(hi - lo, 1.0)
    bad = ~np.isfinite(ts) | (ts < lo - tol) | (ts > hi + tol)
    if np.any(bad):
        raise InputError("t", float(ts[bad][0]), span)
    return np.clip(ts, lo, hi), scalar


def state_at(pieces: Sequence[Any], ts: np.ndarray, scalar: bool) -> State:
    """The state at the times ``ts`` (in the span) from the dense-output ``pieces`` (in time
    order): floats for a ``scalar`` time, else arrays."""
    Y = np.empty((ts.shape[0], 4))
    mass = np.empty(ts.shape[0])
    if len(pieces) == 1:
        Y[:] = pieces[0].evaluate(ts)
        mass[:] = pieces[0].mass(ts)
    else:
        idx = _piece_index(pieces, ts)
        for k in np.unique(idx):
            sel = idx == k
            Y[sel] = pieces[k].evaluate(ts[sel])
            mass[sel] = pieces[k].mass(ts[sel])
    if scalar:
        return State(float(ts[0]), float(Y[0, 0]), float(Y[0, 1]), float(Y[0, 2]),
                     float(Y[0, 3]), float(mass[0]))
    return State(ts, Y[:, 0].copy(), Y[:, 1].copy(), Y[:, 2].copy(), Y[:, 3].copy(), mass)


def _piece_index(pieces: Sequence[Any], ts: np.ndarray) -> np.ndarray:
    starts = np.array([min(p.t_a, p.t_b) for p in pieces])
    return np.clip(np.searchsorted(starts, ts, side="right") - 1, 0, len(pieces) - 1)


def _times(t: Any, span: str) -> tuple[np.ndarray, bool]:
    """``t`` as a 1-D float array and whether it was a scalar, or an InputError naming ``t``."""
    from ..errors import InputError
    allowed = f"a real time or a 1-D array of real times, {span}"
    if t is None or isinstance(t, (bool, np.bool_, str, bytes)):
        raise InputError("t", t, allowed)
    try:
        a = np.asarray(t)
    except (TypeError, ValueError, OverflowError):  # ragged sequences, failing __array__
        raise InputError("t", type(t).__name__, allowed) from None
    if a.ndim > 1 or a.dtype.kind not in "iuf":
        raise InputError("t", f"{a.dtype} array of shape {a.shape}" if a.ndim else t, allowed)
    try:
        ts = np.atleast_1d(a.astype(float))
    except (TypeError, ValueError, OverflowError):
        raise InputError("t", t, allowed) from None
    return ts, a.ndim == 0
