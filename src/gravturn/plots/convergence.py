"""The convergence figure of a comparison: the error of the global series about launch over
time, order by order, one panel per method."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .canvas import pyplot
from .titles import case_name, wrap

__all__ = ["plot_convergence"]


def plot_convergence(comparison: Any, axes: Any = None) -> Any:
    """Error of the global series vs time for several orders N, one panel per method.

    The radius of convergence is marked and the step-by-step solution's error is drawn for
    contrast.  The errors are drawn as they are (no clipping): the log axis extends to the
    largest finite error.  A series that overflowed (an infinite error, "diverged" in the
    table) is marked by a triangle at the top edge, labelled "diverged"; an error of exactly
    zero by a triangle at the bottom edge, labelled "0".

    Parameters
    ----------
    comparison : gravturn.comparison.Comparison
    axes : sequence of matplotlib Axes, optional
        One per method; a new figure when omitted.

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = pyplot()
    gl = comparison.global_series
    if axes is None:
        fig, axes = plt.subplots(1, len(gl), figsize=(4.6 * len(gl), 3.8), squeeze=False,
                                 sharey=True)
        axes = axes[0]
    else:
        axes = np.atleast_1d(axes)
        fig = axes[0].figure
    contrast = [m.max_error_over_flight for m in comparison.methods if m.method == "III"]
    ylim = _error_range(gl, contrast)
    for ax, g in zip(axes, gl):
        _convergence_panel(ax, g, comparison.case.launch.t0, ylim, contrast, ax is axes[0])
    axes[0].set_ylabel("relative error vs reference [-]")
    fig.suptitle(wrap(f"{case_name(comparison.case)}: the global series diverge beyond "
                       f"their radius", fig, 12))
    fig.tight_layout()
    return fig


def _error_range(gl: Any, contrast: list[float]) -> tuple[float, float]:
    """The error axis: every finite error, with a band at the top and the bottom (a tenth of
    the span each) for the markers of the errors a log axis cannot show (inf, 0)."""
    finite = [v for g in gl for row in g.errors for v in row if math.isfinite(v) and v > 0]
    finite += [v for v in contrast if math.isfinite(v) and v > 0]
    a, b = (math.log10(min(finite)), math.log10(max(finite))) if finite else (-17.0, 0.0)
    pad = max(0.5, 0.12 * (b - a))
    return 10.0 ** (a - pad), 10.0 ** (b + pad)


def _convergence_panel(ax: Any, g: Any, t0: float, ylim: tuple[float, float],
                       contrast: list[float], first: bool) -> None:
    """One method's panel: the error of each order, the largest finite error annotated, the
    radius and the step-by-step contrast; a legend on the first panel and on any with an
    edge marker."""
    times = np.array(g.times, dtype=float)
    for N, row in zip(g.orders, g.errors):
        _order_errors(ax, times, N, np.array(row, dtype=float))
    ax.set_ylim(*ylim)
    panel = [(v, t) for row in g.errors for v, t in zip(row, times) if math.isfinite(v)]
    if panel:  # the largest finite error, as the table prints it
        v, t = max(panel)
        ax.annotate(f"{v:.2g}", (t, v), xytext=(-5, 0), textcoords="offset points",
                    ha="right", va="center", fontsize=7)
    ax.axvline(t0 + g.radius_s, color="k", ls="--", lw=1)
    ax.text(t0 + g.radius_s, 0.12, f"  radius {g.radius_s:.3g} s", fontsize=8,
            transform=ax.get_xaxis_transform())
    ax.set_title(f"method {g.method}: one series about launch", fontsize=10)
    ax.set_xlabel("t [s]")
    ax.grid(True, which="both", alpha=0.3)
    for v in contrast:  # the contrast on every panel, its label inside the axes
        if math.isfinite(v) and v > 0:
            ax.axhline(v, color="g", lw=1)
            ax.text(0.98, v * 3, "step-by-step III, whole flight", color="g", fontsize=8,
                    ha="right", va="bottom", transform=ax.get_yaxis_transform())
    if first or any(str(l.get_label()).count(":") for l in ax.lines):
        ax.legend(fontsize=7, loc="upper left")  # every panel with an edge marker


def _order_errors(ax: Any, times: np.ndarray, N: int, raw: np.ndarray) -> None:
    """The errors of order ``N`` as they are; a diverged one (inf) as a triangle at the top
    edge, an error of exactly zero as one at the bottom edge, in the line's colour."""
    e = np.where(np.isfinite(raw) & (raw > 0), raw, np.nan)
    (line,) = ax.semilogy(times, e, marker="o", ms=3, label=f"N = {N}")
    for where, y, mark, what in ((~np.isfinite(raw), 0.97, "^", "diverged (overflow)"),
                                 (raw == 0.0, 0.03, "v", "error 0")):
        if where.any():
            ax.plot(times[where], np.full(where.sum(), y), mark, ms=7, color=line.get_color(),
                    transform=ax.get_xaxis_transform(), clip_on=False, label=f"N = {N}: {what}")
