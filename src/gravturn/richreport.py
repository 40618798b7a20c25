"""Rich terminal tables of the reports (the ``rich`` extra).

The CLI prints these when standard output is a terminal and rich is installed, and the plain
text of :mod:`gravturn.report` otherwise (pipes, files, ``--json`` prints JSON).  Each function
returns a list of rich renderables with the same numbers as the plain report.
"""

from __future__ import annotations

import functools
import sys
from typing import Any, Callable

__all__ = ["simulate_tables", "sweep_tables", "solve_tables", "envelope_tables", "emit",
           "use_rich"]


def use_rich(stream: Any = None) -> bool:
    """True when ``stream`` (stdout by default) is a terminal and rich is importable."""
    stream = sys.stdout if stream is None else stream
    try:
        if not stream.isatty():
            return False
        import rich  # noqa: F401
    except (ImportError, AttributeError, ValueError):
        return False
    return True


def emit(plain: Callable[[], str], tables: Callable[[], list]) -> None:
    """Print the rich tables on a terminal, else the plain text."""
    if use_rich():
        from rich.console import Console
        console = Console()
        for r in tables():
            console.print(r)
    else:
        print(plain())


@functools.cache
def _literal_table_class():
    """A rich Table subclass whose headers and cells are literal text (units like "[m]" are not
    markup); made once, on first use (rich is an optional extra)."""
    from rich.markup import escape
    from rich.table import Table

    class LiteralTable(Table):
        def add_column(self, header="", *a, **k):  # noqa: D102
            return super().add_column(escape(str(header)), *a, **k)

        def add_row(self, *cells, **k):  # noqa: D102
            return super().add_row(*(escape(str(c)) for c in cells), **k)
    return LiteralTable


def _table(**kw):
    return _literal_table_class()(**kw)


def _state_table(title: str, s: Any):
    t = _table(title=title, title_justify="left", show_header=True, header_style="bold")
    t.add_column("quantity")
    t.add_column("symbol")
    t.add_column("value", justify="right")
    t.add_column("unit")
    for name, sym, v, unit, fmt in (
            ("time", "t", s.t, "s", ".6f"), ("downrange", "x", s.x, "m", ".3f"),
            ("altitude", "z", s.z, "m", ".3f"), ("horizontal velocity", "u", s.u, "m/s", ".6f"),
            ("vertical velocity", "w", s.w, "m/s", ".6f"), ("speed", "v", s.speed, "m/s", ".6f"),
            ("flight path angle", "gamma", s.gamma_deg, "deg", ".6f"),
            ("mass", "m", s.mass, "kg", ".3f")):
        t.add_row(name, sym, format(v, fmt), unit)
    return t


def simulate_tables(traj: Any) -> list:
    """Burn-out (or end) state, phases, events and the step table of a trajectory."""
    from rich.text import Text
    case = traj.case
    out: list = [Text(f"gravturn simulate: {case.name or 'case'} (method {traj.method}, "
                      f"tol {traj.tol:g})", style="bold")]
    la = case.launch
    g = "-" if la.gamma_deg is None else f"{la.gamma_deg:.6f} deg"
    from .report import LIFTOFF_MODES
    mode = LIFTOFF_MODES[la.mode]
    line = (f"launch: t0 = {la.t0:g} s, x0 = {la.x0:g} m, z0 = {la.z0:g} m, speed = "
            f"{la.speed:g} m/s, gamma = {g}; {mode}")
    if "gamma_star_deg" in traj.info:
        line += f", gamma* = {traj.info['gamma_star_deg']:.6f} deg"
    out.append(Text(line))
    if traj.burnout is not None:
        out.append(_state_table("Burn-out", traj.burnout))
        if traj.end.t != traj.burnout.t:
            out.append(_state_table("End of flight (after the final coast)", traj.end))
    else:
        out.append(Text(f"End of flight: {traj.status.value}", style="bold red"))
        out.append(_state_table("End state", traj.end))
    out.append(Text(traj.message))
    if len(traj.phases) > 1:
        t = _table(title="Phases", title_justify="left", header_style="bold")
        for c in ("phase", "t_start [s]", "t_end [s]", "z_end [m]", "u_end [m/s]", "w_end [m/s]",
                  "steps"):
            t.add_column(c, justify="left" if c == "phase" else "right")
        for ph in traj.phases:
            e = ph.end
            t.add_row(ph.name, f"{ph.start.t:.6f}", f"{e.t:.6f}", f"{e.z:.3f}", f"{e.u:.6f}",
                      f"{e.w:.6f}", str(ph.steps))
        out.append(t)
    if traj.events:
        t = _table(title="Events", title_justify="left", header_style="bold")
        for c in ("event", "t [s]", "x [m]", "z [m]", "gamma [deg]", "terminal"):
            t.add_column(c, justify="left" if c == "event" else "right")
        for e in traj.events:
            st = e.state
            t.add_row(e.name, f"{e.t:.6f}", f"{st.x:.3f}", f"{st.z:.3f}", f"{st.gamma_deg:.4f}",
                      "yes" if e.terminal else "")
        out.append(t)
    est = "-" if traj.error_estimate is None else f"{traj.error_estimate:.2e}"
    out.append(Text(f"steps {traj.n_steps}, order {traj.order}, error estimate {est}"))
    for w in traj.warnings:
        out.append(Text(f"warning: {w}", style="yellow"))
    return out


