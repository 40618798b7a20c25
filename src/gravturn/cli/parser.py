"""The argument parser of the ``gravturn`` command: one small function per subcommand, and one
helper for each option (or group of options) that several subcommands share."""

from __future__ import annotations

import argparse
import sys

from .. import __version__
from ..model import METHOD_NAMES
from ..presets import PRESETS
from .exits import EXIT_CODES_TEXT, EXIT_INPUT

__all__ = ["Parser", "build_parser"]

_RAW = argparse.RawDescriptionHelpFormatter


#: Each subcommand's line in ``gravturn --help``, its description and what its help adds after
#: the exit codes.
_ABOUT = {
    "simulate": (
        "trajectory from launch to burn-out",
        "Integrate one case from launch to burn-out and report the burn-out state.", ""),
    "propagate": (
        "trajectory from any state, forward or backward",
        "Fly the case's stages from the state x,z,u,w at --t0 to --t-end, forward or "
        "backward.", ""),
    "report": (
        "one self-contained HTML page of a trajectory",
        "Fly the case to burn-out and write one self-contained HTML page: the case, the "
        "burn-out state, the ascent figures, the figures (embedded), the segment table, "
        "warnings and notes.  The page loads nothing from elsewhere.", ""),
    "paper": (
        "the paper's Tables 1-3 and errata, from its formulas",
        "Reproduce Tables 1-3 of the paper from its own formulas (gamma0 = pi/4, "
        "simplified (75), I3 = J3 = u1/v*), with the corrected values beside them, and "
        "list the errata with the numbers that show each.", ""),
    "compare": (
        "every method vs the numerical reference",
        "Run methods I, II, III and the DOP853 reference on one case; report errors, "
        "steps, orders and times, and the error of each method's global series vs "
        "time and order N.  With --model: the case flown on the flat, the round and the "
        "round, rotating earth, and the burn-out differences.", ""),
    "solve": (
        "two-point problem: reach a burn-out condition",
        "From the case's launch, reach the target burn-out condition(s) by varying the "
        "free parameter(s): feasibility, every solution with its trajectory, the "
        "envelope and a physical bound.", ""),
    "envelope": (
        "range of a burn-out quantity over a free parameter",
        "Scan a free parameter and refine the extremes of a burn-out quantity (the "
        "performance envelope); with two --free, a grid over both, its interior "
        "extremes refined.", ""),
    "sweep": (
        "many trajectories: a grid, zipped values or Monte Carlo",
        "Run the case to burn-out over a grid (or zipped lists) of values, or over "
        "sampled dispersions (Monte Carlo), on all cores or a Dask cluster; write every "
        "point as CSV, JSON or netCDF and print the statistics of the end state.",
        "\nA sweep exits 0 when at least one point reached burn-out and 3 when none did; "
        "the status of each point is in the output.\n"),
    "sensitivity": (
        "derivatives of the end of the flight w.r.t. case keys",
        "Fly the case (method III: stages with schedules, pitch programs and coasts, a "
        "regular start, a launch rail or a rise and kick, a start from rest on the flat "
        "earth, the flat or a round earth) with the "
        "variational equations in its series "
        "kernel (or, "
        "with --method numeric, the same equations integrated by DOP853 arc by arc) and "
        "print the first derivatives of the end quantities (at burn-out, at ground impact "
        "or at a terminal event) with respect to each --wrt key (stage.K.KEY for a "
        "stage's), in the key's own unit (per degree for *_deg keys), then the same at each "
        "recorded event (--event or the case's [[event]] tables); total "
        "derivatives: the end moves with the burn times, the coasts or the impact or event "
        "time.  --order 2 adds the second derivatives (method III: stages of constant "
        "engines, step schedules and their coasts, a regular start, a rail or a kick, a "
        "start from rest on constant stages, linear schedules (not from rest), the "
        "exponential atmosphere or (not from rest) the standard one, events too; the "
        "numeric reference: the same stages, schedules, coasts and events, exit areas, "
        "either atmosphere, a regular start, a rail or a kick, a start from rest as "
        "method III's).",
        ""),
}


