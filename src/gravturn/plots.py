"""Figures (matplotlib, the optional ``[plot]`` extra; never imported by the core).

Every function accepts ``ax=`` (or ``axes=``) to draw into existing axes and returns the figure.
"""

from __future__ import annotations

import math
import os
import textwrap
from typing import Any

import numpy as np

from .errors import GravturnError

__all__ = ["plot_sweep", "plot_convergence", "plot_trajectory", "plot_histories",
           "plot_simulation", "plot_envelope", "plot_envelope2", "plot_matching", "plot_solve",
           "save", "close",
           "FORMATS", "DPI", "SWEEP_QUANTITIES", "unit_of", "axis_label"]

#: The file formats :func:`save` writes, by extension.
FORMATS = (".png", ".pdf", ".svg")
#: Resolution of :func:`save`: an image is ``figsize * DPI`` pixels, whatever its content.
DPI = 130

#: The unit of every case key and result field, by its last dotted component (``launch.gamma_deg``
#: -> ``gamma_deg``), as ``(unit shown, factor from SI)``: altitudes and ranges in km.  A key not
#: listed takes the unit its suffix implies (``_deg``, ``_mass``, ``_time``, ``_speed``,
#: ``_length``), else none.
_UNITS: dict[str, tuple[str, float]] = {
    # results
    "x": ("km", 1e-3), "z": ("km", 1e-3), "u": ("m/s", 1.0), "w": ("m/s", 1.0),
    "speed": ("m/s", 1.0), "gamma_deg": ("deg", 1.0), "t": ("s", 1.0), "mass": ("kg", 1.0),
    "x1": ("km", 1e-3), "z1": ("km", 1e-3), "u1": ("m/s", 1.0), "w1": ("m/s", 1.0),
    "v1": ("m/s", 1.0), "gamma1": ("deg", 1.0),
    # environment
    "g": ("m/s\u00b2", 1.0), "rho0": ("kg/m\u00b3", 1.0), "scale_height": ("km", 1e-3),
    # vehicle and stages
    "m0": ("kg", 1.0), "thrust": ("N", 1.0), "mass_flow": ("kg/s", 1.0),
    "propellant_mass": ("kg", 1.0), "area": ("m\u00b2", 1.0), "cd": ("-", 1.0), "cl": ("-", 1.0),
    "alpha_deg": ("deg", 1.0), "eps_deg": ("deg", 1.0), "jettison_mass": ("kg", 1.0),
    "coast_time": ("s", 1.0),
    # launch
    "t0": ("s", 1.0), "x0": ("km", 1e-3), "z0": ("km", 1e-3), "u0": ("m/s", 1.0),
    "w0": ("m/s", 1.0), "rail_length": ("m", 1.0), "rail_release_speed": ("m/s", 1.0),
    "kick_time": ("s", 1.0), "kick_speed": ("m/s", 1.0), "kick_deg": ("deg", 1.0),
    # free parameters of the two-point problem
    "cutoff": ("s", 1.0), "launch_angle": ("deg", 1.0),
}
_SUFFIX_UNITS = (("_deg", ("deg", 1.0)), ("_mass", ("kg", 1.0)), ("_time", ("s", 1.0)),
                 ("_speed", ("m/s", 1.0)), ("_length", ("m", 1.0)), ("_flow", ("kg/s", 1.0)))
#: Burn-out quantities :func:`plot_sweep` draws.
SWEEP_QUANTITIES = ("z", "x", "u", "w", "speed", "gamma_deg", "t", "mass")
_WORDS = {"x": "downrange x", "z": "altitude z", "u": "horizontal velocity u",
          "w": "vertical velocity w", "speed": "speed", "gamma_deg": "flight path angle",
          "t": "time t", "mass": "mass"}



def _name(case) -> str:
    """The case's name for a title (control characters escaped; see Case.display_name)."""
    return getattr(case, "display_name", None) or getattr(case, "name", "") or "case"

def unit_of(key: str) -> tuple[str, float]:
    """The unit a figure shows a case key or result field in, and the factor from SI.

    Parameters
    ----------
    key : str
        A sweep key (``launch.gamma_deg``, ``stage.2.thrust``), a result field (``z``,
        ``speed``) or a two-point quantity (``z1``).

    Returns
    -------
    (str, float)
        The unit (``"deg"``, ``"km"``, ``"-"`` for a dimensionless key, ``""`` if unknown) and
        the factor that converts the SI value to it (1e-3 for km).
    """
    name = str(key).rsplit(".", 1)[-1]
    if name in _UNITS:
        return _UNITS[name]
    for suffix, unit in _SUFFIX_UNITS:
        if name.endswith(suffix):
            return unit
    return ("", 1.0)


