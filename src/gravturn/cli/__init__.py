"""The ``gravturn`` command line: a thin layer over the public API.

Exit codes (also printed by ``gravturn --help``)::

    0  success
    1  internal error (a bug: please report it; --debug shows the traceback)
    2  bad input: a case file, option or value that is not accepted (the message names it)
    3  the flight ended early: ground impact, non-finite value, step collapse, step budget
    4  two-point problem infeasible: the target is outside the achievable range
    5  two-point problem not converged: a root was bracketed but not solved
    6  two-point problem not found: the search found no solution and nothing proves there is
       none (a step budget that ended the flights, a k-parameter search that met no root)
"""

from __future__ import annotations

import argparse
import os
import sys
import traceback
import warnings
from pathlib import Path
from typing import Sequence

from .. import __version__
from ..errors import GravturnError, InputError
from ..model import MAX_STEPS, METHOD_NAMES

__all__ = ["main", "EXIT_OK", "EXIT_INTERNAL", "EXIT_INPUT", "EXIT_EARLY_END", "EXIT_INFEASIBLE",
           "EXIT_NOT_CONVERGED", "EXIT_NOT_FOUND"]

EXIT_OK = 0
EXIT_INTERNAL = 1
EXIT_INPUT = 2
EXIT_EARLY_END = 3
EXIT_INFEASIBLE = 4
EXIT_NOT_CONVERGED = 5
EXIT_NOT_FOUND = 6

EXIT_CODES_TEXT = """exit codes:
  0  success
  1  internal error (a bug; --debug shows the traceback)
  2  bad input (case file, option or value not accepted; the message names it)
  3  the flight ended early (ground impact, non-finite value, step collapse, step budget)
  4  two-point problem infeasible (the target is outside the achievable range)
  5  two-point problem not converged (a root was bracketed but not solved)
  6  two-point problem not found (no solution found; nothing proves there is none)
"""