class Parser(argparse.ArgumentParser):
    """argparse that reports usage errors as one line and exit code 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.print_usage(sys.stderr)
        sys.stderr.write(f"gravturn: error: {message}\n")
        raise SystemExit(EXIT_INPUT)


def build_parser() -> argparse.ArgumentParser:
    """The parser of ``gravturn`` and all its subcommands."""
    parser = Parser(prog="gravturn",
                    description="Rocket gravity-turn trajectories by analytic power-series "
                                "methods.",
                    epilog=EXIT_CODES_TEXT, formatter_class=_RAW)
    parser.add_argument("--version", action="version", version=f"gravturn {__version__}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks of errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    for add in (_add_simulate, _add_propagate, _add_report, _add_paper, _add_compare,
                _add_solve, _add_envelope, _add_sweep,
                _add_sensitivity):  # the order of ``gravturn --help``
        add(sub)
    return parser


# ---- options several subcommands share ---------------------------------------------------

def _command(sub, name: str, case: bool = True) -> argparse.ArgumentParser:
    """The subcommand ``name`` with its help and description from :data:`_ABOUT`, its help
    ending with the exit codes; with ``case`` its first arguments are the case's."""
    help, description, epilog = _ABOUT[name]
    p = sub.add_parser(name, help=help, description=description,
                       epilog=EXIT_CODES_TEXT + epilog, formatter_class=_RAW)
    if case:
        _add_case_args(p)
    return p


def _add_debug(p: argparse.ArgumentParser) -> None:
    p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                   help="show tracebacks of errors")


def _add_case_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("case", nargs="?", metavar="CASE", help="TOML case file")
    p.add_argument("--preset", metavar="NAME",
                   help="built-in case: " + ", ".join(PRESETS))
    p.add_argument("--set", dest="overrides", action="append", default=[],
                   metavar="SECTION.KEY=VALUE",
                   help="override a case value (repeatable), e.g. --set vehicle.cd=0.2")
    _add_debug(p)


def _add_tol(p: argparse.ArgumentParser, help: str = "tolerance (default 1e-12)") -> None:
    p.add_argument("--tol", type=float, default=1e-12, help=help)


def _add_max_steps(p: argparse.ArgumentParser,
                   help: str = "step budget of each flight (default 100000)") -> None:
    p.add_argument("--max-steps", type=int, default=100_000, help=help)


def _add_run_options(p: argparse.ArgumentParser,
                     method_help: str = "series method or the numerical reference (default III)",
                     steps_help: str = "step budget (default 100000)") -> None:
    """``--method``, ``--tol`` and ``--max-steps``, in that order."""
    p.add_argument("--method", default="III", choices=METHOD_NAMES, help=method_help)
    _add_tol(p)
    _add_max_steps(p, steps_help)


def _add_json(p: argparse.ArgumentParser, help: str = "print one JSON object on stdout") -> None:
    p.add_argument("--json", action="store_true", help=help)


def _add_csv(p: argparse.ArgumentParser) -> None:
    p.add_argument("--csv", metavar="PATH", help="write the time history as CSV (.csv)")


def _add_plot(p: argparse.ArgumentParser, help: str) -> None:
    p.add_argument("--plot", metavar="PATH", help=help)


def _add_event_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--event", dest="events", action="append", default=[],
                   metavar="KIND=VALUE[:DIR][:terminal]",
                   help="locate an event (repeatable): apogee, altitude=M, vertical_speed=M/S, "
                        "path_angle=DEG; DIR rising, falling or both (default); terminal ends "
                        "the flight there, e.g. --event altitude=1e4:rising:terminal")


def _add_output_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--no-clobber", action="store_true",
                   help="refuse to replace an output file that exists (default: replace it)")


def _add_json_plot(p: argparse.ArgumentParser, plot_help: str) -> None:
    """``--json``, ``--plot`` and ``--no-clobber``, in that order."""
    _add_json(p)
    _add_plot(p, plot_help)
    _add_output_args(p)


_FREE_NAMES = "cutoff, launch_angle, kick_deg, alpha_deg, eps_deg"


def _add_free(p: argparse.ArgumentParser, how_many: str) -> None:
    p.add_argument("--free", action="append", required=True, metavar="NAME[=LO:HI]",
                   help=f"free parameter: {_FREE_NAMES}{how_many}")


# ---- one flight ------------------------------------------------------------------------------

