"""Figures (matplotlib, the optional ``[plot]`` extra; never imported by the core).

Every function accepts ``ax=`` (or ``axes=``) to draw into existing axes and returns the figure.
"""

from __future__ import annotations

import math
import os
from typing import Any

import numpy as np

from .errors import GravturnError

__all__ = ["plot_sweep", "plot_convergence", "plot_trajectory", "plot_histories",
           "plot_simulation", "plot_envelope", "plot_matching", "plot_solve", "save", "close",
           "FORMATS"]

#: The file formats :func:`save` writes, by extension.
FORMATS = (".png", ".pdf", ".svg")


def _plt():
    try:
        import matplotlib
        if matplotlib.get_backend().lower() not in ("agg", "pdf", "svg", "ps", "cairo") \
                and not _interactive():
            matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise GravturnError("plots need matplotlib: pip install 'gravturn[plot]'") from e
    return plt


def _interactive() -> bool:
    import sys
    return hasattr(sys, "ps1") or "ipykernel" in sys.modules


def save(fig: Any, path: str | os.PathLike) -> None:
    """Save a figure to exactly ``path`` (one file; nothing is appended to the name); the format
    is the extension, one of :data:`FORMATS`, or an InputError."""
    ext = os.path.splitext(os.fspath(path))[1].lower()
    if ext not in FORMATS:
        from .errors import InputError
        raise InputError("path", os.fspath(path), "a path ending in " + ", ".join(FORMATS))
    fig.savefig(path, format=ext[1:], dpi=130, bbox_inches="tight")


def close(fig: Any) -> None:
    """Release a figure made by this module (pyplot keeps every figure until closed)."""
    import sys
    plt = sys.modules.get("matplotlib.pyplot")
    if plt is not None:
        plt.close(fig)


def plot_convergence(comparison: Any, axes: Any = None) -> Any:
    """Error of the global series vs time for several orders N, one panel per method, with the
    radius of convergence marked and the step-by-step solution's error for contrast."""
    plt = _plt()
    gl = comparison.global_series
    if axes is None:
        fig, axes = plt.subplots(1, len(gl), figsize=(4.6 * len(gl), 3.8), squeeze=False,
                                 sharey=True)
        axes = axes[0]
    else:
        axes = np.atleast_1d(axes)
        fig = axes[0].figure
    t0 = comparison.case.launch.t0
    for ax, g in zip(axes, gl):
        times = np.array(g.times)
        for N, row in zip(g.orders, g.errors):
            e = np.array([v if math.isfinite(v) else np.nan for v in row])
            e = np.clip(e, 1e-17, 1e17)
            ax.semilogy(times, e, marker="o", ms=3, label=f"N = {N}")
        ax.axvline(t0 + g.radius_s, color="k", ls="--", lw=1)
        ax.text(t0 + g.radius_s, 1e-15, f"  radius {g.radius_s:.3g} s", fontsize=8)
        ax.set_title(f"method {g.method}: one series about launch")
        ax.set_xlabel("t [s]")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("relative error vs reference")
    axes[0].legend(fontsize=8, loc="upper left")
    for m in comparison.methods:
        if m.method == "III" and len(axes):
            for ax in axes:  # the contrast on every panel, its label inside the axes
                ax.axhline(m.max_error_over_flight, color="g", lw=1)
                ax.text(0.98, m.max_error_over_flight * 3, "step-by-step III, whole flight",
                        color="g", fontsize=8, ha="right", va="bottom",
                        transform=ax.get_yaxis_transform())
    fig.suptitle(f"{comparison.case.name or 'case'}: the global series diverge beyond their radius")
    fig.tight_layout()
    return fig