def sweep_tables(res: Any) -> list:
    """Counts by status and the statistics of the end state of a sweep."""
    from rich.text import Text
    s = res.summary()
    head = f"sweep of {len(res)} points over {', '.join(res.names)} ({res.method}, tol {res.tol:g})"
    if res.timing.get("seconds"):
        head += (f": {res.timing['seconds']:.3g} s, "
                 f"{res.timing['points_per_second']:.4g} points/s")
    out: list = [Text(head, style="bold")]
    c = _table(title="Status", title_justify="left", header_style="bold")
    c.add_column("status")
    c.add_column("points", justify="right")
    for k, v in s["counts"].items():
        c.add_row(k, str(v))
    out.append(c)
    if s["stats"]:
        t = _table(title="Burn-out statistics", title_justify="left", header_style="bold")
        t.add_column("")
        for k, st in s["stats"].items():
            t.add_column(f"{k.replace('_deg', '')} [{st['unit']}]", justify="right", no_wrap=True)
        for q in ("mean", "std", "min", "p5", "p50", "p95", "max"):
            t.add_row(q, *(f"{st[q]:.6g}" for st in s["stats"].values()))
        out.append(t)
    for i, msg in list(sorted(res.messages.items()))[:5]:
        out.append(Text(f"point {i}: {msg}"))
    return out


def envelope_tables(env: Any, bound: dict | None = None) -> list:
    """The envelope's extremes (and the physical bound)."""
    from .tpbvp.problem import QUANTITIES
    u = QUANTITIES[env.quantity]
    f = env.free
    t = _table(title=f"Envelope of {env.quantity} over {f} ({env.p.size} points, "
                    f"{env.admissible} admissible)", title_justify="left", header_style="bold")
    t.add_column("")
    t.add_column(f"{env.quantity} [{u}]", justify="right")
    t.add_column(f"{f.name} [{f.unit}]", justify="right")
    if env.min is not None:
        t.add_row("min", f"{env.min:.10g}", f"{env.argmin:.10g}")
        t.add_row("max", f"{env.max:.10g}", f"{env.argmax:.10g}")
    out: list = [t]
    from rich.text import Text
    if env.min is None:
        out.append(Text("no admissible trajectory", style="bold red"))
    if bound is not None:
        lim = bound.get("max_abs", bound.get("max_abs_change"))
        out.append(Text(f"physical bound: {lim:.6g} {u} ({bound['formula']})"))
    for n in env.notes:
        out.append(Text(f"note: {n}"))
    return out


def solve_tables(res: Any) -> list:
    """The TPBVP verdict first, then one row per solution, then the envelope."""
    from rich.text import Text
    style = "bold green" if res.status.name == "SOLVED" else "bold red"
    out: list = [Text(res.verdict, style=style),
                 Text("targets: " + ", ".join(str(t) for t in res.targets) + "; free: " +
                      ", ".join(str(f) for f in res.free) + f"; pairing {res.pairing}")]
    if res.solutions:
        t = _table(title="Solutions", title_justify="left", header_style="bold")
        for c in ("#", "free", "t1 [s]", "x1 [m]", "z1 [m]", "u1 [m/s]", "w1 [m/s]",
                  "gamma1 [deg]", "t2 [s]", "Newton", "residual", "shooting (DOP853)"):
            t.add_column(c, justify="left" if c in ("free", "shooting (DOP853)") else "right")
        for k, s in enumerate(res.solutions, 1):
            b = s.burnout
            ref = ", ".join(f"{n} = {v:.12g}" for n, v in (s.reference_free or {}).items())
            t.add_row(str(k), ", ".join(f"{n} = {v:.12g}" for n, v in s.free.items()),
                      f"{b.t:.6f}", f"{b.x:.3f}", f"{b.z:.3f}", f"{b.u:.6f}", f"{b.w:.6f}",
                      f"{b.gamma_deg:.6f}", f"{s.t2:.6f}", str(s.iterations),
                      f"{s.matching_residual:.1e}", ref or "-")
        out.append(t)
    for f_ in res.failures:
        out.append(Text(f"unsolved bracket: {f_}", style="yellow"))
    if res.envelope is not None:
        out.extend(envelope_tables(res.envelope, res.bound))
    for n in res.notes:
        if res.envelope is None or n not in res.envelope.notes:
            out.append(Text(f"note: {n}"))
    if res.recipe is not None:
        out.append(Text(f"the paper's recipe {res.recipe.equations}: {res.recipe.verdict}"))
    return out