def _add_simulate(sub) -> None:
    p = _command(sub, "simulate")
    _add_run_options(p, method_help="series method (III: Taylor in t; I: in tau; II: in mu) or "
                                    "the numerical reference (default III)")
    p.add_argument("--t-end", type=float, default=None, metavar="T",
                   help="engine cut-off time before burn-out, s")
    _add_json(p)
    _add_csv(p)
    _add_plot(p, "save z(x) and the time histories in one figure (.png, .pdf or .svg; needs "
                 "matplotlib)")
    _add_event_args(p)
    _add_output_args(p)


def _add_propagate(sub) -> None:
    p = _command(sub, "propagate")
    p.add_argument("--t0", type=float, required=True, metavar="T",
                   help="time of the start state, s (within the flight plan)")
    p.add_argument("--state", required=True, metavar="X,Z,U,W",
                   help="start state: x, z (m), u, w (m/s), comma-separated (a negative "
                        "first value as --state=-1,...)")
    p.add_argument("--t-end", type=float, required=True, metavar="T",
                   help="end time, s (before --t0: backward)")
    _add_run_options(p)
    _add_json(p)
    _add_csv(p)
    _add_event_args(p)
    _add_output_args(p)


def _add_report(sub) -> None:
    p = _command(sub, "report")
    p.add_argument("-o", "--output", required=True, metavar="PATH",
                   help="the page to write (.html)")
    _add_run_options(p)
    _add_event_args(p)
    _add_output_args(p)


# ---- the paper and the methods compared ------------------------------------------------------

def _add_paper(sub) -> None:
    p = _command(sub, "paper", case=False)
    _add_json(p)
    _add_debug(p)


def _add_compare(sub) -> None:
    p = _command(sub, "compare")
    _add_tol(p)
    p.add_argument("--orders", default="5,10,20,40", metavar="N,N,...",
                   help="truncation orders of the global series (default 5,10,20,40)")
    p.add_argument("--times", type=int, default=12, metavar="K",
                   help="evenly spaced times over the flight (plus some near the radius)")
    p.add_argument("--model", action="store_true",
                   help="compare the earth models instead: the case flown flat, round and "
                        "round and rotating (method III), and the burn-out differences")
    _add_max_steps(p)
    _add_json_plot(p, "save the error-vs-time figure (.png, .pdf or .svg; needs matplotlib)")


# ---- the two-point problem -------------------------------------------------------------------

def _add_solve(sub) -> None:
    p = _command(sub, "solve")
    p.add_argument("--target", action="append", required=True, metavar="QUANTITY=VALUE",
                   help="burn-out condition: x1, z1 (m), u1, w1, v1 (m/s), gamma1 (deg); on a "
                        "round earth also vi1 (m/s), gammai1 (deg), apoapsis1, periapsis1 (m; "
                        "equal: a circular orbit); repeatable")
    _add_free(p, " (one per target)")
    p.add_argument("--pair", default=None, help="ascending+descending methods: I+II, II+I, "
                   "III+II, II+III, I+III, III+I; or III, shooting on method III alone "
                   "(default III+II on the paper's flat earth and exponential atmosphere, "
                   "III on a round earth, in us76 or with an exit area)")
    _add_tol(p, "series tolerance (default 1e-12)")
    p.add_argument("--points", type=int, default=201, help="envelope scan points (default 201)")
    p.add_argument("--t2", type=float, default=0.5, metavar="FRAC",
                   help="matching time as a fraction of the last powered arc (default 0.5)")
    p.add_argument("--recipe", choices=["paper", "series"],
                   help="also print the paper's low-order recipe with these choices")
    p.add_argument("--order", type=int, default=1, help="recipe polynomial degree N (default 1)")
    _add_max_steps(p)
    _add_json_plot(p, "save the envelope and the matched series (.png, .pdf or .svg)")


def _add_envelope(sub) -> None:
    p = _command(sub, "envelope")
    _add_free(p, "; once or twice (a grid over two)")
    p.add_argument("--quantity", required=True, help="x1, z1, u1, w1, v1 or gamma1; on a round "
                   "earth also vi1, gammai1, apoapsis1, periapsis1")
    p.add_argument("--points", type=int, default=None,
                   help="scan points (default 201), or with two --free grid points per "
                        "axis (default 21)")
    _add_run_options(p, method_help="method of the scan (default III)",
                     steps_help="step budget of each flight (default 100000)")
    _add_json_plot(p, "save the envelope figure, a map with two --free (.png, .pdf or .svg)")


# ---- many trajectories -----------------------------------------------------------------------