def plot_trajectory(traj: Any, ax: Any = None, *, n: int = 400) -> Any:
    """Altitude vs downrange, with burn-out, phase boundaries and events marked."""
    plt = _plt()
    if ax is None:
        fig, ax = plt.subplots(figsize=(6.4, 4.2))
    else:
        fig = ax.figure
    s = traj.sample(n, include_segment_ends=True)
    ax.plot(s.x / 1e3, s.z / 1e3, lw=1.8, label=f"method {traj.method}")
    for ph in traj.phases[:-1]:
        ax.plot(ph.end.x / 1e3, ph.end.z / 1e3, "s", ms=5, label=f"end of {ph.name}")
    if traj.burnout is not None:
        b = traj.burnout
        ax.plot(b.x / 1e3, b.z / 1e3, "r*", ms=12, label="burn-out")
    elif traj.end is not None:
        ax.plot(traj.end.x / 1e3, traj.end.z / 1e3, "kx", ms=10, label=traj.status.code)
    for e in traj.events:
        if e.name not in ("rail release", "pitch-over kick"):
            ax.plot(e.state.x / 1e3, e.state.z / 1e3, "o", mfc="none", ms=7, label=e.name)
    ax.set_xlabel("downrange x [km]")
    ax.set_ylabel("altitude z [km]")
    ax.set_title(f"{traj.case.name or 'trajectory'}: {traj.status.value}", fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def plot_histories(traj: Any, axes: Any = None, *, n: int = 400) -> Any:
    """u, w, speed, flight path angle, mass and dynamic pressure vs time."""
    plt = _plt()
    if axes is None:
        fig, axes = plt.subplots(2, 3, figsize=(12, 6), sharex=True)
    else:
        fig = np.atleast_1d(axes).ravel()[0].figure
    axes = np.atleast_1d(axes).ravel()
    s = traj.sample(n, include_segment_ends=True)
    env, z0 = traj.case.environment, traj.case.launch.z0
    q = 0.5 * env.rho0 * np.exp(-(s.z - z0) / env.scale_height) * s.speed ** 2
    # at speed zero (a start from rest) the direction is the launch direction, not atan2(0, 0)
    gamma = np.where(s.speed > 0.0, s.gamma_deg, np.nan)
    g_rest = traj.info.get("gamma_star_deg") if traj.case.launch.mode == "rest" else None
    if g_rest is not None:
        gamma = np.where(s.speed > 0.0, gamma, g_rest)
    panels = [(s.u, "u [m/s]"), (s.w, "w [m/s]"), (s.speed, "speed [m/s]"),
              (gamma, "flight path angle [deg]"), (s.mass / 1e3, "mass [t]"),
              (q / 1e3, "dynamic pressure [kPa]")]
    for ax, (y, lab) in zip(axes, panels):
        ax.plot(s.t, y, lw=1.5)
        ax.set_ylabel(lab)
        ax.grid(True, alpha=0.3)
        for ph in traj.phases[:-1]:
            ax.axvline(ph.end.t, color="0.6", lw=0.8, ls=":")
    for ax in axes[-3:]:
        ax.set_xlabel("t [s]")
    fig.suptitle(f"{traj.case.name or 'trajectory'} (method {traj.method})")
    fig.tight_layout()
    return fig


def plot_simulation(traj: Any, *, n: int = 400) -> Any:
    """One figure of a flight: z(x) on top (:func:`plot_trajectory`) and the six time histories
    below it (:func:`plot_histories`), so that one path holds the whole picture."""
    plt = _plt()
    fig = plt.figure(figsize=(12, 10.5))
    grid = fig.add_gridspec(3, 3, height_ratios=(1.5, 1, 1))
    plot_trajectory(traj, fig.add_subplot(grid[0, :]), n=n)
    first = fig.add_subplot(grid[1, 0])
    axes = [first] + [fig.add_subplot(grid[1 + k // 3, k % 3], sharex=first) for k in range(1, 6)]
    plot_histories(traj, np.array(axes), n=n)
    return fig


def plot_envelope(env: Any, ax: Any = None, *, target: float | None = None,
                  solutions: Any = ()) -> Any:
    """A burn-out quantity over the free parameter, with the extremes, the target line and the
    solutions."""
    plt = _plt()
    from .tpbvp.problem import QUANTITIES
    if ax is None:
        fig, ax = plt.subplots(figsize=(6.4, 4.2))
    else:
        fig = ax.figure
    f = env.free
    ax.plot(env.p, env.q, lw=1.6, label=f"burn-out {env.quantity}")
    if env.max is not None:
        u = QUANTITIES[env.quantity]
        ax.plot([env.argmax], [env.max], "^", color="C2",
                label=f"max {env.max:.6g} {u} at {env.argmax:.4g} {f.unit}")
        ax.plot([env.argmin], [env.min], "v", color="C3",
                label=f"min {env.min:.6g} {u} at {env.argmin:.4g} {f.unit}")
    if target is not None:
        ax.axhline(target, color="k", ls="--", lw=1, label=f"target {target:g}")
    for s in solutions:
        v = s.free[f.name]
        from .tpbvp.problem import quantity
        ax.plot([v], [quantity(env.quantity, s.burnout.as_array())], "o", mfc="none", ms=10,
                color="k")
    if solutions:
        ax.plot([], [], "o", mfc="none", color="k", label=f"{len(solutions)} solution(s)")
    ax.set_xlabel(f"{f.name} [{f.unit}]")
    ax.set_ylabel(f"{env.quantity} [{QUANTITIES[env.quantity]}]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(f"performance envelope over {f}", fontsize=9)
    return fig


def plot_matching(solution: Any, axes: Any = None) -> Any:
    """The ascending and descending series of one solution meeting at t2: z(x) and u(t)."""
    plt = _plt()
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
    axes[0].set_xlabel("x [km]")
    axes[0].set_ylabel("z [km]")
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
    fig.suptitle(f"{solution.pairing}: " + ", ".join(f"{k} = {v:.6g}" for k, v in solution.free.items()))
    fig.tight_layout()
    return fig


def plot_solve(res: Any, axes: Any = None) -> Any:
    """Envelope (with the target and solutions) and the first solution's matched series; three
    panels with a solution, one without (``axes`` of that many, or None for a new figure)."""
    plt = _plt()
    has_sol = bool(res.solutions)
    if axes is None:
        fig, axes = plt.subplots(1, 3 if has_sol else 1, figsize=(16 if has_sol else 6.4, 4.2),
                                 squeeze=False)
        axes = axes[0]
    else:
        axes = np.atleast_1d(axes).ravel()
        if len(axes) < (3 if has_sol else 1):
            from .errors import InputError
            raise InputError("axes", len(axes), f"{3 if has_sol else 1} axes for this result")
        fig = axes[0].figure
    if res.envelope is not None:
        plot_envelope(res.envelope, axes[0], target=res.targets[0].value, solutions=res.solutions)
    else:
        axes[0].text(0.5, 0.5, "no envelope (several free parameters)", ha="center",
                     transform=axes[0].transAxes)
    axes[0].set_title(res.verdict, fontsize=9)
    if has_sol:
        plot_matching(res.solutions[0], axes[1:])
    fig.tight_layout()
    return fig


def plot_sweep(res: Any, quantity: str = "z", ax: Any = None) -> Any:
    """A burn-out quantity of a sweep: against the swept value (one key; points that ended
    early marked by their status), or its histogram (Monte Carlo, several keys or a grid)."""
    plt = _plt()
    if ax is None:
        fig, ax = plt.subplots(figsize=(6.4, 4.2))
    else:
        fig = ax.figure
    units = {"x": "m", "z": "m", "u": "m/s", "w": "m/s", "speed": "m/s", "gamma_deg": "deg",
             "t": "s", "mass": "kg"}
    y = res.column(quantity)
    lab = f"{quantity} at burn-out [{units.get(quantity, '')}]"
    ok = res.ok
    if len(res.names) == 1 and res.dispersions is None:
        p = res.inputs[:, 0]
        order = np.argsort(p)
        ax.plot(p[order][ok[order]], y[order][ok[order]], ".-", ms=3, lw=1, label="burn-out")
        for st in sorted(set(res.status.tolist()) - {"burnout"}):
            m = res.status == st
            ax.plot(p[m], y[m], "x", ms=5, label=f"{st} ({int(m.sum())}; end state)")
        ax.set_xlabel(res.names[0])
        ax.set_ylabel(lab)
        ax.legend(fontsize=8)
        ax.set_title(f"sweep of {len(res)} points ({res.method}, tol {res.tol:g})", fontsize=9)
    else:
        ax.hist(y[ok], bins=min(60, max(10, int(np.sqrt(ok.sum())))), color="C0", alpha=0.8)
        st = res.summary()["stats"].get(quantity)
        if st:
            for q, ls in (("p5", ":"), ("p50", "--"), ("p95", ":")):
                ax.axvline(st[q], color="k", ls=ls, lw=1)
            ax.set_title(f"{int(ok.sum())} of {len(res)} points: mean {st['mean']:.6g}, "
                         f"std {st['std']:.3g} (5 / 50 / 95 % dashed)", fontsize=9)
        ax.set_xlabel(lab)
        ax.set_ylabel("points")
    ax.grid(True, alpha=0.3)
    return fig
