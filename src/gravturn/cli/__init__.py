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
from typing import Sequence

from ..errors import GravturnError, InputError
from .exits import (EXIT_CODES_TEXT, EXIT_EARLY_END, EXIT_INFEASIBLE, EXIT_INPUT, EXIT_INTERNAL,
                    EXIT_NOT_CONVERGED, EXIT_NOT_FOUND, EXIT_OK)
from .inputs import check_max_steps, parse_event, read_case
from .outputs import (CSV_EXTENSIONS, HTML_EXTENSIONS, OUT_EXTENSIONS, PLOT_EXTENSIONS,
                      check_outputs, save_plot, write_text)
from .parser import build_parser
from .stderr import warning_line, wrote

__all__ = ["main", "build_parser", "parse_event", "EXIT_OK", "EXIT_INTERNAL", "EXIT_INPUT",
           "EXIT_EARLY_END", "EXIT_INFEASIBLE", "EXIT_NOT_CONVERGED", "EXIT_NOT_FOUND",
           "EXIT_CODES_TEXT"]


def _with_events(args: argparse.Namespace, case):
    """``case`` with the ``--event`` events added to its own (so that the saved case holds
    them: a rerun flies them again)."""
    if not args.events:
        return case
    return case.replace(events=case.events + tuple(parse_event(s) for s in args.events))


def _cmd_simulate(args: argparse.Namespace) -> int:
    from ..report import simulate_report, to_json, trajectory_csv
    from ..simulate import simulate

    check_max_steps(args)
    check_outputs(args, [("--csv", args.csv, CSV_EXTENSIONS),
                         ("--plot", args.plot, PLOT_EXTENSIONS)])
    for spec in args.events:  # (before the case is read: every bad option refused up front)
        parse_event(spec)
    case = _with_events(args, read_case(args))
    traj = simulate(case, args.method, tol=args.tol, max_steps=args.max_steps, t_end=args.t_end)
    if args.csv is not None:  # the ascent figures and notes as '# ' lines above the header
        write_text("--csv", args.csv, trajectory_csv(traj, comments=True))
    if args.plot is not None:
        from .. import plots
        save_plot(plots.plot_simulation(traj), args.plot)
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

    check_max_steps(args)
    check_outputs(args, [("--csv", args.csv, CSV_EXTENSIONS)])
    state = _parse_state(args.state)
    for spec in args.events:
        parse_event(spec)
    case = _with_events(args, read_case(args))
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
        write_text("--csv", args.csv, trajectory_csv(traj))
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

    check_max_steps(args)
    check_outputs(args, [("--output", args.output, HTML_EXTENSIONS)])
    for spec in args.events:
        parse_event(spec)
    case = _with_events(args, read_case(args))
    traj = simulate(case, args.method, tol=args.tol, max_steps=args.max_steps)
    write_text("--output", args.output, report_html(traj))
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
    check_max_steps(args)
    check_outputs(args, [("--plot", args.plot, PLOT_EXTENSIONS)])
    case = read_case(args)
    res = compare(case, tol=args.tol, orders=orders, n_times=args.times, max_steps=args.max_steps)
    if args.plot is not None:
        from .. import plots
        save_plot(plots.plot_convergence(res), args.plot)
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
    check_max_steps(args)
    check_outputs(args, [("--plot", args.plot, PLOT_EXTENSIONS)])
    case = read_case(args)
    recipe = {"order": args.order, "choices": args.recipe} if args.recipe else None
    res = tpbvp.solve(case, args.target, args.free, pair=args.pair, tol=args.tol,
                      points=args.points, t2_frac=args.t2, recipe=recipe,
                      max_steps=args.max_steps)
    if args.plot is not None:
        from .. import plots
        save_plot(plots.plot_solve(res), args.plot)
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
    check_max_steps(args)
    check_outputs(args, [("--plot", args.plot, PLOT_EXTENSIONS)])
    case = read_case(args)
    points = 201 if args.points is None else args.points
    env = tpbvp.envelope(case, args.free[0], args.quantity, method=args.method, tol=args.tol,
                         points=points, max_steps=args.max_steps)
    if args.plot is not None:
        from .. import plots
        save_plot(plots.plot_envelope(env), args.plot)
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
    check_max_steps(args)
    check_outputs(args, [("--plot", args.plot, PLOT_EXTENSIONS)])
    case = read_case(args)
    points = 21 if args.points is None else args.points
    env = tpbvp.envelope(case, list(args.free), args.quantity, method=args.method, tol=args.tol,
                         points=points, max_steps=args.max_steps)
    if args.plot is not None:
        from .. import plots
        save_plot(plots.plot_envelope2(env), args.plot)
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
    check_max_steps(args)
    check_outputs(args, [("--out", args.out, OUT_EXTENSIONS),
                         ("--plot", args.plot, PLOT_EXTENSIONS)], resume=args.resume)
    if not 0 <= args.seed < 2**63:
        raise InputError("--seed", args.seed, "an integer, 0 <= seed < 2**63")
    if args.scheduler is not None and not args.scheduler.strip():
        raise InputError("--scheduler", args.scheduler,
                         "the address of a running Dask scheduler, e.g. tcp://127.0.0.1:8786")
    case = read_case(args)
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
        wrote(out, f" ({len(res)} points)")
    if args.plot is not None:
        from .. import plots
        save_plot(plots.plot_sweep(res, quantity=args.quantity), args.plot)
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
    warnings.showwarning = warning_line  # one line each, no source line of gravturn's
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