def _add_sweep(sub) -> None:
    p = _command(sub, "sweep")
    _add_sweep_points(p)
    _add_run_options(p, method_help="method (default III)",
                     steps_help="step budget per trajectory")
    p.add_argument("--out", metavar="PATH", help="write every point: .csv, .json or .nc "
                   "(netCDF, needs the netcdf extra)")
    _add_sweep_execution(p)
    _add_plot(p, "save the end-state quantity against the swept value (one key), a map (two "
                 "keys) or a histogram (Monte Carlo); .png, .pdf or .svg")
    p.add_argument("--quantity", default="z", metavar="Q",
                   choices=["z", "x", "u", "w", "speed", "gamma_deg", "t", "mass"],
                   help="the quantity --plot draws: z (default), x, u, w, speed, gamma_deg, "
                        "t or mass")
    _add_output_args(p)
    _add_json(p, "print the summary as one JSON object (no progress bar)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def _add_sweep_points(p: argparse.ArgumentParser) -> None:
    """What a sweep runs over: ``--param`` (grid or ``--zip``) or Monte Carlo."""
    p.add_argument("--param", action="append", default=[], metavar="KEY=SPEC",
                   help="swept key and values: LO:HI:N (N values, ends included), a,b,c or one "
                        "value; KEY as for --set, e.g. launch.gamma_deg=70:89:20 (repeatable)")
    p.add_argument("--zip", action="store_true",
                   help="zip the --param lists (equal lengths) instead of the full grid")
    p.add_argument("--samples", type=int, metavar="N", help="Monte Carlo: number of samples")
    p.add_argument("--seed", type=int, default=0, metavar="S",
                   help="Monte Carlo: random seed (default 0)")
    p.add_argument("--disperse", action="append", default=[], metavar="KEY=DIST",
                   help="Monte Carlo dispersion: normal:SIGMA (about the nominal), "
                        "normal:MEAN:SIGMA or uniform:LOW:HIGH (repeatable)")
    p.add_argument("--linear", action="store_true",
                   help="with --disperse: the linear covariance of the end state from its "
                        "sensitivities (gt.covariance) instead of sampling; no --samples")
    p.add_argument("--order", type=int, default=1, choices=(1, 2),
                   help="with --linear: 2 adds the second-order terms (the mean's bias, the "
                        "covariance's quadratic part; where `gravturn sensitivity --order 2` "
                        "works)")


def _add_sweep_execution(p: argparse.ArgumentParser) -> None:
    """How a sweep runs: threads, chunks, resume, a Dask scheduler, invalid points."""
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="threads (default: all CPUs)")
    p.add_argument("--chunk-size", type=int, default=None, metavar="N",
                   help="points per chunk (default: automatic)")
    p.add_argument("--resume", metavar="DIR", help="write finished chunks to DIR and skip the "
                   "chunks already there (a killed sweep resumes)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run on this Dask scheduler (tcp://host:8786; needs the dask extra)")
    p.add_argument("--invalid", choices=["raise", "mark"], default=None,
                   help="a point the validation rejects: stop with exit 2 (raise; default for "
                        "grids) or mark it invalid_input and go on (mark; default for Monte "
                        "Carlo)")


# ---- derivatives of a flight -----------------------------------------------------------------

def _add_sensitivity(sub) -> None:
    p = _command(sub, "sensitivity")
    p.add_argument("--wrt", action="append", required=True, metavar="KEY",
                   help="case key to differentiate by (repeatable), as for --set: "
                        "launch.gamma_deg, launch.speed, vehicle.thrust, vehicle.mass_flow, "
                        "vehicle.propellant_mass, vehicle.cd, environment.scale_height, ...")
    p.add_argument("--method", default="III", choices=METHOD_NAMES,
                   help="III (the variational equations in its series kernel, default) or "
                        "numeric (the same equations integrated by DOP853)")
    p.add_argument("--order", type=int, default=1, choices=(1, 2),
                   help="2: the second derivatives too (method III: constant stages or step "
                        "schedules, coasts, events, a regular start, a rail or a kick, a "
                        "start from rest on constant stages; linear schedules and the "
                        "standard atmosphere not from rest; numeric: the same)")
    _add_tol(p)
    _add_event_args(p)
    _add_json(p, "print the result as one JSON object (gt.rerun runs it again)")