class _Parser(argparse.ArgumentParser):
    """argparse that reports usage errors as one line and exit code 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.print_usage(sys.stderr)
        sys.stderr.write(f"gravturn: error: {message}\n")
        raise SystemExit(EXIT_INPUT)


#: Allowed extensions of each kind of output (the path is used exactly as given).
PLOT_EXTENSIONS = (".png", ".pdf", ".svg")
CSV_EXTENSIONS = (".csv",)
OUT_EXTENSIONS = (".csv", ".json", ".nc")
HTML_EXTENSIONS = (".html", ".htm")



def _add_output_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--no-clobber", action="store_true",
                   help="refuse to replace an output file that exists (default: replace it)")


def _check_max_steps(args: argparse.Namespace) -> None:
    v = getattr(args, "max_steps", None)
    if v is not None and not 1 <= v <= MAX_STEPS:
        raise InputError("--max-steps", v, f"an integer, 1 <= max_steps <= {MAX_STEPS:.0e}")


def _same(a: str, b: str) -> bool:
    """Whether two paths name one file (the same inode, or the same resolved path)."""
    try:
        if os.path.exists(a) and os.path.exists(b):
            return os.path.samefile(a, b)
    except OSError:
        pass
    return os.path.realpath(a) == os.path.realpath(b)


def _inside(path: str, directory: str) -> bool:
    d = os.path.realpath(directory)
    return os.path.commonpath([os.path.realpath(path), d]) == d


def _check_outputs(args: argparse.Namespace, outputs: Sequence[tuple[str, str | None, tuple]],
                   resume: str | None = None) -> None:
    """Refuse, before the run, every output path that could not be written as asked.

    ``outputs`` are (option, path or None, allowed extensions).  A path is used exactly as given:
    it must end in an allowed extension, name no directory, lie in an existing writable
    directory, be no input of the run (the case file), no other output and not inside the
    ``--resume`` directory; with ``--no-clobber`` it must not exist.
    """
    case = getattr(args, "case", None)
    seen: list[tuple[str, str]] = []
    if resume is not None:
        if not resume.strip():
            raise InputError("--resume", resume, "a directory path")
        if os.path.exists(resume) and not os.path.isdir(resume):
            raise InputError("--resume", resume, "a directory (this path is a file)")
        if case and _same(resume, case):
            raise InputError("--resume", resume, "a directory other than the case file")
        top = os.path.abspath(resume)
        while not os.path.exists(top):  # the nearest existing ancestor is made writable
            top = os.path.dirname(top)
        if not os.path.isdir(top) or not os.access(top, os.W_OK | os.X_OK):
            raise InputError("--resume", resume, "a writable directory",
                             f"{top} is not a writable directory")
    for opt, path, allowed in outputs:
        if path is None:
            continue
        if not path.strip():
            raise InputError(opt, path, "a file path")
        if path.endswith(os.sep) or os.path.isdir(path):
            raise InputError(opt, path, "a file path, not a directory")
        ext = os.path.splitext(path)[1].lower()
        if ext not in allowed:
            raise InputError(opt, path, "a path ending in " + ", ".join(allowed),
                             "the path is used as given, no extension is added")
        parent = os.path.dirname(os.path.abspath(path))
        if not os.path.isdir(parent):
            raise InputError(opt, path, "a path in an existing directory",
                             f"no directory {parent}")
        if not os.access(parent, os.W_OK | os.X_OK):
            raise InputError(opt, path, "a path in a writable directory",
                             f"{parent} is not writable")
        if os.path.exists(path) and not os.access(path, os.W_OK):
            raise InputError(opt, path, "a writable file", "the file is read-only")
        if case and _same(path, case):
            raise InputError(opt, path, "a path other than the case file (an input of the run)")
        if resume is not None and _inside(path, resume):
            raise InputError(opt, path, "a path outside the --resume directory")
        for other_opt, other in seen:
            if _same(path, other):
                raise InputError(opt, path, f"a path other than that of {other_opt} "
                                 "(two outputs, two files)")
        if getattr(args, "no_clobber", False) and os.path.lexists(path):
            raise InputError(opt, path, "a path that does not exist yet (--no-clobber)")
        _try_write(opt, path, parent)
        seen.append((opt, path))


def _try_write(opt: str, path: str, parent: str) -> None:
    """Create and remove a file beside ``path``: os.access says yes to root everywhere, and a
    file system can refuse files anyway (/sys, /proc, read-only mounts); find it out before
    the run, not after."""
    import tempfile
    try:
        fd, tmp = tempfile.mkstemp(dir=parent, prefix=".gravturn-", suffix=".probe")
        os.close(fd)
        os.unlink(tmp)
    except OSError as e:
        raise InputError(opt, path, "a path in a directory where files can be written",
                         e.strerror or str(e)) from None


def _wrote(path: str, what: str = "") -> None:
    print(f"gravturn: wrote {path}{what}", file=sys.stderr)


def _add_event_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--event", dest="events", action="append", default=[],
                   metavar="KIND=VALUE[:DIR][:terminal]",
                   help="locate an event (repeatable): apogee, altitude=M, vertical_speed=M/S, "
                        "path_angle=DEG; DIR rising, falling or both (default); terminal ends "
                        "the flight there, e.g. --event altitude=1e4:rising:terminal")


_EVENT_SPEC = "KIND=VALUE[:DIRECTION][:terminal], e.g. altitude=1e4:rising:terminal or apogee"


def parse_event(spec: str):
    """An ``--event`` value as a :class:`gravturn.Event`: ``KIND=VALUE``, then optionally
    ``:DIRECTION`` (rising, falling, both) and ``:terminal``; ``apogee`` needs no value."""
    from ..events import KINDS, Event
    head, *mods = spec.split(":")
    kind, eq, raw = (part.strip() for part in head.partition("="))
    if kind not in KINDS:
        raise InputError("--event", spec, _EVENT_SPEC + "; KIND one of " + ", ".join(KINDS))
    if not eq and kind != "apogee":
        raise InputError("--event", spec, _EVENT_SPEC, f"{kind} needs a value")
    kw: dict = {"kind": kind}
    if eq:
        try:
            kw["value"] = float(raw)
        except ValueError:
            raise InputError("--event", spec, _EVENT_SPEC, f"{raw!r} is not a number") from None
    for m in (m.strip() for m in mods):
        if m == "terminal" and "terminal" not in kw:
            kw["terminal"] = True
        elif m in ("rising", "falling", "both") and "direction" not in kw \
                and "terminal" not in kw:
            kw["direction"] = m
        else:
            raise InputError("--event", spec, _EVENT_SPEC, f"{m!r} is not expected there")
    try:
        return Event(**kw)
    except InputError as e:
        raise InputError("--event", spec, e.allowed, f"{e.field}: {e.reason}" if e.reason
                         else e.field) from None


def _with_events(args: argparse.Namespace, case):
    """``case`` with the ``--event`` events added to its own (so that the saved case holds
    them: a rerun flies them again)."""
    if not args.events:
        return case
    return case.replace(events=case.events + tuple(parse_event(s) for s in args.events))


def _add_case_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("case", nargs="?", metavar="CASE", help="TOML case file")
    p.add_argument("--preset", metavar="NAME", help="built-in case: paper, paper-regular")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="SECTION.KEY=VALUE",
                   help="override a case value (repeatable), e.g. --set vehicle.cd=0.2")
    p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                   help="show tracebacks of errors")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="gravturn",
                     description="Rocket gravity-turn trajectories by analytic power-series methods.",
                     epilog=EXIT_CODES_TEXT, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"gravturn {__version__}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks of errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    sim = sub.add_parser("simulate", help="trajectory from launch to burn-out",
                         description="Integrate one case from launch to burn-out and report the "
                                     "burn-out state.", epilog=EXIT_CODES_TEXT,
                         formatter_class=argparse.RawDescriptionHelpFormatter)
    _add_case_args(sim)
    sim.add_argument("--method", default="III", choices=METHOD_NAMES,
                     help="series method (III: Taylor in t; I: in tau; II: in mu) or the "
                          "numerical reference (default III)")
    sim.add_argument("--tol", type=float, default=1e-12, help="tolerance (default 1e-12)")
    sim.add_argument("--max-steps", type=int, default=100_000, help="step budget (default 100000)")
    sim.add_argument("--t-end", type=float, default=None, metavar="T",
                     help="engine cut-off time before burn-out, s")
    sim.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    sim.add_argument("--csv", metavar="PATH", help="write the time history as CSV (.csv)")
    sim.add_argument("--plot", metavar="PATH", help="save z(x) and the time histories in one "
                     "figure (.png, .pdf or .svg; needs matplotlib)")
    _add_event_args(sim)
    _add_output_args(sim)

    prp = sub.add_parser("propagate", help="trajectory from any state, forward or backward",
                         description="Fly the case's stages from the state x,z,u,w at --t0 to "
                                     "--t-end, forward or backward.", epilog=EXIT_CODES_TEXT,
                         formatter_class=argparse.RawDescriptionHelpFormatter)
    _add_case_args(prp)
    prp.add_argument("--t0", type=float, required=True, metavar="T",
                     help="time of the start state, s (within the flight plan)")
    prp.add_argument("--state", required=True, metavar="X,Z,U,W",
                     help="start state: x, z (m), u, w (m/s), comma-separated (a negative "
                          "first value as --state=-1,...)")
    prp.add_argument("--t-end", type=float, required=True, metavar="T",
                     help="end time, s (before --t0: backward)")
    prp.add_argument("--method", default="III", choices=METHOD_NAMES,
                     help="series method or the numerical reference (default III)")
    prp.add_argument("--tol", type=float, default=1e-12, help="tolerance (default 1e-12)")
    prp.add_argument("--max-steps", type=int, default=100_000, help="step budget (default 100000)")
    prp.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    prp.add_argument("--csv", metavar="PATH", help="write the time history as CSV (.csv)")
    _add_event_args(prp)
    _add_output_args(prp)

    rep = sub.add_parser("report", help="one self-contained HTML page of a trajectory",
                         description="Fly the case to burn-out and write one self-contained HTML "
                                     "page: the case, the burn-out state, the ascent figures, "
                                     "the figures (embedded), the segment table, warnings and "
                                     "notes.  The page loads nothing from elsewhere.",
                         epilog=EXIT_CODES_TEXT,
                         formatter_class=argparse.RawDescriptionHelpFormatter)
    _add_case_args(rep)
    rep.add_argument("-o", "--output", required=True, metavar="PATH",
                     help="the page to write (.html)")
    rep.add_argument("--method", default="III", choices=METHOD_NAMES,
                     help="series method or the numerical reference (default III)")
    rep.add_argument("--tol", type=float, default=1e-12, help="tolerance (default 1e-12)")
    rep.add_argument("--max-steps", type=int, default=100_000, help="step budget (default 100000)")
    _add_event_args(rep)
    _add_output_args(rep)

    pap = sub.add_parser("paper", help="the paper's Tables 1-3 and errata, from its formulas",
                         description="Reproduce Tables 1-3 of the paper from its own formulas "
                                     "(gamma0 = pi/4, simplified (75), I3 = J3 = u1/v*), with the "
                                     "corrected values beside them, and list the errata with the "
                                     "numbers that show each.", epilog=EXIT_CODES_TEXT,
                         formatter_class=argparse.RawDescriptionHelpFormatter)
    pap.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    pap.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                     help="show tracebacks of errors")

    cmp_ = sub.add_parser("compare", help="every method vs the numerical reference",
                          description="Run methods I, II, III and the DOP853 reference on one case; "
                                      "report errors, steps, orders and times, and the error of "
                                      "each method's global series vs time and order N.",
                          epilog=EXIT_CODES_TEXT, formatter_class=argparse.RawDescriptionHelpFormatter)
    _add_case_args(cmp_)
    cmp_.add_argument("--tol", type=float, default=1e-12, help="tolerance (default 1e-12)")
    cmp_.add_argument("--orders", default="5,10,20,40", metavar="N,N,...",
                      help="truncation orders of the global series (default 5,10,20,40)")
    cmp_.add_argument("--times", type=int, default=12, metavar="K",
                      help="evenly spaced times over the flight (plus some near the radius)")
    cmp_.add_argument("--max-steps", type=int, default=100_000,
                      help="step budget of each flight (default 100000)")
    cmp_.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    cmp_.add_argument("--plot", metavar="PATH", help="save the error-vs-time figure (.png, "
                      ".pdf or .svg; needs matplotlib)")
    _add_output_args(cmp_)

    sol = sub.add_parser("solve", help="two-point problem: reach a burn-out condition",
                         description="From the case's launch, reach the target burn-out "
                                     "condition(s) by varying the free parameter(s): feasibility, "
                                     "every solution with its trajectory, the envelope and a "
                                     "physical bound.", epilog=EXIT_CODES_TEXT,
                         formatter_class=argparse.RawDescriptionHelpFormatter)
    _add_case_args(sol)
    sol.add_argument("--target", action="append", required=True, metavar="QUANTITY=VALUE",
                     help="burn-out condition: x1, z1 (m), u1, w1, v1 (m/s), gamma1 (deg); repeatable")
    sol.add_argument("--free", action="append", required=True, metavar="NAME[=LO:HI]",
                     help="free parameter: cutoff, launch_angle, kick_deg, alpha_deg, eps_deg "
                          "(one per target)")
    sol.add_argument("--pair", default="III+II", help="ascending+descending methods: I+II, II+I, "
                     "III+II, II+III, I+III, III+I (default III+II)")
    sol.add_argument("--tol", type=float, default=1e-12, help="series tolerance (default 1e-12)")
    sol.add_argument("--points", type=int, default=201, help="envelope scan points (default 201)")
    sol.add_argument("--t2", type=float, default=0.5, metavar="FRAC",
                     help="matching time as a fraction of the last powered arc (default 0.5)")
    sol.add_argument("--recipe", choices=["paper", "series"],
                     help="also print the paper's low-order recipe with these choices")
    sol.add_argument("--order", type=int, default=1, help="recipe polynomial degree N (default 1)")
    sol.add_argument("--max-steps", type=int, default=100_000,
                     help="step budget of each flight (default 100000)")
    sol.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    sol.add_argument("--plot", metavar="PATH", help="save the envelope and the matched series "
                     "(.png, .pdf or .svg)")
    _add_output_args(sol)

    env = sub.add_parser("envelope", help="range of a burn-out quantity over a free parameter",
                         description="Scan a free parameter and refine the extremes of a burn-out "
                                     "quantity (the performance envelope); with two --free, a "
                                     "grid over both, its interior extremes refined.",
                         epilog=EXIT_CODES_TEXT,
                         formatter_class=argparse.RawDescriptionHelpFormatter)
    _add_case_args(env)
    env.add_argument("--free", action="append", required=True, metavar="NAME[=LO:HI]",
                     help="free parameter: cutoff, launch_angle, kick_deg, alpha_deg, eps_deg; "
                          "once or twice (a grid over two)")
    env.add_argument("--quantity", required=True, help="x1, z1, u1, w1, v1 or gamma1")
    env.add_argument("--points", type=int, default=None,
                     help="scan points (default 201), or with two --free grid points per "
                          "axis (default 21)")
    env.add_argument("--method", default="III", choices=METHOD_NAMES,
                     help="method of the scan (default III)")
    env.add_argument("--tol", type=float, default=1e-12, help="tolerance (default 1e-12)")
    env.add_argument("--max-steps", type=int, default=100_000,
                     help="step budget of each flight (default 100000)")
    env.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    env.add_argument("--plot", metavar="PATH", help="save the envelope figure, a map with two "
                     "--free (.png, .pdf or .svg)")
    _add_output_args(env)

    swp = sub.add_parser("sweep", help="many trajectories: a grid, zipped values or Monte Carlo",
                         description="Run the case to burn-out over a grid (or zipped lists) of "
                                     "values, or over sampled dispersions (Monte Carlo), on all "
                                     "cores or a Dask cluster; write every point as CSV, JSON or "
                                     "netCDF and print the statistics of the end state.",
                         epilog=EXIT_CODES_TEXT + "\nA sweep exits 0 when at least one point "
                         "reached burn-out and 3 when none did; the status of each point is in "
                         "the output.\n",
                         formatter_class=argparse.RawDescriptionHelpFormatter)
    _add_case_args(swp)
    swp.add_argument("--param", action="append", default=[], metavar="KEY=SPEC",
                     help="swept key and values: LO:HI:N (N values, ends included), a,b,c or one "
                          "value; KEY as for --set, e.g. launch.gamma_deg=70:89:20 (repeatable)")
    swp.add_argument("--zip", action="store_true",
                     help="zip the --param lists (equal lengths) instead of the full grid")
    swp.add_argument("--samples", type=int, metavar="N", help="Monte Carlo: number of samples")
    swp.add_argument("--seed", type=int, default=0, metavar="S",
                     help="Monte Carlo: random seed (default 0)")
    swp.add_argument("--disperse", action="append", default=[], metavar="KEY=DIST",
                     help="Monte Carlo dispersion: normal:SIGMA (about the nominal), "
                          "normal:MEAN:SIGMA or uniform:LOW:HIGH (repeatable)")
    swp.add_argument("--method", default="III", choices=METHOD_NAMES,
                     help="method (default III)")
    swp.add_argument("--tol", type=float, default=1e-12, help="tolerance (default 1e-12)")
    swp.add_argument("--max-steps", type=int, default=100_000, help="step budget per trajectory")
    swp.add_argument("--out", metavar="PATH", help="write every point: .csv, .json or .nc "
                     "(netCDF, needs the netcdf extra)")
    swp.add_argument("--workers", type=int, default=None, metavar="N",
                     help="threads (default: all CPUs)")
    swp.add_argument("--chunk-size", type=int, default=None, metavar="N",
                     help="points per chunk (default: automatic)")
    swp.add_argument("--resume", metavar="DIR", help="write finished chunks to DIR and skip the "
                     "chunks already there (a killed sweep resumes)")
    swp.add_argument("--scheduler", metavar="ADDRESS",
                     help="run on this Dask scheduler (tcp://host:8786; needs the dask extra)")
    swp.add_argument("--invalid", choices=["raise", "mark"], default=None,
                     help="a point the validation rejects: stop with exit 2 (raise; default for "
                          "grids) or mark it invalid_input and go on (mark; default for Monte "
                          "Carlo)")
    swp.add_argument("--plot", metavar="PATH", help="save the end-state quantity against the "
                     "swept value (one key), a map (two keys) or a histogram (Monte Carlo); "
                     ".png, .pdf or .svg")
    swp.add_argument("--quantity", default="z", metavar="Q",
                     choices=["z", "x", "u", "w", "speed", "gamma_deg", "t", "mass"],
                     help="the quantity --plot draws: z (default), x, u, w, speed, gamma_deg, "
                          "t or mass")
    _add_output_args(swp)
    swp.add_argument("--json", action="store_true",
                     help="print the summary as one JSON object (no progress bar)")
    swp.add_argument("--no-progress", action="store_true", help="no progress bar")
    return parser


def _load(args: argparse.Namespace):
    from ..caseio import load_case, preset
    if args.case and args.preset:
        raise InputError("CASE/--preset", f"{args.case} and --preset {args.preset}",
                         "a case file or --preset NAME, not both")
    if args.preset:
        return preset(args.preset, args.overrides)
    if not args.case:
        raise InputError("CASE", None, "a TOML case file or --preset NAME")
    return load_case(args.case, args.overrides)


def _save(plots, fig, path: str) -> None:
    try:
        plots.save(fig, path)
    except OSError as e:
        raise InputError("--plot", path, "a writable file path", e.strerror) from None
    finally:
        plots.close(fig)
    _wrote(path)


def _write_text(opt: str, path: str, text: str, what: str = "") -> None:
    try:
        Path(path).write_text(text, encoding="utf-8")
    except OSError as e:
        raise InputError(opt, path, "a writable file path", e.strerror) from None
    _wrote(path, what)


def _cmd_simulate(args: argparse.Namespace) -> int:
    from ..report import simulate_report, to_json, trajectory_csv
    from ..simulate import simulate

    _check_max_steps(args)
    _check_outputs(args, [("--csv", args.csv, CSV_EXTENSIONS),
                          ("--plot", args.plot, PLOT_EXTENSIONS)])
    for spec in args.events:  # (before the case is read: every bad option refused up front)
        parse_event(spec)
    case = _with_events(args, _load(args))
    traj = simulate(case, args.method, tol=args.tol, max_steps=args.max_steps, t_end=args.t_end)
    if args.csv is not None:  # the ascent figures and notes as '# ' lines above the header
        _write_text("--csv", args.csv, trajectory_csv(traj, comments=True))
    if args.plot is not None:
        from .. import plots
        _save(plots, plots.plot_simulation(traj), args.plot)
    if args.json:
        from ..results import document
        print(to_json(document("gravturn.simulate", case, {
            "method": args.method, "tol": args.tol, "max_steps": args.max_steps,
            "t_end": args.t_end}, traj.to_dict())))
    else:
        from ..richreport import emit, simulate_tables
        emit(lambda: simulate_report(traj), lambda: simulate_tables(traj))
    for w in traj.warnings:
        print(f"gravturn: warning: {w}", file=sys.stderr)
    return EXIT_OK if traj.status.reached_end else EXIT_EARLY_END


#: Option names of the arguments of gravturn.propagate, for its messages.
_PROPAGATE_OPTIONS = {"t0": "--t0", "t_end": "--t-end", "state": "--state", "tol": "--tol",
                      "max_steps": "--max-steps"}


def _parse_state(text: str) -> tuple[float, ...]:
    allowed = "four comma-separated numbers x,z,u,w (m, m, m/s, m/s), e.g. 0,0,8.7,49.2"
    try:
        vals = tuple(float(v) for v in text.split(","))
    except ValueError:
        raise InputError("--state", text, allowed) from None
    if len(vals) != 4:
        raise InputError("--state", text, allowed, f"{len(vals)} numbers given")
    return vals


def _cmd_propagate(args: argparse.Namespace) -> int:
    from ..report import to_json, trajectory_csv
    from ..simulate import propagate

    _check_max_steps(args)
    _check_outputs(args, [("--csv", args.csv, CSV_EXTENSIONS)])
    state = _parse_state(args.state)
    for spec in args.events:
        parse_event(spec)
    case = _with_events(args, _load(args))
    try:
        traj = propagate(case, args.t0, state, args.t_end, args.method, tol=args.tol,
                         max_steps=args.max_steps)
    except InputError as e:
        head = e.field.split(".", 1)[0].split("/", 1)[0]
        if head not in _PROPAGATE_OPTIONS:
            raise
        raise InputError(_PROPAGATE_OPTIONS[head] + e.field[len(head):], e.value, e.allowed,
                         e.reason) from None
    if args.csv is not None:
        _write_text("--csv", args.csv, trajectory_csv(traj))
    if args.json:
        from ..results import document
        print(to_json(document("gravturn.propagate", case, {
            "t0": args.t0, "state": list(state), "t_end": args.t_end, "method": args.method,
            "tol": args.tol, "max_steps": args.max_steps}, traj.to_dict())))
    else:
        from ..report import propagate_report
        print(propagate_report(traj))
    for w in traj.warnings:
        print(f"gravturn: warning: {w}", file=sys.stderr)
    return EXIT_OK if traj.status.reached_end else EXIT_EARLY_END


def _cmd_report(args: argparse.Namespace) -> int:
    from ..htmlreport import report_html
    from ..simulate import simulate

    _check_max_steps(args)
    _check_outputs(args, [("--output", args.output, HTML_EXTENSIONS)])
    for spec in args.events:
        parse_event(spec)
    case = _with_events(args, _load(args))
    traj = simulate(case, args.method, tol=args.tol, max_steps=args.max_steps)
    _write_text("--output", args.output, report_html(traj))
    for w in traj.warnings:
        print(f"gravturn: warning: {w}", file=sys.stderr)
    return EXIT_OK if traj.status.reached_end else EXIT_EARLY_END


def _cmd_paper(args: argparse.Namespace) -> int:
    from .. import paper
    from ..report import paper_report, to_json
    d = paper.reproduce()
    if args.json:
        print(to_json(d))
    else:
        from ..richreport import emit, paper_tables
        emit(lambda: paper_report(d), lambda: paper_tables(d))
    return EXIT_OK


def _cmd_compare(args: argparse.Namespace) -> int:
    from ..compare import compare
    from ..report import to_json
    try:
        orders = tuple(int(v) for v in args.orders.split(","))
    except ValueError:
        raise InputError("--orders", args.orders, "comma-separated integers, e.g. 5,10,20") from None
    _check_max_steps(args)
    _check_outputs(args, [("--plot", args.plot, PLOT_EXTENSIONS)])
    case = _load(args)
    res = compare(case, tol=args.tol, orders=orders, n_times=args.times, max_steps=args.max_steps)
    if args.plot is not None:
        from .. import plots
        _save(plots, plots.plot_convergence(res), args.plot)
    if args.json:
        from ..results import document
        print(to_json(document("gravturn.compare", case, {
            "tol": args.tol, "orders": list(orders), "n_times": args.times,
            "max_steps": args.max_steps}, res.to_dict())))
    else:
        from ..richreport import compare_tables, emit
        emit(res.report, lambda: compare_tables(res))
    for w in res.warnings:
        print(f"gravturn: warning: {w}", file=sys.stderr)
    return EXIT_OK


def _cmd_solve(args: argparse.Namespace) -> int:
    from .. import tpbvp
    from ..report import solve_report, to_json
    from ..tpbvp.solver import TPBVPStatus
    _check_max_steps(args)
    _check_outputs(args, [("--plot", args.plot, PLOT_EXTENSIONS)])
    case = _load(args)
    recipe = {"order": args.order, "choices": args.recipe} if args.recipe else None
    res = tpbvp.solve(case, args.target, args.free, pair=args.pair, tol=args.tol,
                      points=args.points, t2_frac=args.t2, recipe=recipe,
                      max_steps=args.max_steps)
    if args.plot is not None:
        from .. import plots
        _save(plots, plots.plot_solve(res), args.plot)
    if args.json:
        from ..results import document
        print(to_json(document("gravturn.solve", case, {
            "target": [f"{t.quantity}={t.value!r}" for t in res.targets],
            "free": [f"{f.name}={f.lo!r}:{f.hi!r}" for f in res.free], "pair": args.pair,
            "tol": args.tol, "points": args.points, "t2_frac": args.t2,
            "max_steps": args.max_steps, "recipe": recipe}, res.to_dict())))
    else:
        from ..richreport import emit, solve_tables
        emit(lambda: solve_report(res), lambda: solve_tables(res))
    return {TPBVPStatus.SOLVED: EXIT_OK, TPBVPStatus.INFEASIBLE: EXIT_INFEASIBLE,
            TPBVPStatus.NOT_CONVERGED: EXIT_NOT_CONVERGED,
            TPBVPStatus.NOT_FOUND: EXIT_NOT_FOUND}[res.status]


def _envelope_status(env) -> str:
    """ok; incomplete (some flights ended by the computation: the range found is over the
    others only); not_found (all of them); no_admissible_trajectory (the physics)."""
    if env.unfinished:
        return "incomplete" if env.min is not None else "not_found"
    return "ok" if env.min is not None else "no_admissible_trajectory"


def _cmd_envelope(args: argparse.Namespace) -> int:
    from .. import tpbvp
    from ..report import envelope_report, to_json
    if len(args.free) > 2:
        raise InputError("--free", f"given {len(args.free)} times", "once or twice (an envelope "
                         "is over one free parameter, or a grid over two)")
    if len(args.free) == 2:
        return _cmd_envelope2(args)
    _check_max_steps(args)
    _check_outputs(args, [("--plot", args.plot, PLOT_EXTENSIONS)])
    case = _load(args)
    points = 201 if args.points is None else args.points
    env = tpbvp.envelope(case, args.free[0], args.quantity, method=args.method, tol=args.tol,
                         points=points, max_steps=args.max_steps)
    if args.plot is not None:
        from .. import plots
        _save(plots, plots.plot_envelope(env), args.plot)
    if args.json:
        d = env.to_dict(samples=True)
        d["bound"] = tpbvp.physical_bound(case, args.quantity, env.free)
        d["status"] = _envelope_status(env)
        d["envelope"] = {k: d[k] for k in ("min", "max", "argmin", "argmax")}
        from ..results import document
        f = env.free
        print(to_json(document("gravturn.envelope", case, {
            "free": f"{f.name}={f.lo!r}:{f.hi!r}", "quantity": args.quantity,
            "method": args.method, "tol": args.tol, "points": points,
            "max_steps": args.max_steps}, d)))
    else:
        from ..richreport import emit, envelope_tables
        bound = tpbvp.physical_bound(case, args.quantity, env.free)
        emit(lambda: envelope_report(env, bound), lambda: envelope_tables(env, bound))
    if env.unfinished:  # flights the computation ended: the range is not the envelope
        print(f"gravturn: error: {env.notes[0]}", file=sys.stderr)
        return EXIT_EARLY_END
    return EXIT_OK


def _cmd_envelope2(args: argparse.Namespace) -> int:
    """``gravturn envelope --free A --free B``: the grid over two free parameters."""
    from .. import tpbvp
    from ..report import to_json
    _check_max_steps(args)
    _check_outputs(args, [("--plot", args.plot, PLOT_EXTENSIONS)])
    case = _load(args)
    points = 21 if args.points is None else args.points
    env = tpbvp.envelope(case, list(args.free), args.quantity, method=args.method, tol=args.tol,
                         points=points, max_steps=args.max_steps)
    if args.plot is not None:
        from .. import plots
        _save(plots, plots.plot_envelope2(env), args.plot)
    if args.json:
        d = env.to_dict(samples=True)
        d["status"] = _envelope_status(env)
        d["envelope"] = {k: d[k] for k in ("min", "max", "argmin", "argmax")}
        from ..results import document
        print(to_json(document("gravturn.envelope", case, {
            "free": [f"{f.name}={f.lo!r}:{f.hi!r}" for f in env.free],
            "quantity": args.quantity, "method": args.method, "tol": args.tol,
            "points": points, "max_steps": args.max_steps}, d)))
    else:
        print(env.report())
    if env.unfinished:  # flights the computation ended: the map is not the envelope
        print(f"gravturn: error: {env.notes[0]}", file=sys.stderr)
        return EXIT_EARLY_END
    return EXIT_OK


def _cmd_sweep(args: argparse.Namespace) -> int:
    from .. import sweeps as sw
    from ..cli_values import parse_values
    from ..report import to_json
    _check_max_steps(args)
    _check_outputs(args, [("--out", args.out, OUT_EXTENSIONS),
                          ("--plot", args.plot, PLOT_EXTENSIONS)], resume=args.resume)
    if not 0 <= args.seed < 2**63:
        raise InputError("--seed", args.seed, "an integer, 0 <= seed < 2**63")
    if args.scheduler is not None and not args.scheduler.strip():
        raise InputError("--scheduler", args.scheduler,
                         "the address of a running Dask scheduler, e.g. tcp://127.0.0.1:8786")
    case = _load(args)
    params, specs = {}, {}
    for item in args.param:
        if "=" not in item:
            raise InputError("--param", item, "KEY=SPEC, e.g. launch.gamma_deg=70:89:20")
        k, spec = item.split("=", 1)
        k = k.strip()
        if k in params:
            raise InputError("--param", item, "each key once")
        params[k] = parse_values(spec, f"--param {k}")
        specs[k] = spec
    disp = {}
    for item in args.disperse:
        if "=" not in item:
            raise InputError("--disperse", item, "KEY=DIST, e.g. vehicle.thrust=normal:2000")
        k, spec = item.split("=", 1)
        if k.strip() in disp:
            raise InputError("--disperse", item, "each key once")
        disp[k.strip()] = spec.strip()
    if args.samples is None and disp:
        raise InputError("--samples", None, "an integer >= 1 with --disperse (Monte Carlo)")
    if args.samples is not None and not disp:
        raise InputError("--disperse", None, "at least one KEY=DIST with --samples")
    if disp and params:
        raise InputError("--param/--disperse", "both given",
                         "either a sweep (--param) or a Monte Carlo run (--disperse), not both")
    if not disp and not params:
        raise InputError("--param", None, "at least one KEY=SPEC (or --disperse with --samples)")
    out = args.out
    ext = None if out is None else os.path.splitext(out)[1].lower()
    if out is not None:
        if ext == ".nc":
            try:
                import xarray  # noqa: F401
            except ImportError:
                raise InputError("--out", out, "a .csv or .json path, or install the netcdf "
                                 "extra (pip install 'gravturn[netcdf]') for .nc") from None
    client = None
    if args.scheduler:
        try:
            from distributed import Client
        except ImportError:
            raise InputError("--scheduler", args.scheduler,
                             "install the dask extra (pip install 'gravturn[dask]')") from None
        try:
            client = Client(args.scheduler, timeout=10)
        except (OSError, TimeoutError, ValueError) as e:
            raise InputError("--scheduler", args.scheduler, "the address of a running Dask "
                             "scheduler, e.g. tcp://127.0.0.1:8786", str(e)) from None
    progress = False if (args.json or args.no_progress) else None
    kw = dict(tol=args.tol, method=args.method, max_steps=args.max_steps, workers=args.workers,
              chunk_size=args.chunk_size, progress=progress, client=client,
              resume_dir=args.resume)
    invalid = args.invalid or ("mark" if disp else "raise")
    try:
        if disp:
            res = sw.monte_carlo(case, disp, samples=args.samples, seed=args.seed,
                                 invalid=invalid, **kw)
        else:
            res = sw.sweep(case, params, grid=not args.zip, invalid=invalid, **kw)
    finally:
        if client is not None:
            client.close()
    if out is not None:
        try:
            if ext == ".csv":
                res.to_csv(out)
            elif ext == ".json":
                res.to_json(out)
            else:
                res.to_netcdf(out)
        except OSError as e:
            raise InputError("--out", out, "a writable file path", e.strerror) from None
        _wrote(out, f" ({len(res)} points)")
    if args.plot is not None:
        from .. import plots
        _save(plots, plots.plot_sweep(res, quantity=args.quantity), args.plot)
    if args.json:
        from ..results import document
        d = res.summary()
        d.update(method=res.method, tol=res.tol, names=list(res.names), timing=res.timing,
                 seed=res.seed, dispersions=res.dispersions, out=out)
        print(to_json(document("gravturn.sweep", case, {
            "method": args.method, "tol": args.tol, "max_steps": args.max_steps,
            "invalid": invalid, "param": specs or None, "grid": not args.zip,
            "disperse": disp or None, "samples": args.samples,
            "seed": args.seed if disp else None}, d)))
    else:
        from ..richreport import emit, sweep_tables
        emit(res.report, lambda: sweep_tables(res))
    if len(res) and not res.ok.any():
        counts = ", ".join(f"{k} {v}" for k, v in res.counts().items())
        print(f"gravturn: error: no point of the sweep succeeded: {counts}", file=sys.stderr)
        return EXIT_EARLY_END
    return EXIT_OK


_COMMANDS = {"sweep": _cmd_sweep, "simulate": _cmd_simulate, "propagate": _cmd_propagate,
             "report": _cmd_report,
             "paper": _cmd_paper, "compare": _cmd_compare,
             "solve": _cmd_solve, "envelope": _cmd_envelope}


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``gravturn`` console script; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not args.command:
        parser.print_help()
        return EXIT_INPUT
    shown = warnings.showwarning
    warnings.showwarning = _warning_line  # one line each, no source line of gravturn's
    try:
        return _COMMANDS[args.command](args)
    except InputError as e:
        if args.debug:
            traceback.print_exc()
        print(f"gravturn: error: {e}", file=sys.stderr)
        return EXIT_INPUT
    except GravturnError as e:
        if args.debug:
            traceback.print_exc()
        print(f"gravturn: error: {e}", file=sys.stderr)
        return EXIT_EARLY_END
    except KeyboardInterrupt:
        print("gravturn: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into a reader that stopped (e.g. head)
        try:
            sys.stdout = open(os.devnull, "w")
        except OSError:
            pass
        return EXIT_OK
    except Exception as e:  # noqa: BLE001 - the last line of defence: one line, exit 1
        if args.debug:
            traceback.print_exc()
        print(f"gravturn: internal error: {type(e).__name__}: {e} (run with --debug for the "
              f"traceback)", file=sys.stderr)
        return EXIT_INTERNAL
    finally:
        warnings.showwarning = shown


def _warning_line(message, category, filename, lineno, file=None, line=None) -> None:
    """Python warnings as the CLI's other messages: one line, no file name or source line."""
    text = " ".join(str(message).split())
    print(f"gravturn: warning: {text}", file=file if file is not None else sys.stderr)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
