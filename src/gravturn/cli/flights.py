"""The one-flight commands: ``simulate`` (launch to burn-out), ``propagate`` (from any state,
forward or backward) and ``report`` (one self-contained HTML page of a flight)."""

from __future__ import annotations

import argparse

from ..errors import InputError
from .exits import EXIT_EARLY_END, EXIT_OK
from .inputs import check_max_steps, read_case_with_events
from .outputs import (CSV_EXTENSIONS, HTML_EXTENSIONS, PLOT_EXTENSIONS, check_outputs,
                      print_document, save_plot, write_text)
from .stderr import warn_each

__all__ = ["cmd_simulate", "cmd_propagate", "cmd_report"]


def _finish(traj) -> int:
    """Say the flight's warnings; exit 0 if it reached its end, else 3."""
    warn_each(traj.warnings)
    return EXIT_OK if traj.status.reached_end else EXIT_EARLY_END


def cmd_simulate(args: argparse.Namespace) -> int:
    """``gravturn simulate``: one case from launch to burn-out (or ``--t-end``)."""
    from ..report import simulate_report, trajectory_csv
    from ..simulation import simulate

    check_max_steps(args)
    check_outputs(args, [("--csv", args.csv, CSV_EXTENSIONS),
                         ("--plot", args.plot, PLOT_EXTENSIONS)])
    case = read_case_with_events(args)  # (the events before the case: bad options first)
    traj = simulate(case, args.method, tol=args.tol, max_steps=args.max_steps, t_end=args.t_end)
    if args.csv is not None:  # the ascent figures and notes as '# ' lines above the header
        write_text("--csv", args.csv, trajectory_csv(traj, comments=True))
    if args.plot is not None:
        from .. import plots
        save_plot(plots.plot_simulation(traj), args.plot)
    if args.json:
        print_document("gravturn.simulate", case, {
            "method": args.method, "tol": args.tol, "max_steps": args.max_steps,
            "t_end": args.t_end}, traj.to_dict())
    else:
        from ..richreport import emit, simulate_tables
        emit(lambda: simulate_report(traj), lambda: simulate_tables(traj))
    return _finish(traj)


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


def cmd_propagate(args: argparse.Namespace) -> int:
    """``gravturn propagate``: the case's stages flown from a state at ``--t0`` to ``--t-end``."""
    from ..report import trajectory_csv
    from ..simulation import propagate

    check_max_steps(args)
    check_outputs(args, [("--csv", args.csv, CSV_EXTENSIONS)])
    state = _parse_state(args.state)
    case = read_case_with_events(args)
    try:
        traj = propagate(case, args.t0, state, args.t_end, args.method, tol=args.tol,
                         max_steps=args.max_steps)
    except InputError as e:  # an argument of propagate is named by its option
        head = e.field.split(".", 1)[0].split("/", 1)[0]
        if head not in _PROPAGATE_OPTIONS:
            raise
        raise InputError(_PROPAGATE_OPTIONS[head] + e.field[len(head):], e.value, e.allowed,
                         e.reason) from None
    if args.csv is not None:
        write_text("--csv", args.csv, trajectory_csv(traj))
    if args.json:
        print_document("gravturn.propagate", case, {
            "t0": args.t0, "state": list(state), "t_end": args.t_end, "method": args.method,
            "tol": args.tol, "max_steps": args.max_steps}, traj.to_dict())
    else:
        from ..report import propagate_report
        print(propagate_report(traj))
    return _finish(traj)


def cmd_report(args: argparse.Namespace) -> int:
    """``gravturn report``: the case flown to burn-out, written as one HTML page."""
    from ..htmlreport import report_html
    from ..simulation import simulate

    check_max_steps(args)
    check_outputs(args, [("--output", args.output, HTML_EXTENSIONS)])
    case = read_case_with_events(args)
    traj = simulate(case, args.method, tol=args.tol, max_steps=args.max_steps)
    write_text("--output", args.output, report_html(traj))
    return _finish(traj)