def axis_label(key: str, what: str | None = None) -> str:
    """``"launch.gamma_deg [deg]"``: a key (or ``what``) with the unit of :func:`unit_of`."""
    unit = unit_of(key)[0]
    return f"{what or key} [{unit}]" if unit else (what or key)


def _wrap(text: str, fig: Any, fontsize: float = 10.0, share: float = 1.0) -> str:
    """``text`` wrapped to lines that fit ``share`` of the figure's width at ``fontsize``."""
    chars = max(20, int(share * fig.get_figwidth() * 72.0 / (0.55 * fontsize)))
    return "\n".join(textwrap.wrap(str(text), chars, break_long_words=True)) or str(text)


def _same_format(mean: float, std: float) -> tuple[str, str]:
    """Mean and standard deviation with the same number of decimals (three significant
    digits of the deviation), never in exponent notation for one and not the other."""
    if math.isfinite(std) and std > 0:
        d = min(10, max(0, 2 - math.floor(math.log10(std))))
    else:
        d = 6
    if abs(mean) >= 1e9 or abs(std) >= 1e9:
        return f"{mean:.4e}", f"{std:.3e}"
    return f"{mean:.{d}f}", f"{std:.{d}f}"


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
    is the extension, one of :data:`FORMATS`, or an InputError.  A PNG is the figure's size
    times :data:`DPI` pixels."""
    ext = os.path.splitext(os.fspath(path))[1].lower()
    if ext not in FORMATS:
        from .errors import InputError
        raise InputError("path", os.fspath(path), "a path ending in " + ", ".join(FORMATS))
    # the figure's own size (no bbox_inches="tight"): every figure keeps its text inside
    # itself, so an image is figsize * DPI pixels whatever its titles say
    fig.savefig(path, format=ext[1:], dpi=DPI)


def close(fig: Any) -> None:
    """Release a figure made by this module (pyplot keeps every figure until closed)."""
    import sys
    plt = sys.modules.get("matplotlib.pyplot")
    if plt is not None:
        plt.close(fig)


def _figure_and_axes(ax: Any, figsize: tuple[float, float]) -> tuple[Any, Any, bool]:
    """The figure of ``ax``, or (``ax`` None) a new figure of ``figsize`` with one axes; the
    flag says the figure is new, to be laid out by the caller once drawn."""
    plt = _plt()
    if ax is None:
        fig, ax = plt.subplots(figsize=figsize)
        return fig, ax, True
    return ax.figure, ax, False


def _colour_map(ax: Any, a: Any, b: Any, Z: Any, label: str) -> None:
    """``Z[i, j]`` over the grid ``(a[i], b[j])``, one cell a point, the NaN cells blank, with
    a colour bar labelled ``label``."""
    mesh = ax.pcolormesh(a, b, np.ma.masked_invalid(Z.T), shading="nearest", cmap="viridis")
    cb = ax.figure.colorbar(mesh, ax=ax)
    cb.set_label(label)


def _axes_title(ax: Any, text: str, width: float | None = None) -> None:
    """An axes title in 9 pt, wrapped to ``width`` (a share of the figure; default the axes'
    width now)."""
    if width is None:
        width = ax.get_position().width
    ax.set_title(_wrap(text, ax.figure, 9, width), fontsize=9)


def plot_convergence(comparison: Any, axes: Any = None) -> Any:
    """Error of the global series vs time for several orders N, one panel per method.

    The radius of convergence is marked and the step-by-step solution's error is drawn for
    contrast.  The errors are drawn as they are (no clipping): the log axis extends to the
    largest finite error.  A series that overflowed (an infinite error, "diverged" in the
    table) is marked by a triangle at the top edge, labelled "diverged"; an error of exactly
    zero by a triangle at the bottom edge, labelled "0".

    Parameters
    ----------
    comparison : gravturn.compare.Comparison
    axes : sequence of matplotlib Axes, optional
        One per method; a new figure when omitted.

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = _plt()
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
    fig.suptitle(_wrap(f"{_name(comparison.case)}: the global series diverge beyond "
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


def plot_trajectory(traj: Any, ax: Any = None, *, n: int = 400) -> Any:
    """Altitude vs downrange, with burn-out, phase boundaries and events marked."""
    fig, ax, own = _figure_and_axes(ax, (6.4, 4.2))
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
    _axes_title(ax, f"{_name(traj.case)}: {traj.status.value}")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    if own:
        fig.tight_layout()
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
    fig.suptitle(f"{_name(traj.case)} (method {traj.method})")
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
    from .tpbvp.problem import quantity
    fig, ax, own = _figure_and_axes(ax, (6.4, 4.2))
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
    _axes_title(ax, f"performance envelope over {f}")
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
    fig, ax, own = _figure_and_axes(ax, (6.4, 4.6))
    fa, fb = env.free
    u, k = unit_of(env.quantity)
    Z = np.asarray(env.q, dtype=float) * k  # [i along a, j along b]
    _colour_map(ax, np.asarray(env.a, dtype=float), np.asarray(env.b, dtype=float), Z,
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
    _axes_title(ax, title)
    if own:
        fig.tight_layout()
    return fig

def _free_text(free: dict[str, float]) -> str:
    return ", ".join(f"{k} = {v:.6g} {unit_of(k)[0]}" for k, v in free.items())


def plot_matching(solution: Any, axes: Any = None) -> Any:
    """The ascending and descending series of one solution meeting at t2: z(x) in km and the
    velocities u(t), w(t) in m/s (two axes, or None for a new figure)."""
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
    fig.suptitle(_wrap(f"{solution.pairing}: {_free_text(solution.free)}", fig, 12))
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
    plt = _plt()
    has_sol = bool(res.solutions)
    if axes is None:
        fig, axes = plt.subplots(1, 3 if has_sol else 1, figsize=(16 if has_sol else 6.4, 4.6),
                                 squeeze=False)
        axes = axes[0]
    else:
        axes = np.atleast_1d(axes).ravel()
        if len(axes) < (3 if has_sol else 1):
            from .errors import InputError
            raise InputError("axes", len(axes), f"{3 if has_sol else 1} axes for this result")
        fig = axes[0].figure
    width = axes[0].get_position().width
    if res.envelope is not None:
        plot_envelope(res.envelope, axes[0], target=res.targets[0].value, solutions=res.solutions)
    elif has_sol and len(res.free) >= 2:
        _plot_free_plane(res, axes[0])
    else:
        axes[0].set_axis_off()
        axes[0].text(0.5, 0.5, _wrap(res.message, fig, 9, 0.9 * width), ha="center",
                     va="center", fontsize=9, transform=axes[0].transAxes)
    _axes_title(axes[0], res.verdict, width)
    if has_sol:
        plot_matching(res.solutions[0], axes[1:])
    head = ("target " + ", ".join(str(t) for t in res.targets) + "; free " +
            ", ".join(str(f) for f in res.free))
    if has_sol:
        head += f"; {res.solutions[0].pairing}: {_free_text(res.solutions[0].free)}"
    fig.suptitle(_wrap(head, fig, 11), fontsize=11)
    fig.tight_layout()
    return fig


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
    from .errors import InputError
    if quantity not in SWEEP_QUANTITIES:
        raise InputError("quantity", quantity, "one of " + ", ".join(SWEEP_QUANTITIES))
    fig, ax, own = _figure_and_axes(ax, (6.4, 4.2))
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
    _axes_title(ax, f"sweep of {len(res)} points ({res.method}, tol {res.tol:g})", width)


def _sweep_map(res: Any, quantity: str, ax: Any, width: float) -> None:
    """A grid over two keys: the quantity as a map with a colour bar, the points that did
    not reach burn-out blank and crossed."""
    y, _, lab = _burnout_values(res, quantity)
    ok = res.ok
    n1, n2 = res.names
    c1 = np.asarray(res.coords[n1], dtype=float) * unit_of(n1)[1]
    c2 = np.asarray(res.coords[n2], dtype=float) * unit_of(n2)[1]
    Z = np.where(ok, y, np.nan).reshape(res.shape)  # [i along n1, j along n2]
    _colour_map(ax, c1, c2, Z, lab)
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
    _axes_title(ax, title, width)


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
        mean, std = _same_format(float(yy.mean()), float(yy.std(ddof=1)) if yy.size > 1 else 0.0)
        _axes_title(ax, f"{int(ok.sum())} of {len(res)} points: {_WORDS[quantity]} mean "
                        f"{mean} {unit}, std {std} {unit} (5 / 50 / 95 % dashed)", width)
    ax.set_xlabel(lab)
    ax.set_ylabel("points [-]")
