"""The figures of the two-point problem: the envelope over one or two free parameters, the
matched series of a solution, and the answer of a solve in one figure."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import InputError
from .canvas import colour_map, figure_and_axes, pyplot
from .titles import axes_title, wrap
from .units import unit_of

__all__ = ["plot_envelope", "plot_envelope2", "plot_matching", "plot_solve"]


def plot_envelope(env: Any, ax: Any = None, *, target: float | None = None,
                  solutions: Any = ()) -> Any:
    """A burn-out quantity over the free parameter, with the extremes, the target line and the
    solutions.

    Parameters
    ----------
    env : gravturn.tpbvp.Envelope
    ax : matplotlib Axes, optional
    target : float, optional
        The target value, SI (m, m/s, deg), drawn as a dashed line.
    solutions : sequence of gravturn.tpbvp.Solution
        Circled on the curve.

    Returns
    -------
    matplotlib.figure.Figure
        Altitudes and ranges (``z1``, ``x1``) in km, speeds in m/s, angles in deg.
    """
    from ..tpbvp.problem import quantity
    fig, ax, own = figure_and_axes(ax, (6.4, 4.2))
    f = env.free
    u, k = unit_of(env.quantity)
    ax.plot(env.p, np.asarray(env.q, dtype=float) * k, lw=1.6, label=f"burn-out {env.quantity}")
    if env.max is not None:
        ax.plot([env.argmax], [env.max * k], "^", color="C2",
                label=f"max {env.max * k:.6g} {u} at {env.argmax:.4g} {f.unit}")
        ax.plot([env.argmin], [env.min * k], "v", color="C3",
                label=f"min {env.min * k:.6g} {u} at {env.argmin:.4g} {f.unit}")
    if target is not None:
        ax.axhline(target * k, color="k", ls="--", lw=1, label=f"target {target * k:g} {u}")
    for s in solutions:
        v = s.free[f.name]
        ax.plot([v], [quantity(env.quantity, s.burnout.as_array()) * k], "o", mfc="none", ms=10,
                color="k")
    if solutions:
        ax.plot([], [], "o", mfc="none", color="k", label=f"{len(solutions)} solution(s)")
    ax.set_xlabel(f"{f.name} [{f.unit}]")
    ax.set_ylabel(f"{env.quantity} at burn-out [{u}]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    axes_title(ax, f"performance envelope over {f}")
    if own:
        fig.tight_layout()
    return fig


def plot_envelope2(env: Any, ax: Any = None) -> Any:
    """A burn-out quantity over two free parameters: a map of the grid with a colour bar, the
    inadmissible cells blank, the min and max marked.

    Parameters
    ----------
    env : gravturn.tpbvp.Envelope2
    ax : matplotlib Axes, optional

    Returns
    -------
    matplotlib.figure.Figure
        The grid cell ``(a[i], b[j])`` coloured by ``q[i, j]`` (``pcolormesh``, one cell per
        grid point) in the figure unit: km for ``z1``, ``x1``, m/s for speeds, deg for angles.
    """
    fig, ax, own = figure_and_axes(ax, (6.4, 4.6))
    fa, fb = env.free
    u, k = unit_of(env.quantity)
    Z = np.asarray(env.q, dtype=float) * k  # [i along a, j along b]
    colour_map(ax, np.asarray(env.a, dtype=float), np.asarray(env.b, dtype=float), Z,
                f"{env.quantity} at burn-out [{u}]")
    if env.max is not None:
        ax.plot([env.argmax[0]], [env.argmax[1]], "^", color="w", mec="k", ms=9,
                label=f"max {env.max * k:.6g} {u}")
        ax.plot([env.argmin[0]], [env.argmin[1]], "v", color="r", mec="k", ms=9,
                label=f"min {env.min * k:.6g} {u}")
        ax.legend(fontsize=8, framealpha=0.8)
    n1, n2 = env.points
    bad = n1 * n2 - env.admissible
    title = f"{env.quantity} at burn-out over a {n1} x {n2} grid"
    if bad:
        title += f"; {bad} point(s) without an admissible flight (blank)"
    ax.set_xlabel(f"{fa.name} [{fa.unit}]")
    ax.set_ylabel(f"{fb.name} [{fb.unit}]")
    axes_title(ax, title)
    if own:
        fig.tight_layout()
    return fig


def _free_text(free: dict[str, float]) -> str:
    return ", ".join(f"{k} = {v:.6g} {unit_of(k)[0]}" for k, v in free.items())


def plot_matching(solution: Any, axes: Any = None) -> Any:
    """The ascending and descending series of one solution meeting at t2: z(x) in km and the
    velocities u(t), w(t) in m/s (two axes, or None for a new figure)."""
    plt = pyplot()
    if axes is None:
        fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    else:
        fig = np.atleast_1d(axes)[0].figure
    traj = solution.trajectory
    t2 = solution.t2
    asc_t = np.linspace(traj.t_start, t2, 200)
    desc_t = np.linspace(t2, traj.t_end, 200)
    a, d = traj(asc_t), traj(desc_t)
    axes[0].plot(a.x / 1e3, a.z / 1e3, lw=2, label="ascending (from launch)")
    axes[0].plot(d.x / 1e3, d.z / 1e3, lw=2, ls="--", label="descending (from burn-out)")
    m = traj(t2)
    axes[0].plot(m.x / 1e3, m.z / 1e3, "ko", label=f"match at t2 = {t2:.2f} s")
    axes[0].set_xlabel("downrange x [km]")
    axes[0].set_ylabel("altitude z [km]")
    axes[1].plot(a.t, a.u, lw=2, label="u ascending")
    axes[1].plot(d.t, d.u, lw=2, ls="--", label="u descending")
    axes[1].plot(a.t, a.w, lw=1.2, label="w ascending")
    axes[1].plot(d.t, d.w, lw=1.2, ls="--", label="w descending")
    axes[1].axvline(t2, color="k", lw=0.8)
    axes[1].set_xlabel("t [s]")
    axes[1].set_ylabel("velocity [m/s]")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(wrap(f"{solution.pairing}: {_free_text(solution.free)}", fig, 12))
    fig.tight_layout()
    return fig


def _plot_free_plane(res: Any, ax: Any) -> None:
    """Two (or more) free parameters: the searched box of the first two and the solutions in
    it, each labelled with its burn-out state."""
    f1, f2 = res.free[0], res.free[1]
    ax.plot([f1.lo, f1.hi, f1.hi, f1.lo, f1.lo], [f2.lo, f2.lo, f2.hi, f2.hi, f2.lo], color="0.5",
            lw=1, label="searched range")
    for k, s in enumerate(res.solutions):
        ax.plot([s.free[f1.name]], [s.free[f2.name]], "o", color=f"C{k % 10}", ms=8,
                label=f"solution {k + 1}: {_free_text(s.free)}")
    ax.set_xlabel(f"{f1.name} [{f1.unit}]")
    ax.set_ylabel(f"{f2.name} [{f2.unit}]")
    ax.set_xlim(f1.lo - 0.05 * f1.width, f1.hi + 0.05 * f1.width)
    ax.set_ylim(f2.lo - 0.05 * f2.width, f2.hi + 0.35 * f2.width)  # room for the legend
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")


def plot_solve(res: Any, axes: Any = None) -> Any:
    """The answer of a two-point solve in one figure.

    One free parameter: the envelope with the target and the solutions, then (with a solution)
    the first solution's matched series (three panels).  Several free parameters: the searched
    range of the first two with the solutions in it, then the matched series.  Without a
    solution and without an envelope the one panel states the verdict (no empty axes).  The
    title names the targets and free ranges with their units; long verdicts are wrapped, the
    figure size never changes.

    Parameters
    ----------
    res : gravturn.tpbvp.TPBVPResult
    axes : sequence of matplotlib Axes, optional
        Three with a solution, one without; a new figure when omitted.

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = pyplot()
    has_sol = bool(res.solutions)
    if axes is None:
        fig, axes = plt.subplots(1, 3 if has_sol else 1, figsize=(16 if has_sol else 6.4, 4.6),
                                 squeeze=False)
        axes = axes[0]
    else:
        axes = np.atleast_1d(axes).ravel()
        if len(axes) < (3 if has_sol else 1):
            raise InputError("axes", len(axes), f"{3 if has_sol else 1} axes for this result")
        fig = axes[0].figure
    width = axes[0].get_position().width
    if res.envelope is not None:
        plot_envelope(res.envelope, axes[0], target=res.targets[0].value, solutions=res.solutions)
    elif has_sol and len(res.free) >= 2:
        _plot_free_plane(res, axes[0])
    else:
        axes[0].set_axis_off()
        axes[0].text(0.5, 0.5, wrap(res.message, fig, 9, 0.9 * width), ha="center",
                     va="center", fontsize=9, transform=axes[0].transAxes)
    axes_title(axes[0], res.verdict, width)
    if has_sol:
        plot_matching(res.solutions[0], axes[1:])
    head = ("target " + ", ".join(str(t) for t in res.targets) + "; free " +
            ", ".join(str(f) for f in res.free))
    if has_sol:
        head += f"; {res.solutions[0].pairing}: {_free_text(res.solutions[0].free)}"
    fig.suptitle(wrap(head, fig, 11), fontsize=11)
    fig.tight_layout()
    return fig
