"""The figures of the derivatives of a flight: the sensitivities of an end quantity as bars
(:func:`plot_sensitivity`), and the 1- and 3-sigma ellipses of a linear covariance over two
quantities, on a Monte Carlo scatter when one is given (:func:`plot_covariance`)."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import InputError
from .canvas import figure_and_axes
from .titles import axes_title
from .units import unit_of

__all__ = ["plot_sensitivity", "plot_covariance"]


def _row(quantities, q: str) -> int:
    if q not in quantities:
        raise InputError("quantity", q, "one of " + ", ".join(quantities))
    return list(quantities).index(q)


def plot_sensitivity(sens: Any, quantity: str = "z", ax: Any = None) -> Any:
    """The first derivatives of one end quantity as horizontal bars, each normalised to a
    relative change: ``d(q)/d(key) * key / q``, the percent change of ``q`` for a one-percent
    change of the key (keys at 0, such as an angle of 0 deg, are drawn per unit of the key and
    say so).

    Parameters
    ----------
    sens : gravturn.SensitivityResult
    quantity : str
        One of its quantities (``z`` by default).
    ax : matplotlib Axes, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    i = _row(sens.quantities, quantity)
    fig, ax, own = figure_and_axes(ax, (6.4, 0.6 + 0.45 * len(sens.wrt) + 1.2))
    q = sens.values[i]
    case = sens.case
    labels, bars = [], []
    from ..caseio import case_to_dict
    from ..sweeps.montecarlo import nominal_value
    base = case_to_dict(case)
    for j, key in enumerate(sens.wrt):
        d = sens.jacobian[i, j]
        x = nominal_value(base, key)
        if x and q:
            bars.append(d * x / q)
            labels.append(key)
        else:
            bars.append(d / abs(q) if q else d)
            labels.append(f"{key} (per {sens.key_units[j]})")
    y = np.arange(len(bars))
    ax.barh(y, bars, color=["C0" if b >= 0 else "C3" for b in bars])
    ax.set_yticks(y, labels, fontsize=8)
    ax.axvline(0.0, color="k", lw=0.8)
    ax.invert_yaxis()
    ax.set_xlabel(f"relative sensitivity of {quantity} at the end (% per % of the key)")
    axes_title(ax, f"sensitivities of {quantity} = {q:.6g} {sens.unit(quantity)} "
                   f"({sens.status.value}; method {sens.method}, tol {sens.tol:g})",
               ax.get_position().width)
    ax.grid(True, axis="x", alpha=0.3)
    if own:
        fig.tight_layout()
    return fig


def plot_covariance(cv: Any, x: str = "z", y: str = "w", mc: Any = None, ax: Any = None) -> Any:
    """The 1- and 3-sigma ellipses of the linear covariance of two end quantities about their
    linear mean, over the end points of a Monte Carlo run of the same inputs when ``mc`` (a
    :class:`gravturn.SweepResult` of :func:`gravturn.monte_carlo`) is given.

    Parameters
    ----------
    cv : gravturn.CovarianceResult
    x, y : str
        Two of its quantities (``z`` and ``w`` by default).
    mc : gravturn.SweepResult, optional
    ax : matplotlib Axes, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    i, j = _row(cv.quantities, x), _row(cv.quantities, y)
    (ux, kx), (uy, ky) = unit_of(x), unit_of(y)
    fig, ax, own = figure_and_axes(ax, (6.4, 4.8))
    if mc is not None:
        ok = mc.ok
        ax.plot(np.asarray(mc.column(x))[ok] * kx, np.asarray(mc.column(y))[ok] * ky, ".",
                ms=1.5, alpha=0.3, color="0.4", label=f"Monte Carlo ({int(ok.sum())} points)")
    C = np.array([[cv.cov[i, i], cv.cov[i, j]], [cv.cov[j, i], cv.cov[j, j]]])
    w, V = np.linalg.eigh(C)
    t = np.linspace(0.0, 2.0 * np.pi, 241)
    circle = np.stack([np.cos(t), np.sin(t)])
    for n, ls in ((1, "-"), (3, "--")):
        e = V @ (np.sqrt(np.maximum(w, 0.0))[:, None] * circle) * n
        ax.plot((cv.mean[i] + e[0]) * kx, (cv.mean[j] + e[1]) * ky, ls, color="C3",
                label=f"{n}-sigma (linear)")
    ax.plot([cv.mean[i] * kx], [cv.mean[j] * ky], "+", color="C3", ms=10)
    ax.set_xlabel(f"{x} at the end [{ux}]")
    ax.set_ylabel(f"{y} at the end [{uy}]")
    ax.legend(fontsize=8)
    r = cv.corr[i, j]
    axes_title(ax, f"linear covariance of {x} and {y}: std {cv.std[i] * kx:.4g} {ux}, "
                   f"{cv.std[j] * ky:.4g} {uy}, correlation {r:.3f}", ax.get_position().width)
    ax.grid(True, alpha=0.3)
    if own:
        fig.tight_layout()
    return fig
