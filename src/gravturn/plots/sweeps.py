"""The figure of a sweep or a Monte Carlo run: a burn-out quantity over one key, as a map over
two, or as a histogram."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import InputError
from .canvas import colour_map, figure_and_axes
from .titles import axes_title, same_format
from .units import axis_label, unit_of

__all__ = ["SWEEP_QUANTITIES", "plot_sweep"]

#: Burn-out quantities :func:`plot_sweep` draws.
SWEEP_QUANTITIES = ("z", "x", "u", "w", "speed", "gamma_deg", "t", "mass")
_WORDS = {"x": "downrange x", "z": "altitude z", "u": "horizontal velocity u",
          "w": "vertical velocity w", "speed": "speed", "gamma_deg": "flight path angle",
          "t": "time t", "mass": "mass"}


def plot_sweep(res: Any, quantity: str = "z", ax: Any = None) -> Any:
    """A burn-out quantity of a sweep, drawn by the kind of sweep.

    One key: the quantity against the swept value, points that ended early marked by their
    status (their end state).  A grid over two keys: a map of the quantity over the two keys
    (points that did not reach burn-out blank and crossed), with a colour bar.  A Monte Carlo
    run, several zipped keys or a grid over more keys: the histogram, with the mean and the
    standard deviation in one format and unit and the 5 / 50 / 95 % percentiles.

    Parameters
    ----------
    res : gravturn.sweeps.SweepResult
    quantity : str
        One of :data:`SWEEP_QUANTITIES`: ``z`` (default), ``x`` (km), ``u``, ``w``,
        ``speed`` (m/s), ``gamma_deg`` (deg), ``t`` (s), ``mass`` (kg).
    ax : matplotlib Axes, optional

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    InputError
        For a quantity not in :data:`SWEEP_QUANTITIES`.
    """
    if quantity not in SWEEP_QUANTITIES:
        raise InputError("quantity", quantity, "one of " + ", ".join(SWEEP_QUANTITIES))
    fig, ax, own = figure_and_axes(ax, (6.4, 4.2))
    width = ax.get_position().width  # before a colour bar narrows the axes
    if len(res.names) == 1 and res.dispersions is None:
        _sweep_over_one_key(res, quantity, ax, width)
    elif res.shape is not None and len(res.shape) == 2 and res.dispersions is None:
        _sweep_map(res, quantity, ax, width)
    else:
        _sweep_histogram(res, quantity, ax, width)
    ax.grid(True, alpha=0.3)
    if own:
        fig.tight_layout()
    return fig


def _burnout_values(res: Any, quantity: str) -> tuple[np.ndarray, str, str]:
    """The quantity of every point in its figure unit, the unit, and the axis label."""
    unit, k = unit_of(quantity)
    y = np.asarray(res.column(quantity), dtype=float) * k
    return y, unit, f"{_WORDS[quantity]} at burn-out [{unit}]"


def _sweep_over_one_key(res: Any, quantity: str, ax: Any, width: float) -> None:
    """One key: the quantity over the swept value, the points that ended early marked by
    their status at their end state."""
    y, _, lab = _burnout_values(res, quantity)
    ok = res.ok
    p = res.inputs[:, 0] * unit_of(res.names[0])[1]
    order = np.argsort(p)
    ax.plot(p[order][ok[order]], y[order][ok[order]], ".-", ms=3, lw=1, label="burn-out")
    for st in sorted(set(res.status.tolist()) - {"burnout"}):
        m = res.status == st
        ax.plot(p[m], y[m], "x", ms=5, label=f"{st} ({int(m.sum())}; end state)")
    ax.set_xlabel(axis_label(res.names[0]))
    ax.set_ylabel(lab)
    ax.legend(fontsize=8)
    axes_title(ax, f"sweep of {len(res)} points ({res.method}, tol {res.tol:g})", width)


def _sweep_map(res: Any, quantity: str, ax: Any, width: float) -> None:
    """A grid over two keys: the quantity as a map with a colour bar, the points that did
    not reach burn-out blank and crossed."""
    y, _, lab = _burnout_values(res, quantity)
    ok = res.ok
    n1, n2 = res.names
    c1 = np.asarray(res.coords[n1], dtype=float) * unit_of(n1)[1]
    c2 = np.asarray(res.coords[n2], dtype=float) * unit_of(n2)[1]
    Z = np.where(ok, y, np.nan).reshape(res.shape)  # [i along n1, j along n2]
    colour_map(ax, c1, c2, Z, lab)
    bad = ~ok
    title = (f"{_WORDS[quantity]} at burn-out over a {res.shape[0]} x {res.shape[1]} grid "
             f"({res.method}, tol {res.tol:g})")
    if bad.any():
        P = res.inputs
        ax.plot(P[bad, 0] * unit_of(n1)[1], P[bad, 1] * unit_of(n2)[1], "x", color="r",
                ms=4, label="no burn-out")
        title += f"; x: {int(bad.sum())} points without burn-out (blank)"
    ax.set_xlabel(axis_label(n1))
    ax.set_ylabel(axis_label(n2))
    axes_title(ax, title, width)


def _sweep_histogram(res: Any, quantity: str, ax: Any, width: float) -> None:
    """Monte Carlo, zipped keys or a grid over more keys: the histogram of the points that
    reached burn-out, the 5 / 50 / 95 % percentiles dashed, mean and deviation in the title."""
    y, unit, lab = _burnout_values(res, quantity)
    ok = res.ok
    yy = y[ok & np.isfinite(y)]
    ax.hist(yy, bins=min(60, max(10, int(np.sqrt(max(yy.size, 1))))), color="C0", alpha=0.8)
    if yy.size:
        p5, p50, p95 = np.percentile(yy, [5, 50, 95])
        for q, ls in ((p5, ":"), (p50, "--"), (p95, ":")):
            ax.axvline(q, color="k", ls=ls, lw=1)
        mean, std = same_format(float(yy.mean()), float(yy.std(ddof=1)) if yy.size > 1 else 0.0)
        axes_title(ax, f"{int(ok.sum())} of {len(res)} points: {_WORDS[quantity]} mean "
                        f"{mean} {unit}, std {std} {unit} (5 / 50 / 95 % dashed)", width)
    ax.set_xlabel(lab)
    ax.set_ylabel("points [-]")
